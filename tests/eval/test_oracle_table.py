"""benchmarks/oracle_table.py: one run's numbers go into every page that quotes the reference agents."""

import importlib.util
from pathlib import Path

import pytest

from rfsg.eval.metrics import EpisodeResult, summarize

REPO = Path(__file__).resolve().parents[2]
spec = importlib.util.spec_from_file_location("oracle_table", REPO / "benchmarks" / "oracle_table.py")
oracle_table = importlib.util.module_from_spec(spec)
spec.loader.exec_module(oracle_table)


def result(i, success, spl, path, geo, steps=40, collisions=0, difficulty="easy"):
    return EpisodeResult(str(i), "test/0", difficulty, success, spl, spl, 0.3, geo, path, steps, collisions, True)


def fake_runs():
    settings = {"resolution": 128, "max_steps": 500, "success_distance": 1.0}
    got = {}
    for version in oracle_table.VERSIONS:
        for split in oracle_table.SPLITS:
            oracle = [result(f"{split}_{i}", True, 1.0, 2.0, 2.1) for i in range(3)]
            random_ = [result(f"{split}_r{i}", False, 0.0, 0.25, 2.0, steps=3) for i in range(3)]
            if split == "test" and version == "v1":  # one slow oracle episode, one failure, one random success
                oracle[1] = result("test_slow", True, 0.5, 8.0, 4.0, steps=90, collisions=2, difficulty="medium")
                oracle[2] = result("test_fail", False, 0.0, 30.0, 6.0, steps=500, difficulty="hard")
                random_[0] = result("test_lucky", True, 1.0, 0.0, 1.5, steps=1)
            if split == "val" and version == "v0":
                oracle[0] = result("v0_slow", True, 0.7, 3.0, 2.1)
            for agent, rows in (("oracle", oracle), ("random", random_)):
                got[version, agent, split] = (summarize(rows, settings, {}), rows)
    return got


def test_snippets_report_the_run():
    texts = oracle_table.snippets(fake_runs())
    table = texts["table"].strip().splitlines()
    assert len(table) == 2 + 12 and table[2].startswith("| v1 | random | val | 3 | 0.0 [")
    assert table[8].startswith("| v0 | random | val | 3 | 0.0 [")
    assert "| v1 | oracle | test | 3 | 66.7 [" in texts["table"] and "| 100 / 100 / 0 |" in texts["table"]
    s = texts["oracle"]
    assert "On all 9 shipped v1" in s and "SR 0.889" in s and "SPL 0.833" in s
    assert "lowest 0.000 on `test_fail`: 500 steps, 30.0 m walked for a 6.00 m geodesic" in s
    assert "2 collisions" in s and "it fails 1 (test_fail)" in s and "In 7 of the 9 episodes it walks less" in s
    assert "On v0's 9 episodes: SR 1.000, SPL 0.967 (lowest 0.700 on `v0_slow`)." in s
    assert texts["readme"] == ("v1: SR 0.889, SPL 0.833 (lowest 0.000); v0: SR 1.000, SPL 0.967; "
                               "random agent: SR ≤ 0.333 (18 episodes)")


def test_write_docs_fills_every_marker_and_rejects_unknown_names(tmp_path):
    (tmp_path / "a.md").write_text("x <!-- oracle_table:readme -->old<!-- /oracle_table --> y\n"
                                   "<!-- oracle_table:table -->\nold\n<!-- /oracle_table -->\n")
    assert oracle_table.write_docs({"readme": "NEW", "table": "\nT\n"}, tmp_path, ["a.md"]) == [tmp_path / "a.md"]
    assert (tmp_path / "a.md").read_text() == ("x <!-- oracle_table:readme -->NEW<!-- /oracle_table --> y\n"
                                               "<!-- oracle_table:table -->\nT\n<!-- /oracle_table -->\n")
    assert oracle_table.write_docs({"readme": "NEW", "table": "\nT\n"}, tmp_path, ["a.md"]) == []  # idempotent
    (tmp_path / "b.md").write_text("<!-- oracle_table:typo -->x<!-- /oracle_table -->")
    with pytest.raises(KeyError, match="unknown snippet 'typo'"):
        oracle_table.write_docs({"readme": ""}, tmp_path, ["b.md"])


def test_the_docs_quote_one_generated_run():
    bodies: dict[str, set] = {}
    for name in oracle_table.DOCS:
        found = list(oracle_table.SNIPPET.finditer((REPO / name).read_text()))
        assert found, f"{name} has no oracle_table snippet"
        for m in found:
            assert "filled in" not in m["body"], f"{name}: run benchmarks/oracle_table.py"
            bodies.setdefault(m["name"], set()).add(m["body"])
    assert set(bodies) == {"table", "oracle", "readme"}
    assert all(len(b) == 1 for b in bodies.values()), "pages quote different runs"
