"""benchmarks/miss_distances.py: where the wrong STOPs and the never-STOPs end."""

import importlib.util
from pathlib import Path

import pytest

from rfsg.eval.metrics import EpisodeResult, write_csv

REPO = Path(__file__).resolve().parents[2]
spec = importlib.util.spec_from_file_location("miss_distances", REPO / "benchmarks" / "miss_distances.py")
misses = importlib.util.module_from_spec(spec)
spec.loader.exec_module(misses)


def _run(path, ends):
    """ends: one (success, stopped, distance_to_goal) per episode."""
    write_csv([EpisodeResult(f"e{i}", "val/0", "easy", ok, 0.5 * ok, 0.5 * ok, dist, 3.0, 4.0, 50, 0, st)
               for i, (ok, st, dist) in enumerate(ends)], path)
    return str(path)


def test_misses_are_counted_and_placed_by_hand(tmp_path):
    # two runs, 6 episodes: 2 successes; wrong STOPs at 1.1, 1.2, 3.0 m; never-STOPs ending at 0.6 and 5.0 m;
    # the success's distance (0.4) counts in neither
    a = _run(tmp_path / "a.csv", [(True, True, 0.4), (False, True, 1.1), (False, True, 3.0)])
    b = _run(tmp_path / "b.csv", [(True, True, 0.5), (False, True, 1.2), (False, False, 0.6), (False, False, 5.0)])
    m = misses.misses([a, b], near=1.5)
    assert m["runs"] == 7
    assert m["wrong"]["n"] == 3 and m["wrong"]["share"] == pytest.approx(3 / 7)
    assert m["wrong"]["quartiles"] == pytest.approx([1.15, 1.2, 2.1]) and m["wrong"]["near"] == pytest.approx(2 / 3)
    assert m["never"]["n"] == 2 and m["never"]["quartiles"][1] == pytest.approx(2.8)
    assert m["never"]["near"] == pytest.approx(0.5)
    row = misses.table([("v2", m)], 1.5).splitlines()[-1]
    assert row == "| v2 | 7 | 3 (0.429) | 1.20 [1.15, 2.10] | 0.67 | 2 (0.286) | 2.80 [1.70, 3.90] | 0.50 |"


def test_an_agent_without_a_kind_of_miss_gets_dashes_and_a_missing_csv_is_named(tmp_path):
    a = _run(tmp_path / "a.csv", [(True, True, 0.4), (False, False, 2.0)])
    row = misses.table([("ok", misses.misses([a], 1.5))], 1.5).splitlines()[-1]
    assert row.startswith("| ok | 2 | 0 (0.000) | – | – | 1 (0.500) | 2.00 [2.00, 2.00] | 0.00 |")
    with pytest.raises(SystemExit, match="nope.csv: no such per-episode CSV"):
        misses.misses([str(tmp_path / "nope.csv")], 1.5)
