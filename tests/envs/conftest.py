import pytest


@pytest.fixture(scope="session")
def env():
    """One real MiniWorld ImageNav env (64 px, test split) shared by the tests that only reset and step it."""
    from rfsg.envs.imagenav import ImageNavEnv

    e = ImageNavEnv(split="test", resolution=64, seed=0)
    yield e
    e.close()
