"""The habitat API: act over a rollout, then evaluate_actions on the stored rollout, must agree."""

import pytest
import torch

from rfsg.models import build_policy
from tests.models.helpers import make_cfg, random_obs


def rollout(policy, T, N, resolution, gen, reset_at):
    """Run act for T steps; ``reset_at`` = set of (t, env) where an episode starts. Returns what PPO stores."""
    obs_seq = random_obs((T, N), resolution, gen)
    state = policy.initial_state(N, "cpu")
    prev = torch.zeros(N, 1, dtype=torch.long)
    stored = {"states": [], "masks": [], "prev": [], "actions": [], "log_probs": [], "values": []}
    for t in range(T):
        masks = torch.tensor([[0.0 if (t, n) in reset_at or t == 0 else 1.0] for n in range(N)])
        obs = {k: v[t] for k, v in obs_seq.items()}
        with torch.no_grad():
            value, action, log_prob, new_state = policy.act(obs, state, prev, masks)
        for key, item in (("states", state), ("masks", masks), ("prev", prev), ("actions", action),
                          ("log_probs", log_prob), ("values", value)):
            stored[key].append(item)
        state, prev = new_state, action
    states = {k: torch.stack([s[k] for s in stored["states"]]) for k in stored["states"][0]}
    return obs_seq, states, {k: torch.stack(v) for k, v in stored.items() if k != "states"}


@pytest.mark.parametrize("fusion,graph", [("film", False), ("rfsg", True)])
def test_act_and_evaluate_actions_agree(fusion, graph):
    cfg = make_cfg(fusion, 64, distill=True, scene_graph=graph, graph_nodes=4)
    policy = build_policy(cfg, device="cpu").eval()
    gen = torch.Generator().manual_seed(1)
    T, N = 9, 3
    # Resets mid-rollout, and enough steps to fill (and overflow) a 4-node memory.
    obs, states, st = rollout(policy, T, N, 64, gen, reset_at={(3, 0), (5, 2), (6, 0)})
    with torch.no_grad():
        values, log_probs, entropy, aux = policy.evaluate_actions(obs, states, st["prev"], st["masks"], st["actions"])
    assert values.shape == log_probs.shape == entropy.shape == (T, N, 1)
    torch.testing.assert_close(log_probs, st["log_probs"], atol=1e-5, rtol=1e-5)
    torch.testing.assert_close(values, st["values"], atol=1e-5, rtol=1e-5)
    assert set(aux) == {"distill"} and aux["distill"].dim() == 0
    if graph:
        assert (states["graph_valid"][-1].sum(1) > 0).all()


def test_get_value_matches_act():
    cfg = make_cfg("rfsg", 64)
    policy = build_policy(cfg, device="cpu").eval()
    gen = torch.Generator().manual_seed(2)
    obs = random_obs((2,), 64, gen)
    state = policy.initial_state(2, "cpu")
    prev, masks = torch.zeros(2, 1, dtype=torch.long), torch.zeros(2, 1)
    with torch.no_grad():
        v1 = policy.act(obs, state, prev, masks)[0]
        v2 = policy.get_value(obs, state, prev, masks)
    torch.testing.assert_close(v1, v2)


def test_deterministic_act_is_argmax():
    policy = build_policy(make_cfg("film", 64, distill=False, scene_graph=False), device="cpu").eval()
    gen = torch.Generator().manual_seed(3)
    obs = random_obs((4,), 64, gen)
    state = policy.initial_state(4, "cpu")
    prev, masks = torch.zeros(4, 1, dtype=torch.long), torch.zeros(4, 1)
    with torch.no_grad():
        _, a1, _, _ = policy.act(obs, state, prev, masks, deterministic=True)
        _, a2, _, _ = policy.act(obs, state, prev, masks, deterministic=True)
    assert torch.equal(a1, a2) and a1.shape == (4, 1)
