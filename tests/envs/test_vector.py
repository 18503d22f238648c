"""AsyncVectorEnv with forkserver workers: SAME_STEP autoreset, final_info metrics, episode sharing, seeds."""

import numpy as np

from rfsg.envs import make_vector_env
from rfsg.envs.config import EnvConfig
from rfsg.envs.episodes import episode_set_path, load_episodes
from rfsg.envs.vector import split_episodes


def test_split_is_round_robin_and_deterministic():
    assert split_episodes(list(range(7)), 3) == [[0, 3, 6], [1, 4], [2, 5]]


def test_vector_env_runs_episodes_and_reports_final_info():
    eps = load_episodes(episode_set_path("test_easy"))[:4]
    envs = make_vector_env(EnvConfig(split="test", resolution=32, max_steps=60, version="v0"), 2, seed=3, episodes=eps)
    try:
        obs, infos = envs.reset()
        assert obs["rgb"].shape == (2, 32, 32, 3) and obs["detections"].shape == (2, 16, 6)
        first_goals = obs["imagegoal"].copy()
        finished = {0: [], 1: []}
        for _ in range(200):
            actions = np.array(envs.call("oracle_action"))
            obs, reward, term, trunc, infos = envs.step(actions)
            if "final_info" in infos:
                fi = infos["final_info"]
                for i in np.flatnonzero(fi["_success"]):
                    finished[i].append((fi["episode_id"][i], fi["success"][i], fi["spl"][i]))
                    # SAME_STEP: the returned observation already belongs to the next episode, which
                    # alternates between the worker's two episodes.
                    assert np.array_equal(obs["imagegoal"][i], first_goals[i]) == (len(finished[i]) % 2 == 0)
            if all(len(v) >= 2 for v in finished.values()):
                break
        # Worker i plays episodes i, i + 2, ... in order.
        assert [e[0] for e in finished[0][:2]] == [eps[0].episode_id, eps[2].episode_id]
        assert [e[0] for e in finished[1][:2]] == [eps[1].episode_id, eps[3].episode_id]
        assert all(s == 1.0 and spl > 0.5 for v in finished.values() for _, s, spl in v)
    finally:
        envs.close()


def test_workers_are_seeded_seed_plus_i():
    envs = make_vector_env(EnvConfig(split="val", resolution=32), 2, seed=11)
    try:
        obs, _ = envs.reset()
        episodes = envs.get_attr("episode")
    finally:
        envs.close()
    from rfsg.envs.imagenav import ImageNavEnv

    env = ImageNavEnv(split="val", resolution=32, seed=12)
    try:
        local, _ = env.reset()
        assert env.episode == episodes[1] and episodes[0] != episodes[1]
        # Bit-identical images in a forkserver worker and in this process.
        for key in ("rgb", "imagegoal", "detections"):
            np.testing.assert_array_equal(obs[key][1], local[key])
    finally:
        env.close()
