"""Issue 22 item 4, pretraining on pairs that share a view: visibility flags, landmark views, the
visible-pair sampler, the masked direction loss, observation augmentation, the direction metric and
the wrong-goal control."""

import math

import numpy as np
import pytest
import torch

from rfsg.config import load_config
from rfsg.envs.visibility import sees
from rfsg.models.supervision import supervision_loss
from rfsg.rl.pretrain import (LANDMARK_RANGE, _wrong_goals, augment, direction_class, evaluate_pairs,
                              render_view_pairs, sample_batch)

TINY = ["env.version=v1", "env.resolution=64", "env.num_actions=4", "env.detections=false", "model.fusion=film",
        "model.scene_graph=false", "model.distill=false", "model.supervision=true", "train.num_threads=1",
        "pretrain.scenes=2", "pretrain.val_scenes=1", "pretrain.goals_per_scene=3", "pretrain.near_per_goal=2",
        "pretrain.far_per_scene=6", "pretrain.landmark_per_goal=3", "pretrain.batch_goals=4",
        "pretrain.obs_per_goal=6", "pretrain.eval_batches=2"]


@pytest.fixture(scope="module")
def pairs():
    return render_view_pairs(load_config(None, TINY), "train", 2, seed=0)


def _scene_walls(pairs, g):
    from rfsg.envs.episodes import scene_indices
    from rfsg.envs.scenes import scene_of

    ec = load_config(None, TINY).env
    index = scene_indices("train", ec.num_scenes, ec.min_rooms, ec.max_rooms)[pairs.goal_scene[g]]
    return scene_of("v1", "train", index).wall_segments()


def test_visible_flags_are_the_visibility_of_each_pair(pairs):
    assert pairs.visible.dtype == bool and pairs.visible.shape == pairs.dist.shape
    for g in range(len(pairs.goals)):
        s = pairs.goal_scene[g]
        rows = np.arange(pairs.obs_start[s], pairs.obs_start[s + 1])
        walls = _scene_walls(pairs, g)
        want = [sees(walls, pose[:2], pose[2], pairs.goal_pose[g:g + 1, :2], 90.0)[0] for pose in pairs.obs_pose[rows]]
        np.testing.assert_array_equal(pairs.visibility(np.array([g]), rows), want)
    assert 0 < pairs.visible.mean() < 1


def test_landmark_views_face_the_goal_from_afar(pairs):
    # per scene: goals x (near_per_goal + landmark_per_goal) poses, then far_per_scene; the landmark
    # views of goal j follow its near views
    g = 0
    s = pairs.goal_scene[g]
    first = pairs.obs_start[s] + 2  # after goal 0's two near views
    gx, gz, _ = pairs.goal_pose[g]
    d = pairs.distances(g)
    for row in range(first, first + 3):
        x, z, h = pairs.obs_pose[row]
        assert LANDMARK_RANGE[0] - 0.15 <= d[row - pairs.obs_start[s]] <= LANDMARK_RANGE[1] + 0.15
        bearing = math.atan2(-(gz - z), gx - x)
        assert abs((h - bearing + math.pi) % (2 * math.pi) - math.pi) <= math.pi / 12 + 1e-5
        assert pairs.labels(g, np.array([row]), 1.0, math.radians(30))[0, 5] == 0.0  # never a STOP


def test_visible_fraction_draws_visible_pairs(pairs):
    rng = np.random.default_rng(0)
    goal_ids, rows, labels, _ = sample_batch(pairs, rng, 8, 6, 0.0, 1.0, 8.0, math.pi, visible_fraction=1.0)
    vis = pairs.visibility(goal_ids, rows)
    has_visible = np.repeat([pairs.visible[pairs.dist_start[g]:pairs.dist_start[g + 1]].any() for g in goal_ids], 6)
    assert vis[has_visible].all()
    plain = pairs.visibility(*sample_batch(pairs, np.random.default_rng(0), 64, 6, 0.0, 1.0, 8.0)[:2])
    assert plain.mean() < 0.9  # without it many pairs share no view


def test_shares_view_is_in_view_with_headings_close(pairs):
    yaw = math.radians(60)
    for g in range(len(pairs.goals)):
        s = pairs.goal_scene[g]
        rows = np.arange(pairs.obs_start[s], pairs.obs_start[s + 1])
        want = [bool(v) and abs((pairs.goal_pose[g, 2] - h + math.pi) % (2 * math.pi) - math.pi) <= yaw
                for v, h in zip(pairs.visibility(np.array([g]), rows), pairs.obs_pose[rows, 2])]
        np.testing.assert_array_equal(pairs.shares_view(g, yaw), want)
        np.testing.assert_array_equal(pairs.visibility(np.array([g]), rows, yaw), want)
        np.testing.assert_array_equal(pairs.shares_view(g), pairs.visibility(np.array([g]), rows))
    both = np.concatenate([pairs.shares_view(g, yaw) for g in range(len(pairs.goals))])
    assert 0 < both.sum() < pairs.visible.sum()  # the yaw removes some in-view pairs, not all


def test_visible_fraction_draws_pairs_that_share_a_view(pairs):
    yaw = math.radians(60)
    goal_ids, rows, _, _ = sample_batch(pairs, np.random.default_rng(0), 32, 6, 0.0, 1.0, 8.0, math.pi,
                                        visible_fraction=1.0, view_yaw=yaw)
    has = np.repeat([pairs.shares_view(g, yaw).any() for g in goal_ids], 6)
    assert has.any() and pairs.visibility(goal_ids, rows, yaw)[has].all()
    # the in-view draw alone brings pairs whose headings differ more
    loose = sample_batch(pairs, np.random.default_rng(0), 32, 6, 0.0, 1.0, 8.0, math.pi, visible_fraction=1.0)
    assert not pairs.visibility(*loose[:2], yaw).all()


def test_masked_direction_loss_ignores_pairs_that_share_no_view():
    g = torch.Generator().manual_seed(0)
    pred, target = torch.randn(6, 6, generator=g), torch.randn(6, 6, generator=g)
    target[:, 5] = (target[:, 5] > 0).float()
    mask = torch.tensor([True, False, True, False, False, True])
    base = supervision_loss(pred, target, mask)
    moved = target.clone()
    moved[~mask, 1:5] += 10.0  # the targets of the pairs that share no view
    again = supervision_loss(pred, moved, mask)
    for k in ("position", "heading", "stop"):
        assert again[k] == pytest.approx(base[k].item())
    # by hand: Huber over the masked-in rows only
    huber = torch.nn.functional.smooth_l1_loss(pred[mask, 1:3], target[mask, 1:3])
    assert base["position"].item() == pytest.approx(huber.item())
    # negative control: unmasked, the moved targets change the loss
    assert supervision_loss(pred, moved)["position"] > supervision_loss(pred, target)["position"] + 1.0
    inside = target.clone()
    inside[mask, 1:3] += 10.0
    assert supervision_loss(pred, inside, mask)["position"] > base["position"] + 1.0


def test_augment_shifts_and_jitters_deterministically():
    g = torch.Generator().manual_seed(0)
    img = torch.randint(0, 256, (4, 16, 16, 3), dtype=torch.uint8, generator=g)
    assert torch.equal(augment(img, torch.Generator().manual_seed(1), 0, 0.0), img)
    a = augment(img, torch.Generator().manual_seed(1), 3, 0.0)
    b = augment(img, torch.Generator().manual_seed(1), 3, 0.0)
    assert torch.equal(a, b) and a.dtype == torch.uint8 and a.shape == img.shape
    # a pure shift: every image's interior is the original moved by some (dy, dx) within 3 px
    for k in range(4):
        assert any(torch.equal(a[k, 3:13, 3:13], img[k, 3 - dy:13 - dy, 3 - dx:13 - dx])
                   for dy in range(-3, 4) for dx in range(-3, 4))
    assert not torch.equal(a, img)
    j = augment(img, torch.Generator().manual_seed(2), 0, 0.3).float()
    ratio = (j.mean(dim=(1, 2)) / img.float().mean(dim=(1, 2)))
    assert ((ratio > 0.45) & (ratio < 1.75)).all() and (ratio - 1).abs().max() > 0.02


def test_direction_class_by_hand():
    fwd = torch.tensor([1.0, 1.0, 1.0, 1.0, -1.0])
    left = torch.tensor([0.0, 0.2, 0.5, -0.5, 0.1])  # 0, 11.3, 26.6, -26.6, 174 degrees
    assert direction_class(fwd, left).tolist() == [1, 1, 0, 2, 0]


def test_evaluation_reports_direction_and_the_wrong_goal_control(pairs):
    from rfsg.models import build_policy

    wrong = _wrong_goals(pairs, np.arange(len(pairs.goals)))
    assert (pairs.goal_scene[wrong] != pairs.goal_scene).all()
    cfg = load_config(None, TINY)
    torch.manual_seed(0)
    policy = build_policy(cfg)
    batches = [sample_batch(pairs, np.random.default_rng(k), 4, 6, 0.3, 1.0, 8.0, math.radians(30), 0.5) for k in range(2)]
    m = evaluate_pairs(policy, pairs, batches, "cpu", 1.0)
    for k in ("direction_accuracy", "direction_majority", "stop_auc", "visible_share"):
        assert k in m and f"wrong_goal/{k}" in m
    assert 0 < m["visible_share"] <= 1 and m["visible_share"] == m["wrong_goal/visible_share"]
    assert m["direction_majority"] >= 1 / 3
    assert m["stop_auc"] != m["wrong_goal/stop_auc"]  # the goal image does reach the head
