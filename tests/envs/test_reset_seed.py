"""An explicit reset seed replaces the constructor seed: a later autoreset must not replay episode 0."""

from rfsg.envs.imagenav import ImageNavEnv


def test_autoreset_after_seeded_reset_moves_on():
    env = ImageNavEnv(episodes="test_easy", resolution=64, seed=3, version="v0")
    try:
        _, info0 = env.reset(seed=0)
        first = env.episode.episode_id
        env.reset()
        assert env.episode.episode_id != first
        env.reset(seed=0)
        assert env.episode.episode_id == first
    finally:
        env.close()
