"""pretrain.rollout_policy: the frames an agent sees on its own training episodes as the fusion fit's pairs
(rfsg.rl.rollout_pairs)."""

import numpy as np
import pytest
import torch

from rfsg.config import load_config
from rfsg.envs.imagenav import ImageNavEnv
from rfsg.errors import ConfigError
from rfsg.models import build_policy
from rfsg.rl.pretrain import pretrain, sample_batch
from rfsg.rl.rollout_pairs import record_rollout_pairs
from tests.rl.test_pretrain_shared_view import TINY

FRAMES, ENVS, SEED = 48, 2, 7


@pytest.fixture(scope="module")
def recorded():
    cfg = load_config(None, [*TINY, f"seed={SEED}"])
    torch.manual_seed(0)
    policy = build_policy(cfg, device="cpu").eval()
    return cfg, policy, record_rollout_pairs(policy, cfg.env, FRAMES, ENVS, SEED, "cpu")


def test_every_frame_belongs_to_one_episode_with_its_goal(recorded):
    _, _, pairs = recorded
    episodes = len(pairs.goals)
    assert len(pairs.obs) == FRAMES == pairs.obs_start[-1] == len(pairs.dist) == len(pairs.obs_pose)  # none beyond inf m
    assert episodes >= ENVS and list(pairs.goal_scene) == list(range(episodes))
    np.testing.assert_array_equal(pairs.dist_start, pairs.obs_start)
    assert np.all(np.diff(pairs.obs_start) >= 1) and np.isfinite(pairs.dist).all()
    # no expert labels: a run that read them would fail loudly, not learn from zeros
    assert (pairs.action == -1).all() and not pairs.visible.any()


def _first_observation(cfg, seed):
    env = ImageNavEnv(config=cfg.env, seed=seed)
    try:
        obs, info = env.reset(seed=seed)
        return obs, info, env.episode
    finally:
        env.close()


def test_the_first_frames_are_the_seeded_envs_first_observation(recorded):
    """Env i is seeded SEED + i (make_vector_env): a lone env reset with SEED shows episode 0's first view, goal
    and distance; env 1's first episode (seeded SEED + 1) follows env 0's, and starts elsewhere."""
    cfg, _, pairs = recorded
    obs, info, ep = _first_observation(cfg, SEED)
    np.testing.assert_array_equal(pairs.obs[0], obs["rgb"])
    np.testing.assert_array_equal(pairs.goals[0], obs["imagegoal"])
    assert pairs.dist[0] == pytest.approx(info["distance_to_goal"], abs=1e-5)
    np.testing.assert_allclose(pairs.goal_pose[0], [*ep.goal_xz, ep.goal_dir], atol=1e-5)
    other, _, _ = _first_observation(cfg, SEED + 1)
    assert not np.array_equal(other["rgb"], obs["rgb"])
    firsts = [g for g in range(len(pairs.goals)) if np.array_equal(pairs.obs[pairs.obs_start[g]], other["rgb"])]
    assert len(firsts) == 1 and firsts[0] > 0 and np.array_equal(pairs.goals[firsts[0]], other["imagegoal"])


def test_recording_is_reproducible_and_the_seed_matters(recorded):
    cfg, policy, pairs = recorded
    again = record_rollout_pairs(policy, cfg.env, FRAMES, ENVS, SEED, "cpu")
    np.testing.assert_array_equal(again.obs, pairs.obs)
    np.testing.assert_array_equal(again.obs_pose, pairs.obs_pose)
    other = record_rollout_pairs(policy, cfg.env, FRAMES, ENVS, SEED + 100, "cpu")
    assert not np.array_equal(other.obs, pairs.obs)


def test_batches_are_drawn_from_the_recorded_episodes(recorded):
    _, _, pairs = recorded
    goal_ids, rows, labels, _ = sample_batch(pairs, np.random.default_rng(0), 4, 6, 0.35, 1.0, np.inf)
    scene_of_row = np.searchsorted(pairs.obs_start, rows, side="right") - 1
    np.testing.assert_array_equal(scene_of_row, np.repeat(pairs.goal_scene[goal_ids], 6))
    assert labels.shape == (24, 6)


def test_episodes_that_never_come_near_enough_are_dropped(recorded):
    cfg, policy, pairs = recorded
    limit = float(np.median([pairs.dist[a:b].min() for a, b in zip(pairs.obs_start[:-1], pairs.obs_start[1:])]))
    near = record_rollout_pairs(policy, cfg.env, FRAMES, ENVS, SEED, "cpu", max_distance=limit)
    kept = [g for g in range(len(pairs.goals)) if pairs.dist[pairs.obs_start[g]:pairs.obs_start[g + 1]].min() <= limit]
    assert 0 < len(kept) < len(pairs.goals)
    np.testing.assert_array_equal(near.goals, pairs.goals[kept])
    sample_batch(near, np.random.default_rng(0), 4, 6, 0.35, 1.0, limit)  # every goal has a frame to draw


@pytest.mark.parametrize("extra, match", [(["pretrain.trainable=all"], "trainable=fusion"),
                                          (["pretrain.trainable=fusion", "pretrain.action_coef=0",
                                            "pretrain.visible_fraction=0.6"], "visible_fraction=0"),
                                          (["pretrain.trainable=fusion", "pretrain.action_coef=0",
                                            "pretrain.rollout_frames=0"], "rollout_frames")])
def test_rollout_pairs_outside_the_fusion_fit_are_refused(tmp_path, extra, match):
    with pytest.raises(ConfigError, match=match):
        pretrain(load_config(None, [*TINY, "pretrain.rollout_policy=x.pt", "train.init_from=x.pt", *extra,
                                    f"train.run_dir={tmp_path}"]))
