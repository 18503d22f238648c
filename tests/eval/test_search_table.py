"""benchmarks/search_table.py writes the shortest-path and searching experts' rows from rfsg eval summaries."""

import importlib.util
import json
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
spec = importlib.util.spec_from_file_location("search_table", REPO / "benchmarks" / "search_table.py")
search_table = importlib.util.module_from_spec(spec)
spec.loader.exec_module(search_table)


def test_table_from_summaries(tmp_path):
    for k, expert in enumerate(search_table.EXPERTS):
        for j, split in enumerate(search_table.SPLITS):
            overall = {"n": 150, "sr": 1.0 - 0.01 * k, "spl": 0.9 - 0.1 * k - 0.01 * j, "mean_steps": 30.0 + 10 * k + j}
            search_table._json(tmp_path, expert, split).write_text(json.dumps({"overall": overall}))
    doc = tmp_path / "r.md"
    doc.write_text("a\n<!-- search_table:rows -->\nold\n<!-- /search_table -->\nb\n")
    search_table.main(["--out", str(tmp_path), "--from-json", "--docs", str(doc)])
    text = doc.read_text()
    assert "old" not in text
    assert "| shortest | val | 150 | 100.0 | 90.0 | 30.0 |" in text
    assert "| search | test_unseen | 150 | 99.0 | 78.0 | 42.0 |" in text
    assert "| search, view rule | val | 150 | 98.0 | 70.0 | 50.0 |" in text
    assert "| search, view rule or within 1 m | val | 150 | 97.0 | 60.0 | 60.0 |" in text
    assert (tmp_path / "search_view_rule_val.json").is_file()
