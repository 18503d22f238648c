"""benchmarks/paired_comparison.py: two agents, several seeds, the same episodes, paired."""

import importlib.util
from pathlib import Path

import pytest

from rfsg.eval.metrics import EpisodeResult, write_csv

REPO = Path(__file__).resolve().parents[2]
spec = importlib.util.spec_from_file_location("paired_comparison", REPO / "benchmarks" / "paired_comparison.py")
paired = importlib.util.module_from_spec(spec)
spec.loader.exec_module(paired)


def _run(path, outcomes, stopped=None):
    """outcomes: one (success, spl) per episode e0, e1, ...; stopped: one flag each (default: all stopped)."""
    stopped = stopped or [True] * len(outcomes)
    write_csv([EpisodeResult(f"e{i}", "val/0", "easy", ok, spl, spl, 0.5, 3.0, 4.0, 50, 0, st)
               for i, ((ok, spl), st) in enumerate(zip(outcomes, stopped))], path)
    return str(path)


def test_the_mean_difference_is_the_hand_computed_per_episode_average(tmp_path):
    # A: seed 1 solves e0, seed 2 solves e0 and e1 -> per episode SR 1, 0.5, 0, 0
    a = [_run(tmp_path / "a1.csv", [(True, 0.5), (False, 0.0), (False, 0.0), (False, 0.0)]),
         _run(tmp_path / "a2.csv", [(True, 0.7), (True, 0.4), (False, 0.0), (False, 0.0)])]
    # B: solves e0..e2 in both seeds -> per episode SR 1, 1, 1, 0
    b = [_run(tmp_path / "b1.csv", [(True, 0.2), (True, 0.2), (True, 0.2), (False, 0.0)]),
         _run(tmp_path / "b2.csv", [(True, 0.2), (True, 0.2), (True, 0.2), (False, 0.0)])]
    c = paired.compare(paired.per_episode(a), paired.per_episode(b))
    assert c["episodes"] == 4 and c["runs_a"] == c["runs_b"] == 2
    assert c["sr"]["a"] == pytest.approx(1.5 / 4) and c["sr"]["b"] == pytest.approx(0.75)
    assert c["sr"]["diff"] == pytest.approx((0 + 0.5 + 1 + 0) / 4)
    assert c["spl"]["a"] == pytest.approx((0.6 + 0.2) / 4) and c["spl"]["diff"] == pytest.approx(0.6 / 4 - 0.2)


def test_a_clear_gain_is_beyond_noise_and_an_agent_against_itself_is_not(tmp_path):
    n = 60
    base = [_run(tmp_path / f"a{s}.csv", [((i + s) % 3 == 0, 0.3 * ((i + s) % 3 == 0)) for i in range(n)])
            for s in range(2)]
    better = [_run(tmp_path / f"b{s}.csv", [((i + s) % 3 != 2, 0.3 * ((i + s) % 3 != 2)) for i in range(n)])
              for s in range(2)]
    gain = paired.compare(paired.per_episode(base), paired.per_episode(better))
    assert gain["sr"]["ci95"][0] > 0.2
    same = paired.compare(paired.per_episode(base), paired.per_episode(base[::-1]))
    assert same["sr"]["diff"] == 0 and same["sr"]["ci95"] == (0.0, 0.0)
    text = paired.table("v2", [("near", gain), ("itself", same)])
    rows = text.splitlines()[-4:]
    assert rows[0].startswith("| near | 2 | SR |") and rows[0].endswith("| yes, higher |")
    assert rows[2].startswith("| itself | 2 | SR |") and rows[2].endswith("| no |")


def test_outcome_rows_count_wrong_and_missing_stops_by_hand(tmp_path):
    # A: e0 solved; e1 stopped away from the goal; e2 at the step limit -> wrong 1/3, never 1/3
    a = [_run(tmp_path / "a.csv", [(True, 0.5), (False, 0.0), (False, 0.0)], [True, True, False])]
    # B, two seeds: e1 wrong in one; e2 never stops in both -> wrong (0 + 0.5 + 0) / 3, never 2/3
    b = [_run(tmp_path / "b1.csv", [(True, 0.5), (False, 0.0), (False, 0.0)], [True, True, False]),
         _run(tmp_path / "b2.csv", [(True, 0.5), (True, 0.4), (False, 0.0)], [True, True, False])]
    c = paired.compare(paired.per_episode(a + a), paired.per_episode(b))
    assert c["wrong_stop"]["a"] == pytest.approx(1 / 3) and c["wrong_stop"]["b"] == pytest.approx(0.5 / 3)
    assert c["no_stop"]["a"] == c["no_stop"]["b"] == pytest.approx(1 / 3)
    rows = paired.table("A", [("B", c)], outcomes=True).splitlines()[-4:]
    assert [r.split(" | ")[2] for r in rows] == ["SR", "SPL", "wrong STOPs", "never STOPs"]
    assert rows[2].startswith("| B | 2 | wrong STOPs | 0.333 | 0.167 | -0.167")
    assert len(paired.table("A", [("B", c)]).splitlines()) == 6  # without: SR and SPL alone


def test_different_episodes_or_missing_seeds_are_named(tmp_path):
    a = [_run(tmp_path / "a.csv", [(True, 0.5)] * 3)]
    fewer = [_run(tmp_path / "b.csv", [(True, 0.5)] * 2)]
    with pytest.raises(SystemExit, match="different episodes: only in A \\['e2'\\]"):
        paired.compare(paired.per_episode(a), paired.per_episode(fewer))
    uneven = a + fewer
    with pytest.raises(SystemExit, match="unequal numbers of times"):
        paired.compare(paired.per_episode(uneven), paired.per_episode(uneven))
    with pytest.raises(SystemExit, match="no such per-episode CSV"):
        paired.per_episode([str(tmp_path / "missing.csv")])


def test_the_table_fills_the_docs_block(tmp_path):
    a = [_run(tmp_path / "a.csv", [(True, 0.5), (False, 0.0)])]
    b = [_run(tmp_path / "b.csv", [(True, 0.5), (True, 0.5)])]
    doc = tmp_path / "page.md"
    doc.write_text("x\n<!-- paired_comparison:near -->\nold\n<!-- /paired_comparison -->\ny\n")
    assert paired.main(["--a", f"v2={a[0]}", "--b", f"near={b[0]}", "--b", f"same={a[0]}",
                        "--docs", str(doc), "--snippet", "near"]) == 0
    text = doc.read_text()
    assert "old" not in text and text.endswith("y\n")
    assert "| near | 1 | SR | 0.500 | 1.000 | +0.500" in text and "| same | 1 | SR | 0.500 | 0.500 | +0.000" in text


def test_a_sweep_folder_stands_for_its_runs_named_as_stop_threshold_names_them(tmp_path):
    sweep = tmp_path / "sweep"
    csvs = []
    for s in (101, 1):
        for d in ("easy", "medium"):
            (sweep / f"t0.5_moves_s{s}_{d}").mkdir(parents=True)
            csvs.append(_run(sweep / f"t0.5_moves_s{s}_{d}" / "episodes.csv", [(s == 1, 0.4), (True, 0.2)]))
    assert paired.sweep_csvs(str(sweep), 0.5, [101, 1], ["easy", "medium"]) == csvs
    out = tmp_path / "block.md"
    out.write_text("<!-- paired_comparison:x -->\n<!-- /paired_comparison -->\n")
    paired.main(["--a", f"A={','.join(csvs)}", "--b", f"B={sweep}", "--seeds", "101,1", "--docs", str(out), "--snippet", "x"])
    assert "| B | 4 | SR | 0.750 | 0.750 | +0.000 [+0.000, +0.000] | no |" in out.read_text()
    with pytest.raises(SystemExit, match="t0.5_moves_s2_easy/episodes.csv: no such per-episode CSV"):
        paired.main(["--a", f"A={sweep}", "--b", f"B={sweep}", "--seeds", "101,2"])
