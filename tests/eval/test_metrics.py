import json
import math

import numpy as np
import pytest

from rfsg.eval.metrics import (CSV_COLUMNS, EpisodeResult, aggregate, bootstrap_interval, format_table,
                               read_csv, summarize, t_interval, wilson_interval, write_csv, write_json)

SETTINGS = {"success_distance": 1.0, "max_steps": 500, "action_set": ["STOP", "MOVE_FORWARD"],
            "num_actions": 5, "turn_angle": 30.0, "forward_step": 0.25, "resolution": 128, "hfov": 90.0,
            "deterministic": True, "seed": 100}


def ep(i, difficulty, success, spl):
    return EpisodeResult(episode_id=str(i), scene_id=f"s{i % 3}", difficulty=difficulty, success=success,
                         spl=spl, soft_spl=spl, distance_to_goal=0.5, geodesic_distance=4.0,
                         path_length=5.0, steps=20 + i, collisions=i % 2, stopped=True)


def test_wilson_matches_hand_values():
    # 8/10: the textbook Wilson interval [0.4902, 0.9433]; 0/10: upper bound z^2/(n+z^2).
    lo, hi = wilson_interval(8, 10)
    assert lo == pytest.approx(0.49016, abs=1e-4) and hi == pytest.approx(0.94332, abs=1e-4)
    z2 = 1.959963984540054 ** 2
    assert wilson_interval(0, 10) == pytest.approx((0.0, z2 / (10 + z2)))
    assert wilson_interval(10, 10) == pytest.approx((10 / (10 + z2), 1.0))
    assert wilson_interval(0, 150)[0] == 0.0 and wilson_interval(150, 150)[1] == 1.0  # exact, no round-off
    assert wilson_interval(1, 1) is None


def test_t_interval_matches_hand_values():
    # mean 0.7, s = sqrt(0.1/4), t_{4, 0.975} = 2.776445
    lo, hi = t_interval([0.6, 0.8, 0.7, 0.9, 0.5])
    half = 2.776445 * math.sqrt(0.1 / 4) / math.sqrt(5)
    assert (lo, hi) == pytest.approx((0.7 - half, 0.7 + half), abs=1e-6)
    assert t_interval([0.0, 1.0]) == (0.0, 1.0)  # clipped to [0, 1]
    assert t_interval([0.3]) is None


def test_bootstrap_equals_naive_loop():
    x = [0.0, 0.0, 0.4, 0.9, 1.0, 0.7, 0.0, 0.55]
    rng = np.random.default_rng(7)
    idx = rng.integers(0, len(x), size=(2000, len(x)))
    means = sorted(sum(x[j] for j in row) / len(x) for row in idx)
    lo, hi = bootstrap_interval(x, resamples=2000, seed=7)
    assert lo == pytest.approx(np.quantile(means, 0.025)) and hi == pytest.approx(np.quantile(means, 0.975))
    assert bootstrap_interval([0.5] * 6) == (0.5, 0.5)


def test_aggregate_and_summary_schema():
    results = [ep(0, "easy", True, 0.9), ep(1, "easy", False, 0.0), ep(2, "hard", True, 0.5),
               ep(3, "hard", True, 0.7)]
    agg = aggregate(results)
    assert agg["n"] == 4 and agg["sr"] == 0.75 and agg["spl"] == pytest.approx(0.525)
    assert agg["sr_ci95"] == pytest.approx(list(wilson_interval(3, 4)))
    assert agg["spl_ci95"] == pytest.approx(list(t_interval([0.9, 0.0, 0.5, 0.7])))
    s = summarize(results, SETTINGS, {"agent": "oracle", "split": "test"})
    assert list(s["by_difficulty"]) == ["easy", "hard"]  # only the difficulties present
    for block in [s["overall"], *s["by_difficulty"].values()]:
        assert {"sr", "spl", "n", "sr_ci95", "spl_ci95"} <= set(block)
    assert s["by_difficulty"]["easy"]["sr"] == 0.5 and s["by_difficulty"]["hard"]["spl"] == pytest.approx(0.6)
    assert s["settings"]["success_distance"] == 1.0 and s["settings"]["sr_interval"] == "wilson"
    assert s["agent"] == "oracle"
    assert aggregate([])["n"] == 0 and aggregate([])["sr"] is None


def test_csv_and_json_round_trip(tmp_path):
    results = [ep(i, ["easy", "medium", "hard"][i % 3], i % 2 == 0, i / 10) for i in range(6)]
    write_csv(results, tmp_path / "e.csv")
    header = (tmp_path / "e.csv").read_text().splitlines()[0].split(",")
    assert tuple(header) == CSV_COLUMNS and header[:3] == ["episode_id", "scene_id", "difficulty"]
    assert read_csv(tmp_path / "e.csv") == results
    s = summarize(results, SETTINGS, {"agent": "random"})
    write_json(s, tmp_path / "s.json")
    assert json.loads((tmp_path / "s.json").read_text()) == s


def test_table_prints_percentages_and_settings():
    s = summarize([ep(0, "easy", True, 0.8), ep(1, "easy", True, 0.6)], SETTINGS, {})
    table = format_table(s)
    assert "success distance 1 m" in table and "step limit 500" in table and "greedy" in table
    easy, overall = table.splitlines()[-2:]
    assert easy.split()[:4] == ["easy", "2", "100.0", "["] or easy.split()[:3] == ["easy", "2", "100.0"]
    assert " 70.0" in overall and overall.startswith("overall")
