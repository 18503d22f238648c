"""model.stop_switch: STOP decided from the fused (observation, goal) embedding only."""

import math

import pytest
import torch

from rfsg.config import ConfigError
from rfsg.models import build_policy
from rfsg.models.fast import FastPolicy
from rfsg.models.policy import stop_switch_log_probs
from tests.models.helpers import make_cfg, random_obs


def _policy(**model):
    cfg = make_cfg("film", supervision=True, stop_switch=True, scene_graph=False, **model)
    torch.manual_seed(0)
    return build_policy(cfg).eval()


def test_log_probs_by_hand():
    logits = torch.tensor([[5.0, 1.0, 2.0, 0.0]])
    switch = torch.tensor([0.3])
    got = stop_switch_log_probs(logits, switch, 0.5).exp()[0]
    s = 1 / (1 + math.exp(-0.3))
    moves = torch.softmax(logits[0, 1:], -1)
    torch.testing.assert_close(got, torch.cat([torch.tensor([s]), (1 - s) * moves]))
    assert got.sum().item() == pytest.approx(1.0)
    # the actor's own STOP logit is ignored; the threshold moves the operating point
    same = stop_switch_log_probs(torch.tensor([[-9.0, 1.0, 2.0, 0.0]]), switch, 0.5)
    torch.testing.assert_close(same.exp()[0], got)
    at = stop_switch_log_probs(logits, switch, 1 / (1 + math.exp(-0.3))).exp()[0, 0]
    assert at.item() == pytest.approx(0.5)


def test_switch_cannot_read_the_recurrent_state():
    policy = _policy()
    g = torch.Generator().manual_seed(1)
    obs = random_obs((3,), 64, g)
    state = policy.initial_state(3, "cpu")
    other = {k: torch.randn_like(v.float()) * 3 for k, v in state.items()}
    prev, masks = torch.tensor([[1], [2], [3]]), torch.ones(3, 1)
    with torch.no_grad():
        out_a, _, vis_a = policy._step(obs, state, prev, masks)
        out_b, _, vis_b = policy._step(obs, other, torch.tensor([[0], [1], [2]]), masks)
        pa, pb = policy.action_logits(out_a, vis_a).exp(), policy.action_logits(out_b, vis_b).exp()
    torch.testing.assert_close(pa[:, 0], pb[:, 0])  # P(STOP): the same whatever the GRU state
    assert (pa[:, 1:] - pb[:, 1:]).abs().max() > 1e-4  # the moves do read it
    # negative control: the actor's plain logits do change STOP with the state
    policy.stop_switch = False
    with torch.no_grad():
        qa, qb = (torch.softmax(policy.action_logits(o, v), -1) for o, v in ((out_a, vis_a), (out_b, vis_b)))
    assert (qa[:, 0] - qb[:, 0]).abs().max() > 1e-6


def test_fast_path_equals_the_reference_with_the_switch():
    policy = _policy(stop_threshold=0.7)
    g = torch.Generator().manual_seed(2)
    obs = random_obs((2,), 64, g)
    state = policy.initial_state(2, "cpu")
    prev, masks = torch.zeros(2, 1, dtype=torch.long), torch.zeros(2, 1)
    with torch.no_grad():
        out, _, visual = policy._step(obs, state, prev, masks)
        want = policy.action_logits(out, visual)
        got, _, _ = FastPolicy(policy).forward_step(obs, FastPolicy(policy).initial_state(2, "cpu"), prev, masks)
    torch.testing.assert_close(got, want, atol=1e-5, rtol=1e-4)


def test_switch_config_errors():
    with pytest.raises(ConfigError, match="stop_switch"):
        make_cfg("film", stop_switch=True)  # no supervision head
    with pytest.raises(ConfigError, match="choose one"):
        make_cfg("film", supervision=True, stop_switch=True, stop_gate=True)
    with pytest.raises(ConfigError, match="stop_threshold"):
        make_cfg("film", supervision=True, stop_switch=True, stop_threshold=1.0)
