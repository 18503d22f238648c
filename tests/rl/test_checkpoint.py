"""Atomic checkpoint writes, retention, RNG capture, and the errors for checkpoints that do not fit."""

import random

import numpy as np
import pytest
import torch
from torch import nn

from rfsg.rl import checkpoint as ck


def _payload(model, step):
    return {"model": model.state_dict(), "config": {}, "counters": {"update": step}}


def test_keeps_last_k_and_latest(tmp_path):
    model = nn.Linear(3, 2)
    for step in (1, 2, 3, 4, 5):
        ck.save_checkpoint(_payload(model, step), tmp_path, step, keep=2)
    assert [p.name for p in ck.numbered_checkpoints(tmp_path)] == ["ckpt.0000004.pt", "ckpt.0000005.pt"]
    assert ck.load_checkpoint(tmp_path / "latest.pt")["counters"]["update"] == 5
    assert not list(tmp_path.glob(".*tmp")), "temp files must not be left behind"


def test_failed_write_leaves_previous_file_intact(tmp_path):
    path = tmp_path / "x.pt"
    ck.atomic_save({"model": {}, "config": {}, "v": 1}, path)

    class Unpicklable:
        def __reduce__(self):
            raise RuntimeError("boom")

    with pytest.raises(RuntimeError, match="boom"):
        ck.atomic_save({"v": Unpicklable()}, path)
    assert torch.load(path, weights_only=False)["v"] == 1
    assert [p.name for p in tmp_path.iterdir()] == ["x.pt"]


def test_rng_roundtrip():
    state = ck.capture_rng()
    a = (random.random(), np.random.rand(), torch.rand(1).item())
    ck.restore_rng(state)
    assert (random.random(), np.random.rand(), torch.rand(1).item()) == a


def test_mismatch_error_names_keys_and_shapes():
    small, big = nn.Sequential(nn.Linear(3, 4), nn.Linear(4, 2)), nn.Sequential(nn.Linear(3, 8), nn.Linear(8, 2))
    state = big.state_dict()
    state["extra.weight"] = torch.zeros(1)
    with pytest.raises(ck.CheckpointError) as e:
        ck.load_model_state(small, state, source="run.pt")
    msg = str(e.value)
    assert "run.pt was saved from a different model config" in msg
    assert "shape differs: 0.weight model (4, 3) vs checkpoint (8, 3)" in msg
    assert "unexpected in checkpoint: extra.weight" in msg


def test_init_from_skips_action_keys_and_misfits(tmp_path):
    class Net(nn.Module):
        def __init__(self, hidden):
            super().__init__()
            self.body = nn.Linear(3, 4)
            self.action_head = nn.Linear(4, 5)
            self.critic = nn.Linear(4, hidden)

    src, dst = Net(1), Net(2)
    ck.atomic_save({"model": src.state_dict(), "config": {}}, tmp_path / "src.pt")
    before = dst.action_head.weight.clone()
    loaded, skipped = ck.init_from(dst, tmp_path / "src.pt")
    assert loaded == ["body.weight", "body.bias"]
    assert torch.equal(dst.body.weight, src.body.weight)
    assert torch.equal(dst.action_head.weight, before)
    assert any(s.startswith("action_head.weight (action-dependent)") for s in skipped)
    assert any(s.startswith("critic.weight (shape (1, 4) vs (2, 4))") for s in skipped)
    # train.init_keep_actions: continuing a run of the same action space loads the action head too
    loaded, _ = ck.init_from(dst, tmp_path / "src.pt", skip=())
    assert "action_head.weight" in loaded and torch.equal(dst.action_head.weight, src.action_head.weight)


def test_not_a_checkpoint(tmp_path):
    torch.save([1, 2], tmp_path / "a.pt")
    with pytest.raises(ck.CheckpointError, match="not an rfsg checkpoint"):
        ck.load_checkpoint(tmp_path / "a.pt")
    with pytest.raises(ck.CheckpointError, match="checkpoint not found"):
        ck.load_checkpoint(tmp_path / "b.pt")


def _policy_ckpt(tmp_path, fusion, **model):
    from rfsg.config import config_to_dict, load_config
    from rfsg.models import build_policy

    overrides = [f"model.fusion={fusion}", "env.resolution=64", "device=cpu",
                 *[f"model.{k}={str(v).lower()}" for k, v in model.items()]]
    cfg = load_config(None, overrides)
    torch.manual_seed(1)
    policy = build_policy(cfg)
    path = tmp_path / f"{fusion}.pt"
    ck.atomic_save({"model": policy.state_dict(), "config": config_to_dict(cfg)}, path)
    return policy, cfg, path


def test_load_policy_roundtrip_and_real_mismatch(tmp_path):
    from rfsg.models import build_policy

    film, film_cfg, path = _policy_ckpt(tmp_path, "film", scene_graph=False, distill=False)
    loaded, cfg = ck.load_policy(path, "cpu")
    assert cfg == film_cfg and not loaded.training
    assert all(torch.equal(v, loaded.state_dict()[k]) for k, v in film.state_dict().items())
    rfsg_policy = build_policy(load_config_for("rfsg"))
    with pytest.raises(ck.CheckpointError, match=r"missing from checkpoint: encoder\.fusions\.0\."):
        ck.load_model_state(rfsg_policy, torch.load(path, weights_only=False)["model"], source=str(path))


def load_config_for(fusion):
    from rfsg.config import load_config

    return load_config(None, [f"model.fusion={fusion}", "env.resolution=64", "device=cpu"])


def test_init_from_film_into_rfsg_like_the_official_pipeline(tmp_path):
    """RFSG fine-tunes from FGPrompt's FiLM checkpoint: streams, GRU, visual fc load; actions and FiLM do not."""
    from rfsg.models import build_policy
    from rfsg.rl.trainer import reset_critic

    film, _, path = _policy_ckpt(tmp_path, "film", scene_graph=False, distill=False)
    torch.manual_seed(2)
    target = build_policy(load_config_for("rfsg"))
    loaded, skipped = ck.init_from(target, path)
    reset_critic(target)
    own = target.state_dict()
    assert any(k.startswith("encoder.obs.") for k in loaded) and any(k.startswith("encoder.goal.") for k in loaded)
    assert any(k.startswith("core.") for k in loaded) and "encoder.normalizer._mean" in loaded
    for k in loaded:
        if not k.startswith("critic.") and k not in ck.WIDENED_INPUT:  # the critic: loaded, then re-initialised
            assert torch.equal(own[k], film.state_dict()[k])
    assert any(s.startswith("prev_action_embedding.weight (action-dependent)") for s in skipped)
    assert any(s.startswith("encoder.fusions.0.") and "not in" in s for s in skipped)
    assert not torch.equal(own["critic.weight"], film.state_dict()["critic.weight"])
    assert not any(k.startswith(("actor.", "prev_action")) for k in loaded)


def test_the_compression_conv_loads_the_film_channels_and_zeroes_f_env(tmp_path):
    """FiLM's compression conv reads u_4's 256 channels, RFSG's [u_4 ; F_env] (256 + 32): the loaded
    conv gives FiLM's output whatever F_env is; a target whose extra weights are not zero does not."""
    from rfsg.models import build_policy

    film, _, path = _policy_ckpt(tmp_path, "film", scene_graph=False, distill=False)
    torch.manual_seed(3)
    target = build_policy(load_config_for("rfsg"))
    conv = target.encoder.compression
    assert conv[0].weight.shape[1] == film.encoder.compression[0].weight.shape[1] + 32
    loaded, skipped = ck.init_from(target, path)
    assert "encoder.compression.0.weight" in loaded
    assert not any(s.startswith("encoder.compression.0.weight") for s in skipped)
    u, f_env = torch.randn(3, 256, 2, 2), 5 * torch.randn(3, 32, 2, 2)
    with torch.no_grad():
        want = film.encoder.compression(u)
        torch.testing.assert_close(conv(torch.cat([u, f_env], 1)), want, rtol=0, atol=1e-6)
        torch.nn.init.normal_(conv[0].weight[:, 256:])  # negative control: F_env's weights not zero
        assert (conv(torch.cat([u, f_env], 1)) - want).abs().max() > 1e-2


def test_checkpoints_from_before_graph_scale_read_as_unscaled(tmp_path):
    """model.graph_scale defaults to backbone, but a checkpoint saved without the key computed F_env unscaled:
    it loads as none, so it acts as it was measured (film_grounded_64_v2.pt is one such file). One saved
    with the key keeps it."""
    from pathlib import Path

    shipped = Path(__file__).parents[2] / "rfsg/data/checkpoints/film_grounded_64_v2.pt"
    assert "graph_scale" not in torch.load(shipped, weights_only=True)["config"]["model"]
    assert ck.load_policy(shipped, "cpu")[1].model.graph_scale == "none"
    _, saved_cfg, path = _policy_ckpt(tmp_path, "rfsg")
    assert saved_cfg.model.graph_scale == "backbone"
    policy, cfg = ck.load_policy(path, "cpu")
    assert cfg.model.graph_scale == "backbone" and policy.encoder.scale_env
    old = torch.load(path, weights_only=False)
    del old["config"]["model"]["graph_scale"]
    ck.atomic_save(old, tmp_path / "old.pt")
    policy, cfg = ck.load_policy(tmp_path / "old.pt", "cpu")
    assert cfg.model.graph_scale == "none" and not policy.encoder.scale_env
