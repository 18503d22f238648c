"""benchmarks/stop_threshold.py pools each threshold's val difficulties and picks by SR, then SPL."""

import importlib.util
import json
from pathlib import Path

from rfsg.eval.metrics import EpisodeResult, write_csv

REPO = Path(__file__).resolve().parents[2]
spec = importlib.util.spec_from_file_location("stop_threshold", REPO / "benchmarks" / "stop_threshold.py")
stop_threshold = importlib.util.module_from_spec(spec)
spec.loader.exec_module(stop_threshold)


def _episode(i: int, success: bool, spl: float, steps: int, stopped: bool) -> EpisodeResult:
    return EpisodeResult(f"e{i}", "s", "easy", success, spl, spl, 0.5, 2.0, 2.0, steps, 0, stopped)


def test_rows_pool_the_difficulties_and_the_best_is_chosen(tmp_path):
    # threshold 0.5: 1 of 4 succeed, 2 run to the limit; 0.2: 2 of 4, with lower SPL; 0.1: 2 of 4, higher SPL
    outcomes = {0.5: [(True, 0.8, 30, True), (False, 0, 500, False), (False, 0, 500, False), (False, 0, 12, True)],
                0.2: [(True, 0.5, 30, True), (True, 0.5, 40, True), (False, 0, 500, False), (False, 0, 9, True)],
                0.1: [(True, 0.9, 30, True), (True, 0.6, 40, True), (False, 0, 7, True), (False, 0, 9, True)]}
    for t, eps in outcomes.items():
        for d, half in (("easy", eps[:2]), ("medium", eps[2:])):
            where = tmp_path / f"t{t:g}_{d}"
            where.mkdir()
            write_csv([_episode(i, *e) for i, e in enumerate(half)], where / "episodes.csv")
    doc = tmp_path / "r.md"
    doc.write_text("a\n<!-- stop_threshold:x -->\nSTALE\n<!-- /stop_threshold -->\nb\n")
    assert stop_threshold.main(["--checkpoint", "c.pt", "--thresholds", "0.5,0.2,0.1", "--out", str(tmp_path),
                                "--docs", str(doc), "--snippet", "x"]) == 0
    got = json.loads((tmp_path / "sweep.json").read_text())
    rows = {r["threshold"]: r for r in got["rows"]}
    assert rows[0.5]["n"] == 4 and rows[0.5]["sr"] == 0.25 and rows[0.5]["at_step_limit"] == 2
    assert rows[0.5]["wrong_stops"] == 1 and rows[0.1]["wrong_stops"] == 2
    assert abs(rows[0.1]["spl"] - 0.375) < 1e-9
    assert got["chosen"] == 0.1
    text = doc.read_text()
    assert "STALE" not in text and "| 0.1 | 4 | 0.50 [" in text and "Chosen on val: **0.1**" in text


def test_a_threshold_outside_0_1_is_refused(capsys):
    try:
        stop_threshold.main(["--checkpoint", "c.pt", "--thresholds", "0.5,1.5"])
    except SystemExit as e:
        assert e.code == 2
    assert "(0, 1), got [1.5]" in capsys.readouterr().err


def test_sampled_move_rows_beside_the_greedy_ones(tmp_path):
    outcomes = {"": [(False, 0, 500, False), (True, 0.6, 30, True)],            # greedy: 1 of 2
                "_moves_s0": [(True, 0.5, 60, True), (True, 0.4, 70, True)],    # sampled moves, seed 0: 2 of 2
                "_moves_s1": [(True, 0.9, 20, True), (False, 0, 15, True)]}
    for kind, eps in outcomes.items():
        where = tmp_path / f"t0.5{kind}_easy"
        where.mkdir()
        write_csv([_episode(i, *e) for i, e in enumerate(eps)], where / "episodes.csv")
    doc = tmp_path / "r.md"
    doc.write_text("<!-- stop_threshold:x -->\n<!-- /stop_threshold -->\n")
    assert stop_threshold.main(["--checkpoint", "c.pt", "--thresholds", "0.5", "--difficulties", "easy",
                                "--moves-seeds", "0,1", "--out", str(tmp_path), "--docs", str(doc), "--snippet", "x"]) == 0
    got = json.loads((tmp_path / "sweep.json").read_text())
    assert [(r["moves_seed"], r["sr"]) for r in got["rows"]] == [(None, 0.5), (0, 1.0), (1, 0.5)]
    assert got["chosen"] == 0.5 and got["chosen_moves_seed"] == 0
    text = doc.read_text()
    assert "| 0.5 | greedy STOP, sampled moves (seed 1) | 2 | 0.50 [" in text and "| 0.5 | greedy | 2 |" in text
    assert "Chosen on val: **0.5**, greedy STOP, sampled moves (highest" in text


def test_existing_rows_only(tmp_path):
    where = tmp_path / "t0.7_moves_s5_easy"
    where.mkdir()
    write_csv([_episode(0, True, 0.5, 40, True), _episode(1, False, 0.0, 9, True)], where / "episodes.csv")
    assert stop_threshold.main(["--checkpoint", "c.pt", "--thresholds", "0.5,0.7", "--difficulties", "easy",
                                "--moves-seeds", "5", "--out", str(tmp_path), "--existing"]) == 0
    got = json.loads((tmp_path / "sweep.json").read_text())
    assert [(r["threshold"], r["moves_seed"]) for r in got["rows"]] == [(0.7, 5)]
