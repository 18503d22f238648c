"""``rfsg eval ... model.stop_gate=true`` switches the STOP gate of a checkpoint that has the head."""

import argparse

import pytest
import torch
import torch.nn.functional as F

from rfsg.config import ConfigError, config_to_dict, load_config
from rfsg.eval.evaluate import resolve_config
from rfsg.models import build_policy
from rfsg.rl.checkpoint import FORMAT, atomic_save


def _args(path, *overrides):
    return argparse.Namespace(checkpoint=str(path), config=None, overrides=list(overrides))


def _checkpoint(tmp_path, supervision: bool):
    torch.manual_seed(0)
    cfg = load_config(overrides=["env.resolution=64", "device=cpu", "model.scene_graph=false",
                                 f"model.supervision={str(supervision).lower()}"])
    path = tmp_path / "p.pt"
    atomic_save({"format": FORMAT, "model": build_policy(cfg).state_dict(), "config": config_to_dict(cfg),
                 "counters": {}, "git_revision": "test"}, path)
    return path


def test_gate_switched_on_at_evaluation(tmp_path):
    path = _checkpoint(tmp_path, supervision=True)
    _, plain = resolve_config(_args(path))
    cfg, gated = resolve_config(_args(path, "model.stop_gate=true"))
    assert not plain.stop_gate and gated.stop_gate and cfg.model.stop_gate
    out, visual = torch.randn(5, 128), torch.randn(5, 128)
    want = plain.action_logits(out, visual).clone()
    want[:, 0] += F.logsigmoid(plain.supervision(visual)[:, 5])
    torch.testing.assert_close(gated.action_logits(out, visual), want)


def test_gate_without_the_head_is_an_error(tmp_path):
    with pytest.raises(ConfigError, match="stop_gate"):
        resolve_config(_args(_checkpoint(tmp_path, supervision=False), "model.stop_gate=true"))
