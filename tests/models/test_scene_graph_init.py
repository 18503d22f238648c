"""Item 1 of issue 14: at initialisation the scene graph carries a signal and its GCN weights learn.

Real benchmark frames (MiniWorld test split, 64 px, two episodes of four steps with random actions)
go through ``evaluate_actions`` with a PPO-shaped loss; the gradient norm of the three GCN weight
matrices must be within two orders of magnitude of the fusion blocks' gradient norm, and H_graph
(Eq. 14) of order 1e-2 to 1e-1. The official gain (0.02) fails both, which the last test checks.
"""

import numpy as np
import pytest
import torch

from rfsg.models import build_policy
from tests.models.helpers import make_cfg

T, N = 4, 2


@pytest.fixture(scope="module")
def frames():
    """Time-major (T, N, ...) observations of N real episodes and their masks (0 at each episode start)."""
    from rfsg.envs.imagenav import ImageNavEnv

    env = ImageNavEnv(split="test", resolution=64, seed=0)
    rng = np.random.default_rng(0)
    per_env = []
    try:
        for _ in range(N):
            o, _ = env.reset()
            steps = []
            for _ in range(T):
                steps.append(o)
                o, *_ = env.step(int(rng.integers(1, 4)))
            per_env.append(steps)
    finally:
        env.close()
    obs = {k: torch.stack([torch.stack([torch.as_tensor(s[k]) for s in steps]) for steps in per_env], 1)
           for k in per_env[0][0]}
    masks = torch.ones(T, N, 1)
    masks[0] = 0
    assert obs["num_detections"].sum() > 0 and obs["imagegoal_num_detections"].sum() > 0
    return obs, masks


def _measure(frames, **model):
    """-> (mean |H_graph| over the rollout, GCN weight gradient norm, fusion gradient norm)."""
    obs, masks = frames
    torch.manual_seed(0)
    policy = build_policy(make_cfg("rfsg", 64, **model), device="cpu").eval()
    sg = policy.encoder.scene_graph
    state, prev = policy.initial_state(N, "cpu"), torch.zeros(N, 1, dtype=torch.long)
    states, h = [], []
    with torch.no_grad():  # the rollout: the states act saw, and H_graph at each step
        for t in range(T):
            states.append(state)
            o = {k: v[t] for k, v in obs.items()}
            h.append(sg.step(o, {k: state[k] for k in ("graph_nodes", "graph_valid", "graph_adj")}, masks[t])[0])
            state = policy.act(o, state, prev, masks[t], deterministic=True)[3]
    stacked = {k: torch.stack([s[k] for s in states]) for k in states[0]}
    g = torch.Generator().manual_seed(1)
    actions = torch.randint(0, 4, (T, N, 1), generator=g)
    advantages, returns = torch.randn(T, N, 1, generator=g), torch.randn(T, N, 1, generator=g)
    policy.train()
    values, log_probs, entropy, _ = policy.evaluate_actions(obs, stacked, torch.zeros(T, N, 1, dtype=torch.long),
                                                            masks, actions)
    loss = -(log_probs * advantages).mean() + 0.5 * ((values - returns) ** 2).mean() - 0.01 * entropy.mean()
    loss.backward()

    def norm(params):
        return float(torch.sqrt(sum((p.grad ** 2).sum() for p in params)))

    gcn = norm([layer.weight for layer in sg.gcn.layers])
    fusion = norm([p for p in policy.encoder.fusions.parameters() if p.grad is not None])
    return float(torch.stack(h).abs().mean()), gcn, fusion


def test_gcn_weights_get_gradients_comparable_to_the_fusion_blocks(frames):
    h, gcn, fusion = _measure(frames)
    assert 1e-2 <= h <= 1e-1, h
    assert 1e-2 <= gcn / fusion <= 1e2, (gcn, fusion)


def test_official_gain_is_the_dead_branch_the_default_avoids(frames):
    """Gain 0.02 with the normalised adjacency (the old default): H_graph ~3e-6, gradients 1e4 x smaller."""
    h, gcn, fusion = _measure(frames, graph_init_gain=0.02)
    assert h < 1e-4 and gcn / fusion < 1e-2, (h, gcn, fusion)


def test_h_graph_scales_as_the_cube_of_the_gain(frames):
    """Zero biases and ReLU (positively homogeneous): H_graph(g) = (g / 0.5)^3 H_graph(0.5) for the same draw."""
    h_half = _measure(frames)[0]
    h_one = _measure(frames, graph_init_gain=1.0)[0]
    assert h_one == pytest.approx(8 * h_half, rel=1e-4)
