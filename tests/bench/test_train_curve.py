"""benchmarks/train_curve.py: a run's logged training episodes, averaged by blocks of updates."""

import importlib.util
import json
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
spec = importlib.util.spec_from_file_location("train_curve", REPO / "benchmarks" / "train_curve.py")
curve = importlib.util.module_from_spec(spec)
spec.loader.exec_module(curve)


def _run(tmp_path, rows):
    tmp_path.mkdir(parents=True, exist_ok=True)
    (tmp_path / "metrics.jsonl").write_text("".join(json.dumps(r) + "\n" for r in rows))
    return tmp_path


def test_blocks_are_the_hand_computed_means(tmp_path):
    rows = [{"update": u, "frames": 512 * u, "episode/success": s, "episode/steps": 10.0 * u, "loss/entropy": 0.9}
            for u, s in ((5, 0.2), (10, 0.4), (15, 0.9))]
    rows.insert(1, {"update": 8, "frames": 4096, "loss/entropy": 0.1})  # no episodes: not a log line that counts
    b = curve.blocks(_run(tmp_path, rows), 10)
    assert [(x["first"], x["last"], x["frames"]) for x in b] == [(1, 10, 5120), (11, 15, 7680)]
    assert b[0]["success"] == pytest.approx(0.3) and b[0]["steps"] == pytest.approx(75.0)
    assert b[1]["success"] == pytest.approx(0.9) and b[0]["imitation"] is None
    text = curve.table([("arm", tmp_path)], 10)
    assert text.splitlines()[2] == "| arm | 1–10 | 5,120 | 0.30 | 75 | 0.90 | – | – |"


def test_a_dagger_runs_action_loss_is_its_imitation_loss(tmp_path):
    rows = [{"update": u, "frames": 512 * u, "episode/success": 0.5, "episode/steps": 9.0, "loss/action_loss": a,
             "loss/accuracy": 0.6} for u, a in ((5, 0.2), (6, 0.4))]
    assert curve.blocks(_run(tmp_path / "il", rows), 10)[0]["imitation"] == pytest.approx(0.3)
    ppo = [{**r, "loss/imitation": 0.9} for r in rows]  # a PPO run's action loss is its surrogate, not imitation
    ppo = [{k: v for k, v in r.items() if k != "loss/accuracy"} for r in ppo]
    assert curve.blocks(_run(tmp_path / "ppo", ppo), 10)[0]["imitation"] == pytest.approx(0.9)
    plain = [{k: v for k, v in r.items() if k != "loss/imitation"} for r in ppo]
    assert curve.blocks(_run(tmp_path / "plain", plain), 10)[0]["imitation"] is None


def test_a_resumed_runs_repeated_updates_count_once_as_the_later_record(tmp_path):
    first = [{"update": u, "frames": 512 * u, "episode/success": 0.0, "episode/steps": 5.0} for u in (4, 8, 12)]
    again = [{"update": u, "frames": 512 * u, "episode/success": 1.0, "episode/steps": 5.0} for u in (12, 16)]  # resumed at 8
    b = curve.blocks(_run(tmp_path, first + again), 10)
    assert [(x["first"], x["last"], x["success"]) for x in b] == [(1, 8, 0.0), (11, 16, 1.0)]


def test_a_folder_without_metrics_is_named(tmp_path):
    with pytest.raises(SystemExit, match="has no metrics.jsonl"):
        curve.blocks(tmp_path, 10)
    with pytest.raises(SystemExit, match="no logged training episodes"):
        curve.blocks(_run(tmp_path / "r", [{"update": 1, "frames": 1}]), 10)
