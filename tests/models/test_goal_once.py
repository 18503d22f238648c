"""The learner encodes each episode's goal once: ``episode_goals`` by hand, and
``evaluate_sequence`` with it equal (outputs, losses, gradients, normaliser statistics) to the
computation that encodes the goal at every step, which stays only as this test's oracle."""

import copy

import pytest
import torch

import rfsg.models.policy as policy_module
from rfsg.models import build_policy
from rfsg.models.policy import episode_goals
from tests.models.helpers import make_cfg, random_obs


def test_episode_goals_by_hand():
    T, N = 4, 2
    masks = torch.tensor([[1, 1], [1, 0], [0, 1], [1, 1]], dtype=torch.float32).view(T, N, 1)
    goals = torch.zeros(T, N, 1, 1, 3, dtype=torch.uint8)
    # env 0: segments t=0-1 (goal 10) and t=2-3 (goal 11); env 1: t=0 (goal 20) and t=1-3 (goal 21)
    goals[:2, 0], goals[2:, 0], goals[:1, 1], goals[1:, 1] = 10, 11, 20, 21
    unique, index = episode_goals(goals, masks)
    assert unique[:, 0, 0, 0].tolist() == [10, 11, 20, 21]
    # flat order is time-major: (t0 e0, t0 e1, t1 e0, t1 e1, ...)
    assert index.tolist() == [0, 2, 0, 3, 1, 3, 1, 3]


def test_a_goal_that_changes_inside_an_episode_falls_back():
    masks = torch.ones(3, 1, 1)
    goals = torch.zeros(3, 1, 2, 2, 3, dtype=torch.uint8)
    goals[2] = 1
    assert episode_goals(goals, masks) is None


def _rollout(T, N, res, seed):
    g = torch.Generator().manual_seed(seed)
    obs = random_obs((T, N), res, g)
    masks = (torch.rand(T, N, 1, generator=g) > 0.2).float()
    for t in range(1, T):  # a goal stays fixed within an episode, as the env guarantees
        keep = masks[t, :, 0] > 0.5
        for k in ("imagegoal", "imagegoal_detections", "imagegoal_num_detections"):
            obs[k][t, keep] = obs[k][t - 1, keep]
    return obs, masks, torch.randint(0, 4, (T, N, 1), generator=g)


def _total(r):
    return r["logits"].sum() + r["value"].sum() + r["supervision"].sum() + sum(r["aux_losses"].values())


@pytest.mark.parametrize("fusion,graph,distill", [("film", False, False), ("rfsg", True, True)])
def test_goal_once_equals_goal_every_step(fusion, graph, distill, monkeypatch):
    T, N, res = 12, 3, 64
    policy = build_policy(make_cfg(fusion, res, scene_graph=graph, distill=distill, supervision=True)).train()
    reference = copy.deepcopy(policy)
    obs, masks, prev = _rollout(T, N, res, seed=1)
    state = policy.initial_state(N, "cpu")
    states = {k: v.unsqueeze(0).expand(T, *v.shape).clone() for k, v in state.items()}
    calls = []
    real = policy_module.episode_goals
    monkeypatch.setattr(policy_module, "episode_goals", lambda *a: calls.append(real(*a)) or calls[-1])
    fast = policy.evaluate_sequence(obs, states, prev, masks)
    assert calls[0] is not None and calls[0][0].shape[0] < T * N  # the goal stream really ran on fewer rows
    monkeypatch.setattr(policy_module, "episode_goals", lambda *a: None)
    slow = reference.evaluate_sequence(obs, states, prev, masks)
    for key in ("logits", "value", "supervision"):
        torch.testing.assert_close(fast[key], slow[key], rtol=1e-5, atol=1e-6)
    assert fast["aux_losses"].keys() == slow["aux_losses"].keys()
    for k in fast["aux_losses"]:
        torch.testing.assert_close(fast["aux_losses"][k], slow["aux_losses"][k], rtol=1e-5, atol=1e-7)
    torch.testing.assert_close(policy.encoder.normalizer._var, reference.encoder.normalizer._var)
    _total(fast).backward()
    _total(slow).backward()
    for (name, a), b in zip(policy.named_parameters(), reference.parameters()):
        if b.grad is None:
            assert a.grad is None, name
            continue
        scale = b.grad.abs().max().clamp_min(1e-6)
        assert ((a.grad - b.grad).abs().max() / scale) < 1e-4, name
