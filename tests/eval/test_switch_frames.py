"""benchmarks/switch_frames.py: STOP switches compared on the same frames of an agent's own val episodes."""

import importlib.util
from pathlib import Path

import numpy as np
import pytest

from rfsg.rl.rollout_pairs import record_checkpoint_pairs

ROOT = Path(__file__).parents[2]
FILM = ROOT / "rfsg/data/checkpoints/film_ppo_64_v1.pt"
spec = importlib.util.spec_from_file_location("switch_frames", ROOT / "benchmarks" / "switch_frames.py")
bench = importlib.util.module_from_spec(spec)
spec.loader.exec_module(bench)


def test_rates_and_tp_at_fp_by_hand():
    margin = np.array([2.0, 0.5, -1.0, -0.2, 0.3, -3.0, -4.0, -5.0])
    label = np.array([True, True, True, False, False, False, False, False])
    assert bench.rates(margin, label) == (pytest.approx(2 / 3), pytest.approx(1 / 5))
    # at FP 0 the cut is the highest negative (0.3): only 2.0 and 0.5 lie above it; at 1/5, the next one
    # down (-0.2), and -1.0 still lies below it; at 2/5, -3.0, and all three positives lie above it
    assert bench.tp_at_fp(margin, label, 0.0) == pytest.approx(2 / 3)
    assert bench.tp_at_fp(margin, label, 0.2) == pytest.approx(2 / 3)
    assert bench.tp_at_fp(margin, label, 0.4) == pytest.approx(1.0)
    f = bench.figures_of(margin, label, None)
    assert f["tp_at_reference_fp"] == pytest.approx(f["tp"])  # at its own FP rate, its own TP here
    assert f["auc"] == pytest.approx(13 / 15)  # 15 (positive, negative) pairs, 2 ranked wrong: -1.0 < -0.2, 0.3


@pytest.fixture(scope="module")
def frames():
    pairs, policy, cfg = record_checkpoint_pairs(FILM, "val", 1500, 2, 0)
    return policy, pairs, cfg.env


def test_the_shipped_switch_fires_at_the_goals_view_and_reads_the_goal(frames):
    """On the FiLM agent's own val frames its switch tells the goal's view apart (measured AUC 0.96 on these
    1,500 frames, 43 at the goal's view); the same frames under another episode's goal (the control) 0.37."""
    policy, pairs, env = frames
    assert env.split == "val"  # record_checkpoint_pairs: the agent's own val episodes
    rows, goals, label, d = bench.frame_labels(pairs, env.stop_label_radius, env.stop_label_angle)
    assert len(rows) == len(pairs.obs) and 0 < label.sum() < len(label)
    assert (d[label] < env.stop_label_radius).all()
    near = bench.frame_labels(pairs, env.stop_label_radius, env.stop_label_angle, near=2.0)
    assert 0 < len(near[0]) < len(rows) and (near[3] < 2.0).all() and near[2].sum() == label.sum()
    def margins(goal_of_row):
        return bench.margins_of(policy, policy.supervision, bench.embeddings(policy, pairs, rows, goal_of_row))

    own = bench.figures_of(margins(goals), label, None)
    swapped = bench.figures_of(margins((goals + 1) % len(pairs.goals)), label, None)
    assert own["auc"] > 0.85 and own["auc"] > swapped["auc"] + 0.2, (own, swapped)
    assert own["fp"] < 0.05


def test_refit_head_fits_the_label_and_starts_from_the_head(frames):
    """refit_head trains a copy: the original is untouched, and on the frames it was refitted on the copy's
    STOP output fits the label at least as well as the original (BCE)."""
    import torch

    policy, pairs, env = frames
    rows, goals, label, _ = bench.frame_labels(pairs, env.stop_label_radius, env.stop_label_angle)
    visual = bench.embeddings(policy, pairs, rows, goals)
    before = {k: v.clone() for k, v in policy.supervision.state_dict().items()}
    head = bench.refit_head(policy.supervision, visual, label, steps=200)
    assert all(torch.equal(v, policy.supervision.state_dict()[k]) for k, v in before.items())
    bce = lambda h: torch.nn.functional.binary_cross_entropy_with_logits(  # noqa: E731
        h(visual)[:, bench.STOP_SUCCESS], torch.as_tensor(label, dtype=torch.float32)).item()
    with torch.no_grad():
        assert bce(head) < bce(policy.supervision.float()), (bce(head), bce(policy.supervision))
