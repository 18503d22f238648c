"""The ImageNav env on real MiniWorld: determinism, oracle, collisions, rewards, API contract, errors."""

import dataclasses
import math

import gymnasium as gym
import numpy as np
import pytest

import rfsg  # noqa: F401  (registers rfsg/ImageNav-v0)
from rfsg.config import ConfigError
from rfsg.envs import task
from rfsg.envs.episodes import Episode, episode_set_path, load_episodes, yaw_quaternion

END_KEYS = {"success", "spl", "soft_spl", "distance_to_goal", "path_length", "collisions", "steps", "episode_id",
            "scene_id", "difficulty", "geodesic_distance"}


def _rollout(env, actions):
    frames, poses = [], []
    for a in actions:
        obs, reward, term, trunc, info = env.step(a)
        frames.append(obs)
        poses.append((*env.agent.pos, env.agent.dir, reward))
    return frames, poses


def test_same_seed_same_scene_images_and_trajectory(env):
    actions = np.random.default_rng(0).choice([1, 1, 2, 3, 4], size=20)
    runs = []
    for _ in range(2):
        obs, _ = env.reset(seed=123)
        runs.append((env.scene, obs, *_rollout(env, actions)))
    (s1, o1, f1, p1), (s2, o2, f2, p2) = runs
    assert s1 == s2 and p1 == p2
    for a, b in zip([o1, *f1], [o2, *f2]):
        for k in a:
            np.testing.assert_array_equal(a[k], b[k])
    assert env.reset(seed=124)[0]["imagegoal"].tobytes() != o1["imagegoal"].tobytes()


def test_a_second_env_in_the_process_renders_the_same(env):
    from rfsg.envs.imagenav import ImageNavEnv

    obs, _ = env.reset(seed=7)
    other = ImageNavEnv(split="test", resolution=64, seed=7, version="v0")
    try:
        obs2, _ = other.reset()
        np.testing.assert_array_equal(obs["rgb"], obs2["rgb"])
        np.testing.assert_array_equal(env.step(1)[0]["rgb"], other.step(1)[0]["rgb"])  # each sees its own scene
    finally:
        other.close()


def test_geodesic_oracle_succeeds_with_real_steps(env):
    eps = [e for d in ("easy", "medium", "hard") for e in load_episodes(episode_set_path(f"test_{d}"))[:10]]
    success, spl = [], []
    saved = env.cfg
    env.cfg = dataclasses.replace(saved, detections=False)  # the oracle does not look; halves the render cost
    for ep in eps:
        env.reset(options={"episode": ep})
        for _ in range(500):
            obs, reward, term, trunc, info = env.step(env.unwrapped.oracle_action())
            if term or trunc:
                break
        assert END_KEYS <= set(info)
        success.append(info["success"])
        spl.append(info["spl"])
    env.cfg = saved
    assert np.mean(success) >= 0.95 and np.mean(spl) >= 0.9, (np.mean(success), np.mean(spl))


def _facing_wall_episode(env):
    """An episode whose start is 0.1 m from the west wall of a room, looking at it."""
    room = env.scene.rooms[0]
    x, z = room.min_x + env.cfg.agent_radius + 0.1, (room.min_z + room.max_z) / 2
    ep = env.episode
    return Episode("wall", ep.scene_id, [x, 0.0, z], yaw_quaternion(math.pi), ep.goals, ep.info)


def test_blocked_move_stays_in_place_and_counts_a_collision(env):
    env.reset(seed=5)
    env.reset(options={"episode": _facing_wall_episode(env)})
    start = env.agent.pos.copy()
    obs, reward, term, trunc, info = env.step(task.MOVE_FORWARD)
    np.testing.assert_array_equal(env.agent.pos, start)
    env.step(task.MOVE_BACKWARD)  # away from the wall: free
    assert np.linalg.norm(env.agent.pos - start) == pytest.approx(0.25)
    env.step(task.TURN_LEFT)
    assert task.heading_error(env.agent.dir, math.pi + math.radians(30)) == pytest.approx(0.0, abs=1e-9)
    *_, info = env.step(task.STOP)
    assert info["collisions"] == 1 and info["path_length"] == pytest.approx(0.25) and info["steps"] == 4


def _run_oracle(env, ep):
    env.reset(options={"episode": ep})
    while True:
        obs, reward, term, trunc, info = env.step(env.oracle_action())
        if term or trunc:
            return reward, info


@pytest.mark.parametrize("reward, bug, paid", [("habitat", False, True), ("distance_to_view", False, True),
                                              ("distance_to_view", True, False)])
def test_success_bonus_is_paid_unless_the_official_bug_is_asked_for(env, reward, bug, paid):
    ep = load_episodes(episode_set_path("test_easy"))[0]
    saved = env.cfg
    env.cfg = dataclasses.replace(saved, reward=reward, official_view_match_bug=bug)
    try:
        last, info = _run_oracle(env, ep)
    finally:
        env.cfg = saved
    assert info["success"] == 1.0
    # The STOP step does not move: without a bonus its reward is the slack alone.
    assert (last >= 0.5 * saved.success_reward - 0.01) if paid else last == pytest.approx(saved.slack_reward)


def test_info_contract_and_truncation(env):
    saved = env.cfg
    env.cfg = dataclasses.replace(saved, max_steps=3)
    try:
        obs, info = env.reset(seed=1)
        assert set(info) == {"distance_to_goal"}
        for i in range(3):
            obs, reward, term, trunc, info = env.step(task.TURN_LEFT)
            assert not term and trunc == (i == 2)
    finally:
        env.cfg = saved
    assert END_KEYS <= set(info) and info["success"] == 0.0 and info["steps"] == 3


def test_gym_make_and_check_env():
    from gymnasium.utils.env_checker import check_env

    env = gym.make("rfsg/ImageNav-v0", split="val", resolution=32, num_actions=4)
    try:
        assert env.action_space.n == 4
        check_env(env.unwrapped, skip_render_check=True)
        env.reset(seed=0)
        with pytest.raises(ValueError, match="outside Discrete\\(4\\)"):
            env.step(task.MOVE_BACKWARD)
    finally:
        env.close()


def test_unknown_options_and_splits_list_valid_values():
    from rfsg.envs.imagenav import ImageNavEnv

    with pytest.raises(ConfigError, match="Did you mean 'resolution'.*Valid options: .*max_steps"):
        ImageNavEnv(resolutoin=64)
    with pytest.raises(ConfigError, match="Valid splits: train, val, test, test_unseen"):
        ImageNavEnv(split="testing")


@pytest.mark.parametrize("option, value, message", [
    ("search_seen_within", -0.5, "env.search_seen_within must be >= 0 metres"),
    ("search_view_yaw", 0.0, r"env.search_view_yaw must lie in \(0, 180\]"),
    ("stop_label_distance", -1.0, "env.stop_label_distance must be >= 0"),
    ("stop_label_angle", 200.0, r"env.stop_label_angle must lie in \(0, 180\]"),
    ("near_start_fraction", 1.5, r"env.near_start_fraction must lie in \[0, 1\]"),
])
def test_label_and_search_options_out_of_range_name_the_option(option, value, message):
    from rfsg.envs.config import EnvConfig

    EnvConfig().validate()  # the defaults pass, so the error below comes from the one option changed
    with pytest.raises(ConfigError, match=message):
        dataclasses.replace(EnvConfig(), **{option: value}).validate()


def test_episode_list_plays_in_order(env):
    from rfsg.envs.imagenav import ImageNavEnv

    eps = load_episodes(episode_set_path("val_hard"))[:3]
    env2 = ImageNavEnv(split="val", resolution=32, episodes=eps, version="v0")
    try:
        ids = [env2.reset()[1] and env2.episode.episode_id for _ in range(4)]
    finally:
        env2.close()
    assert ids == [e.episode_id for e in eps] + [eps[0].episode_id]


def test_episode_that_starts_at_the_goal_scores_spl_of_success(env):
    # No stored geodesic distance and start == goal: l = 0, which used to raise ZeroDivisionError.
    from rfsg.envs.imagenav import ImageNavEnv

    ep = load_episodes(episode_set_path("test_easy"))[0]
    ep = Episode(episode_id="at_goal", scene_id=ep.scene_id, start_position=list(ep.goals[0]["position"]),
                 start_rotation=ep.start_rotation, goals=ep.goals, info={"goal_rotation": ep.info["goal_rotation"]})
    env2 = ImageNavEnv(split="test", resolution=32, episodes=[ep], version="v0")
    try:
        env2.reset()
        *_, terminated, _, info = env2.step(0)
    finally:
        env2.close()
    assert terminated and info["geodesic_distance"] == 0.0 and info["path_length"] == 0.0
    assert info["success"] == 1.0 and info["spl"] == 1.0 and info["soft_spl"] == 1.0
