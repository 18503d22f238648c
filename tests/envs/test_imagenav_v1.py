"""rfsg/ImageNav-v1 in the renderer: paintings are detected, goals show a landmark, v0 renders as before."""

import math

import gymnasium as gym
import numpy as np
import pytest

import rfsg  # noqa: F401  (registers rfsg/ImageNav-v0 and -v1)
from rfsg.envs.episodes import episode_set_path, generate_episodes, load_episodes, sample_episode, save_episodes
from rfsg.envs.geodesic import FreeSpace
from rfsg.envs.scenes import PAINTING_CLASS
from rfsg.envs.scenes_v1 import make_scene_v1


@pytest.fixture(scope="module")
def env_v1():
    e = gym.make("rfsg/ImageNav-v1", split="test", resolution=64).unwrapped
    yield e
    e.close()


def _load(env, scene):
    """Play an episode of ``scene`` (goal at any free cell) so the env builds its world."""
    from rfsg.envs.episodes import Episode, yaw_quaternion

    space = FreeSpace(scene, 0.2, 0.1)
    x, z = space.centres[space.free][0]
    q = yaw_quaternion(0.0)
    ep = Episode("probe", scene.scene_id, [float(x), 0.0, float(z)], q, [{"position": [float(x), 0.0, float(z)]}],
                 {"goal_rotation": q})
    env.reset(options={"episode": ep})


def test_paintings_are_detected_as_their_own_class(env_v1):
    env = env_v1
    scene = make_scene_v1("test", 3)
    _load(env, scene)
    assert env.observation_space["detections"].high[0, 5] == PAINTING_CLASS == 11
    seen = 0
    for k, p in enumerate(scene.paintings):
        # Stand 1.5 m in front of the painting and look at it (a painting hangs at eye level).
        x, z = p.x + 1.5 * math.cos(p.dir), p.z - 1.5 * math.sin(p.dir)
        env.agent.pos, env.agent.dir = np.array([x, 0.0, z]), p.dir + math.pi
        rows = env.ground_truth_boxes()
        big = rows[rows[:, 6] > 0.02 * 64 * 64]  # a 0.6-1 m painting at 1.5 m covers 4-12%
        assert PAINTING_CLASS in big[:, 5], (k, p, rows)
        box = big[big[:, 5] == PAINTING_CLASS][0]
        assert abs((box[0] + box[2]) / 2 - 0.5) < 0.1  # centred in the view, as it should be
        seen += 1
    assert seen == len(scene.paintings) >= len(scene.rooms)
    # The detections observation carries them too.
    obs, _ = env.reset(options={"episode": env.episode})
    env.agent.pos, env.agent.dir = np.array([x, 0.0, z]), scene.paintings[-1].dir + math.pi
    obs, *_ = env.step(2)
    obs, *_ = env.step(3)
    n = int(obs["num_detections"][0])
    assert PAINTING_CLASS in obs["detections"][:n, 5]


def test_shipped_v1_goals_are_informative(env_v1):
    env = env_v1
    share = []
    for d in ("easy", "medium", "hard"):
        for ep in load_episodes(episode_set_path(f"v1/test_{d}"))[:8]:
            assert ep.scene_id.startswith("v1/test/") and ep.episode_id.startswith("v1_test_")
            obs, _ = env.reset(options={"episode": ep})
            px = env.view_instance_pixels(*ep.goal_xz, ep.goal_dir)
            share.append(px.max() / 64**2)
    assert min(share) >= 0.008  # the rule is 1% at 128 px; 64 px rounds a little


def test_informative_goal_rule_rejects_and_retries():
    scene = make_scene_v1("test", 5)
    space = FreeSpace(scene, 0.2, 0.1)
    kw = dict(min_distance=1.5, max_distance=10.0, hfov=90.0, min_view_depth=1.5)
    calls = []

    def never(x, z, h):
        calls.append(h)
        return False

    assert sample_episode(scene, space, np.random.default_rng(0), "e", goal_ok=never, tries=5, **kw) is None
    assert len(calls) >= 5  # every heading that passed the depth test was asked
    accepted = []

    def second(x, z, h):  # reject the first heading asked, accept the next
        accepted.append(len(accepted) >= 1)
        return accepted[-1]

    ep, _ = sample_episode(scene, space, np.random.default_rng(0), "e", goal_ok=second, **kw)
    assert accepted[:2] == [False, True]
    # Without a rule the v0 path draws exactly as before (same rng calls as the shipped v0 files).
    a, _ = sample_episode(scene, space, np.random.default_rng(1), "e", **kw)
    b, _ = sample_episode(scene, space, np.random.default_rng(1), "e", goal_ok=None, **kw)
    assert a == b


def test_sampled_v1_training_goals_show_a_landmark():
    env = gym.make("rfsg/ImageNav-v1", split="train", resolution=64, num_scenes=5).unwrapped
    try:
        env.reset(seed=0)
        for _ in range(6):
            env.reset()
            ep = env.episode
            assert ep.scene_id.startswith("v1/train/")
            px = env.view_instance_pixels(*ep.goal_xz, ep.goal_dir)
            assert px.max() >= 0.01 * 64**2
    finally:
        env.close()


def test_v1_episode_in_a_v0_env_says_which_version(env):
    ep = load_episodes(episode_set_path("v1/test_easy"))[0]
    with pytest.raises(ValueError, match="env.version=v1"):
        env.reset(options={"episode": ep})
    env.reset(seed=0)


def test_shipped_v1_set_regenerates_byte_identically(env_v1, tmp_path):
    from rfsg.envs.imagenav import ImageNavEnv

    checker = ImageNavEnv(version="v1", resolution=128).goal_checker
    save_episodes(generate_episodes("test", 0, 50, "easy", version="v1", goal_ok_for=checker), tmp_path / "e.json.gz")
    assert (tmp_path / "e.json.gz").read_bytes() == episode_set_path("v1/test_easy").read_bytes()


def test_v0_renders_are_unchanged(env):
    # Taken before v1 existed: test_easy_0000..2 at 64 px, goal image mean RGB and the goal detections.
    expected = {"test_easy_0000": ([178.063, 177.7, 177.504], [[0.2812, 0.625, 0.4219, 0.8438, 1.0, 3.0],
                                                                [0.4375, 0.5, 0.4531, 0.5312, 1.0, 0.0]], 2),
                "test_easy_0001": ([191.522, 191.837, 192.052], [[0.5469, 0.7188, 0.7188, 0.9531, 1.0, 8.0]], 1),
                "test_easy_0002": ([130.139, 108.968, 101.968], [[0.0156, 0.6094, 0.3125, 0.9062, 1.0, 1.0],
                                                                [0.3906, 0.5469, 0.6094, 0.7969, 1.0, 10.0]], 7)}
    assert env.observation_space["detections"].high[0, 5] == 10  # v0's 11 classes
    for ep in load_episodes(episode_set_path("test_easy"))[:3]:
        obs, _ = env.reset(options={"episode": ep})
        mean, rows, n = expected[ep.episode_id]
        assert obs["imagegoal"].reshape(-1, 3).mean(0) == pytest.approx(mean, abs=0.05)
        assert int(obs["imagegoal_num_detections"][0]) == n
        assert obs["imagegoal_detections"][: len(rows)] == pytest.approx(np.array(rows), abs=1e-3)
    assert not env.scene.paintings


def test_registered_ids_pin_their_version():
    import rfsg  # noqa: F401

    for version in ("v0", "v1"):
        env = gym.make(f"rfsg/ImageNav-{version}", split="val", resolution=32).unwrapped
        try:
            assert env.cfg.version == version
            env.reset(seed=0)
            assert env.scene.scene_id.startswith("val/" if version == "v0" else "v1/val/")
        finally:
            env.close()


def test_eval_and_configs_select_v1_sets():
    import dataclasses

    from rfsg.config import Config
    from rfsg.eval.evaluate import select_episodes

    cfg = Config()
    assert cfg.env.version == "v1"  # v1 is the default benchmark; v0 stays selectable
    for version, prefix in (("v0", "test/"), ("v1", "v1/test/")):
        c = dataclasses.replace(cfg, env=dataclasses.replace(cfg.env, version=version),
                                eval=dataclasses.replace(cfg.eval, split="test", difficulty="all", episodes=2))
        eps = select_episodes(c)
        assert len(eps) == 6 and all(e.scene_id.startswith(prefix) for e in eps)
