import pytest


@pytest.fixture(scope="session")
def env():
    """One real MiniWorld ImageNav env (64 px, test split) shared by the tests that only reset and step it.
    It is v0's: these tests pin numbers of v0 scenes and episodes (v1 has tests/envs/test_imagenav_v1.py)."""
    from rfsg.envs.imagenav import ImageNavEnv

    e = ImageNavEnv(split="test", resolution=64, seed=0, version="v0")
    yield e
    e.close()
