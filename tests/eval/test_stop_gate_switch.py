"""``rfsg eval ... model.stop_gate=true`` switches the STOP gate of a checkpoint that has the head."""

import argparse

import pytest
import torch
import torch.nn.functional as F

from rfsg.config import ConfigError
from rfsg.eval.evaluate import resolve_config
from tests.eval.conftest import write_random_checkpoint


def _args(path, *overrides):
    return argparse.Namespace(checkpoint=str(path), config=None, overrides=list(overrides))


def _checkpoint(tmp_path, supervision: bool):
    return write_random_checkpoint(tmp_path / "p.pt", [f"model.supervision={str(supervision).lower()}", "model.scene_graph=false"])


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
