"""benchmarks/switch_readouts.py: the recorder captures what the switch reads and the GRU's output (the switch
recomputed from its capture is the agent's P(STOP), the GRU output is the state's top layer), the label is the
env's, and the readout's operating point and fit by hand."""

import dataclasses
import importlib.util
import math
from pathlib import Path

import numpy as np
import pytest
import torch

from rfsg.envs.task import STOP
from rfsg.envs.vector import _make_env
from rfsg.eval.diagnose import sampled_move
from rfsg.rl.checkpoint import load_policy

REPO = Path(__file__).resolve().parents[2]
spec = importlib.util.spec_from_file_location("switch_readouts", REPO / "benchmarks" / "switch_readouts.py")
switch_readouts = importlib.util.module_from_spec(spec)
spec.loader.exec_module(switch_readouts)
CKPT = "rfsg/data/checkpoints/rfsg_ppo_64_v3.pt"


def test_recorder_captures_what_the_switch_and_the_core_compute():
    policy, cfg = load_policy(REPO / CKPT, "cpu")
    rec = switch_readouts.Recorder(policy)
    env = _make_env(dataclasses.replace(cfg.env, split="val", supervision=True, max_steps=12), None, 3, cfg.detector)
    obs, info = env.reset(seed=3)
    rec.reset()
    sim, t = env.unwrapped, math.log(cfg.model.stop_threshold / (1 - cfg.model.stop_threshold))
    generator = torch.Generator().manual_seed(0)
    for step in range(12):
        p = rec.probs(obs, info, sim, 0)
        s = 1 / (1 + math.exp(-(rec.rows["switch"][-1] - t)))
        assert s == pytest.approx(p[STOP], abs=2e-3)  # fp16 weights, fp32 softmax
        np.testing.assert_allclose(rec.rows["core"][-1], rec.agent.state["rnn"][0, -1].numpy(), atol=2e-3)
        assert rec.rows["fused"][-1].shape == (288 * 2 * 2,) and rec.rows["embedding"][-1].shape == (128,)
        assert rec.rows["view"][-1] == (info["goal_relative"][-1] > 0.5)
        p[STOP] = 0.0
        a = sampled_move(p, generator)
        obs, _, term, trunc, info = env.step(a)
        rec.agent.taken(a)
        if term or trunc:
            break
    env.close()
    assert len(rec.rows["switch"]) == step + 1 and len(set(np.round(rec.rows["switch"], 3))) > 1


def test_operating_point_and_fit_by_hand():
    neg = np.arange(100, dtype=float)
    assert switch_readouts.operating_point(neg, 0.05) == np.quantile(neg, 0.95)
    assert (neg > switch_readouts.operating_point(neg, 0.05)).sum() == 5
    assert switch_readouts.operating_point(neg, 0.0) == 99.0  # no negative passes
    rng = np.random.default_rng(0)
    x = rng.normal(size=(10000, 4)).astype(np.float32)
    y = x[:, 2] + 0.2 * rng.normal(size=10000) > 0.5
    from rfsg.detect.encoder_eval import roc_auc

    for hidden in (0, 16):
        s = switch_readouts.fit(x, y, hidden, epochs=20)(x)
        assert roc_auc(s[y], s[~y]) > 0.95
    shuffled = switch_readouts.fit(x, rng.permutation(y), 0, epochs=20)(x)
    assert roc_auc(shuffled[y], shuffled[~y]) < 0.6  # a label the features do not carry gives chance
