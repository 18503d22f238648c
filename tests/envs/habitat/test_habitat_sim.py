"""The real simulator: skipped unless habitat-sim, habitat-lab and habitat's test scenes are present."""

from pathlib import Path

import pytest

habitat_sim = pytest.importorskip("habitat_sim")
habitat = pytest.importorskip("habitat")

TEST_EPISODES = Path("data/datasets/pointnav/habitat-test-scenes/v1/{split}/{split}.json.gz")


@pytest.mark.skipif(not Path(str(TEST_EPISODES).format(split="train")).is_file(),
                    reason="habitat test scenes not downloaded (python -m habitat_sim.utils.datasets_download --uids habitat_test_scenes habitat_test_pointnav_dataset)")
def test_habitat_env_contract():
    from rfsg.envs.config import EnvConfig
    from rfsg.envs.habitat.env import HabitatImageNavEnv

    cfg = EnvConfig(backend="habitat", max_steps=20, num_actions=5)
    cfg.habitat.data_path = str(TEST_EPISODES)
    env = HabitatImageNavEnv(cfg, seed=0, split="train")
    obs, info = env.reset(seed=0)
    assert obs["rgb"].shape == (128, 128, 3) and obs["imagegoal"].shape == (128, 128, 3)
    assert env.observation_space.contains(obs) and "distance_to_goal" in info
    for action in (1, 2, 4, 3):
        obs, reward, terminated, truncated, info = env.step(action)
        assert not terminated
    obs, reward, terminated, truncated, info = env.step(0)
    assert terminated and {"success", "spl", "soft_spl", "path_length", "collisions", "episode_id"} <= set(info)
    assert 0 <= info["spl"] <= 1 and info["steps"] == 5
    env.close()
