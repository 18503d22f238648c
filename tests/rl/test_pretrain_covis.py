"""The training-only targets of rfsg pretrain (issue 22 item 4): for the dense co-visibility target, cell
objects from the id pass, co-visibility labels, the stage maps the head reads and a head that learns
them; for the in-view target, a head that learns whether the goal position is in view."""

import math

import numpy as np
import pytest
import torch

from rfsg.config import load_config
from rfsg.rl.pretrain import (COVIS_CELL, ViewPairs, cell_objects, evaluate_pairs, make_training_heads, pair_predictions,
                              pretrain, render_view_pairs, sample_batch)
from tests.rl.helpers import PRETRAIN_TINY

TINY = [*PRETRAIN_TINY, "pretrain.near_per_goal=4"]  # two views within the success distance per goal


@pytest.fixture(scope="module")
def pairs():
    return render_view_pairs(load_config(None, TINY), "train", 2, seed=0)


def test_cell_objects_by_hand():
    ids = np.zeros((32, 32), np.uint8)
    ids[:16, :16] = 5                      # fills the top-left cell
    ids[:16, 16:16 + 7] = 7                # 7 x 16 = 44% of the top-right cell
    ids[16:, :2] = 9                       # 12.5% of the bottom-left cell: below the 25% cover
    ids[16:, 2:8] = 3                      # 37.5% of it: the most frequent object there
    ids[20:22, 20:22] = 4                  # 4 pixels of the bottom-right cell: background
    assert cell_objects(ids).tolist() == [[5, 7], [3, 0]]


def test_covisibility_by_hand():
    n, c = 3, 2
    cells = np.array([[[1, 0], [2, 3]], [[0, 0], [0, 2]], [[3, 3], [1, 1]]], np.uint8)
    goal_objects = np.zeros((2, 256), bool)
    goal_objects[0, [1, 3]] = True         # goal 0 shows objects 1 and 3
    goal_objects[1, 2] = True              # goal 1 shows object 2
    zeros = np.zeros(0)
    pairs = ViewPairs(np.zeros((n, 4, 4, 3), np.uint8), np.zeros((n, 3)), np.array([0, n]), np.zeros((2, 4, 4, 3), np.uint8),
                      np.zeros((2, 3)), np.array([0, 0]), zeros, zeros, np.array([0, 0, 0]), zeros.astype(bool),
                      cells, goal_objects, np.ones((n, c, c), np.float16))
    got = pairs.covisibility(np.array([0, 1]), np.array([0, 2, 0, 1]))  # K = 2 rows per goal
    want = [[[1, 0], [0, 1]], [[1, 1], [1, 1]],    # goal 0: row 0, row 2
            [[0, 0], [1, 0]], [[0, 0], [0, 1]]]    # goal 1: row 0, row 1
    assert got.shape == (4, c, c) and got.tolist() == want


def test_rendered_cells_and_goal_objects(pairs):
    """Every goal image of v1 shows a landmark object, and the co-visible share of an observation is
    higher within the success distance facing the goal than 3 m or more away (negative control)."""
    assert pairs.obs_cells.shape == (len(pairs.obs), 64 // COVIS_CELL, 64 // COVIS_CELL)
    assert pairs.goal_objects[:, 1:].any(1).mean() >= 0.8 and not pairs.goal_objects[:, 0].any()
    near, far = [], []
    for g in range(len(pairs.goals)):
        s = pairs.goal_scene[g]
        rows = np.arange(pairs.obs_start[s], pairs.obs_start[s + 1])
        share = pairs.covisibility(np.array([g]), rows).mean(axis=(1, 2))
        d = pairs.distances(g)
        err = np.abs((pairs.obs_pose[rows, 2] - pairs.goal_pose[g, 2] + np.pi) % (2 * np.pi) - np.pi)
        near += share[(d < 1.0) & (err < math.radians(30))].tolist()
        far += share[np.isfinite(d) & (d > 3.0)].tolist()
    assert len(near) >= 2 and len(far) >= 5
    assert np.mean(near) > 0.1 and np.mean(near) > 5 * np.mean(far), (np.mean(near), np.mean(far))


def test_capture_stages_yields_each_stage_map_inside_the_block_only(pairs):
    from rfsg.models import build_policy

    cfg = load_config(None, [*TINY, "pretrain.covis_coef=1", "pretrain.inview_coef=1"])
    policy = build_policy(cfg, device="cpu").eval()
    obs = {"rgb": torch.from_numpy(pairs.obs[:4]), "imagegoal": torch.from_numpy(pairs.goals[[0, 0, 1, 1]])}
    masks = torch.zeros(4, 1)
    with torch.no_grad():
        with policy.encoder.capture_stages() as maps:
            visual, *_ = policy.encoder(obs, {}, masks)
        policy.encoder(obs, {}, masks)  # outside the block: nothing captured
        *_, extra = pair_predictions(policy, pairs, np.array([0]), np.arange(4), "cpu",
                                     heads=make_training_heads(cfg.pretrain, policy, "cpu"))
    assert [tuple(m.shape) for m in maps] == [(4, 32, 16, 16), (4, 64, 8, 8), (4, 128, 4, 4), (4, 256, 2, 2)]
    assert policy.encoder._captured is None and extra["covis"].shape == (4, 4, 4) and extra["inview"].shape == (4,)


def test_the_heads_learn_the_covis_map_beyond_objectness_the_goal_in_view_and_depth(tmp_path):
    """120 steps with the co-visibility, in-view and depth targets on 2 scenes, 60% of the non-STOP pairs
    with the goal in view as in the shared-view configs. Measured on the training pairs, trained (fresh):
    - co-visibility AUC 0.95 (0.50), 0.86 (0.53) among the cells that show an object, where objectness
      cannot help; with another scene's goal image (the wrong-goal control) 0.76 there: on 6 training
      goals much is memorised from the observation alone, which the held-out val metric of a real run
      separates;
    - in-view AUC 0.73 (0.58), 0.53 with the wrong goal (with the 11% of uniform draws instead of 60%
      the head learns only the prior in this budget);
    - depth relative error 0.31 (0.63) against 0.56 for the best constant on the same cells."""
    from rfsg.models import build_policy
    from rfsg.rl.checkpoint import load_checkpoint

    steps = 120
    cfg = load_config(None, [*TINY, f"train.run_dir={tmp_path}", f"pretrain.steps={steps}", "pretrain.lr=2e-3",
                             f"pretrain.eval_interval={steps}", f"pretrain.checkpoint_interval={steps}", "pretrain.covis_coef=1",
                             "pretrain.inview_coef=1", "pretrain.depth_coef=1", "pretrain.visible_fraction=0.6"])
    saved = load_checkpoint(pretrain(cfg))
    train_pairs = ViewPairs.load(next(tmp_path.glob("pairs_train_*.npz")))
    batches = [sample_batch(train_pairs, np.random.default_rng(100 + i), 4, 4, 0.35, 1.0, 8.0, math.radians(30), 0.6)
               for i in range(12)]
    policy = build_policy(cfg, device="cpu")
    torch.manual_seed(0)
    fresh = evaluate_pairs(policy, train_pairs, batches, "cpu", 1.0, heads=make_training_heads(cfg.pretrain, policy, "cpu"))
    policy.load_state_dict(saved["model"])
    heads = make_training_heads(cfg.pretrain, policy, "cpu")
    for name, head in heads.items():
        head.load_state_dict(saved[f"{name}_head"])
    after = evaluate_pairs(policy, train_pairs, batches, "cpu", 1.0, heads=heads)
    assert after["covis_auc"] > 0.75 and abs(fresh["covis_auc"] - 0.5) < 0.2, (after["covis_auc"], fresh["covis_auc"])
    assert after["covis_object_auc"] > 0.75 and abs(fresh["covis_object_auc"] - 0.5) < 0.25, (after, fresh)
    assert after["covis_object_auc"] > after["wrong_goal/covis_object_auc"], after
    assert after["inview_auc"] > max(0.68, fresh["inview_auc"] + 0.08, after["wrong_goal/inview_auc"]), (after, fresh)
    # depth: the trained head beats the best constant (in log space) on the same cells; the untrained one does not
    assert after["depth_abs_rel"] < 0.8 * after["depth_abs_rel_constant"] < fresh["depth_abs_rel"], (after, fresh)
