"""benchmarks/results_table.py: summaries of rfsg eval become the rows of docs/results.md."""

import importlib.util
import json
from pathlib import Path

import pytest

from rfsg.eval.metrics import EpisodeResult, summarize

REPO = Path(__file__).resolve().parents[2]
spec = importlib.util.spec_from_file_location("results_table", REPO / "benchmarks" / "results_table.py")
results_table = importlib.util.module_from_spec(spec)
spec.loader.exec_module(results_table)


def _summary(tmp_path, name, outcomes):
    rows = [EpisodeResult(f"{d}_{i}", "test/0", d, ok, spl, spl, 0.3, 2.0, 2.0, 40, 0, True)
            for i, (d, ok, spl) in enumerate(outcomes)]
    path = tmp_path / f"{name}.json"
    path.write_text(json.dumps(summarize(rows, {}, {})))
    return path


def test_rows_give_per_difficulty_and_overall_cells_and_fill_the_docs_block(tmp_path):
    a = _summary(tmp_path, "a", [("easy", True, 0.5), ("easy", False, 0.0), ("medium", False, 0.0)])
    b = _summary(tmp_path, "b", [("easy", True, 1.0)])
    doc = tmp_path / "page.md"
    doc.write_text("intro\n<!-- results_table:agents -->\nold\n<!-- /results_table -->\nend\n")
    assert results_table.main(["--row", f"A, test={a}", "--row", f"B={b}", "--docs", str(doc)]) == 0
    lines = doc.read_text().splitlines()
    assert lines[0] == "intro" and lines[-1] == "end" and "old" not in lines
    head, row_a, row_b = lines[2], lines[4], lines[5]
    assert head.split(" | ")[2:4] == ["easy SR %", "easy SPL %"] and "hard" not in head
    cells = [c.strip() for c in row_a.strip("|").split("|")]
    assert cells[0] == "A, test" and cells[1] == "3"
    assert cells[2].startswith("50.0 [") and cells[3].startswith("25.0")  # easy: 1 of 2, SPL (0.5 + 0) / 2
    assert cells[4].startswith("0.0") and cells[6].startswith("33.3 [")  # medium 0 of 1; overall 1 of 3
    cells_b = [c.strip() for c in row_b.strip("|").split("|")]
    assert cells_b[4:6] == ["–", "–"]  # B has no medium episodes


def test_a_missing_block_or_file_is_a_clear_error(tmp_path):
    a = _summary(tmp_path, "a", [("easy", True, 1.0)])
    (tmp_path / "page.md").write_text("no block\n")
    with pytest.raises(SystemExit, match="no <!-- results_table:agents -->"):
        results_table.main(["--row", f"A={a}", "--docs", str(tmp_path / "page.md")])
    with pytest.raises(SystemExit):
        results_table.main(["--row", f"A={tmp_path / 'missing.json'}"])


def test_pool_joins_runs_of_one_agent(tmp_path):
    from rfsg.eval.metrics import read_csv, write_csv

    for name, outcomes in (("easy", [("easy", True, 0.5), ("easy", False, 0.0)]), ("medium", [("medium", True, 1.0)])):
        rows = [EpisodeResult(f"{d}_{i}", "test/0", d, ok, spl, spl, 0.3, 2.0, 2.0, 40, 0, True)
                for i, (d, ok, spl) in enumerate(outcomes)]
        (tmp_path / name).mkdir()
        write_csv(rows, tmp_path / name / "episodes.csv")
        (tmp_path / name / "summary.json").write_text(json.dumps(
            summarize(rows, {"deterministic": True, "seed": 3}, {"agent": "policy", "split": "val"})))
    out = tmp_path / "pooled.json"
    assert results_table.main(["--pool", str(out), str(tmp_path / "easy" / "episodes.csv"),
                               str(tmp_path / "medium" / "episodes.csv")]) == 0
    s = json.loads(out.read_text())
    assert s["overall"]["n"] == 3 and s["overall"]["sr"] == pytest.approx(2 / 3)
    assert s["overall"]["spl"] == pytest.approx(0.5) and set(s["by_difficulty"]) == {"easy", "medium"}
    assert s["settings"]["seed"] == 3 and s["agent"] == "policy" and len(s["pooled_from"]) == 2
    with pytest.raises(ValueError, match="twice"):
        results_table.pool(tmp_path / "x.json", [tmp_path / "easy" / "episodes.csv"] * 2)
    assert len(read_csv(tmp_path / "easy" / "episodes.csv")) == 2
