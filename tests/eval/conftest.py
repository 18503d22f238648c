import pytest
import torch


def write_random_checkpoint(path, overrides=()):
    """A randomly initialised policy (seed 0, 64 px, CPU, plus ``overrides``) saved at ``path`` in the
    checkpoint format of docs/architecture.md by rfsg.rl.checkpoint."""
    from rfsg.config import config_to_dict, load_config
    from rfsg.models import build_policy
    from rfsg.rl.checkpoint import FORMAT, atomic_save

    torch.manual_seed(0)
    cfg = load_config(overrides=["env.resolution=64", "device=cpu", *overrides])
    atomic_save({"format": FORMAT, "model": build_policy(cfg).state_dict(), "config": config_to_dict(cfg),
                 "optimizer": {}, "counters": {}, "rng": {}, "git_revision": "test"}, path)
    return path


@pytest.fixture(scope="session")
def random_checkpoint(tmp_path_factory):
    """A random policy with the scene graph on, 40-step evaluations."""
    return write_random_checkpoint(tmp_path_factory.mktemp("ckpt") / "random.pt", ["eval.max_steps=40"])


@pytest.fixture(autouse=True)
def one_torch_thread():
    """Batch-1 policy steps are fastest on one thread, and the CI machine is shared."""
    n = torch.get_num_threads()
    torch.set_num_threads(1)
    yield
    torch.set_num_threads(n)
