import pytest
import torch


@pytest.fixture(scope="session")
def random_checkpoint(tmp_path_factory):
    """A randomly initialised policy (64 px, scene graph on) saved in the checkpoint format of
    docs/architecture.md by rfsg.rl.checkpoint."""
    from rfsg.config import config_to_dict, load_config
    from rfsg.models import build_policy
    from rfsg.rl.checkpoint import FORMAT, atomic_save

    torch.manual_seed(0)
    cfg = load_config(overrides=["env.resolution=64", "device=cpu", "eval.max_steps=40"])
    policy = build_policy(cfg)
    path = tmp_path_factory.mktemp("ckpt") / "random.pt"
    atomic_save({"format": FORMAT, "model": policy.state_dict(), "config": config_to_dict(cfg), "optimizer": {},
                 "counters": {}, "rng": {}, "git_revision": "test"}, path)
    return path


@pytest.fixture(autouse=True)
def one_torch_thread():
    """Batch-1 policy steps are fastest on one thread, and the CI machine is shared."""
    n = torch.get_num_threads()
    torch.set_num_threads(1)
    yield
    torch.set_num_threads(n)
