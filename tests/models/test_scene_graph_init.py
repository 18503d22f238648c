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
    """Gain 0.02 with the normalised adjacency and F_env unscaled (the old defaults): H_graph ~3e-6, gradients
    1e4 x smaller. (model.graph_scale=backbone rescales F_env, which lifts its gradients as well.)"""
    h, gcn, fusion = _measure(frames, graph_init_gain=0.02, graph_scale="none")
    assert h < 1e-4 and gcn / fusion < 1e-2, (h, gcn, fusion)


def test_h_graph_scales_as_the_cube_of_the_gain(frames):
    """Zero biases and ReLU (positively homogeneous): H_graph(g) = (g / 0.5)^3 H_graph(0.5) for the same draw."""
    h_half = _measure(frames)[0]
    h_one = _measure(frames, graph_init_gain=1.0)[0]
    assert h_one == pytest.approx(8 * h_half, rel=1e-4)


def test_scale_env_matches_u4_per_sample_and_keeps_zero():
    from rfsg.models.encoder import scale_env

    g = torch.Generator().manual_seed(0)
    u = (torch.randn(3, 8, 2, 2, generator=g) * torch.tensor([1.0, 16.0, 40.0])[:, None, None, None]).requires_grad_()
    f = torch.randn(3, 4, 2, 2, generator=g) * 1e-3
    f[2] = 0.0
    f.requires_grad_()
    out = scale_env(f, u)
    rms = lambda t: t.pow(2).mean((1, 2, 3)).sqrt()  # noqa: E731
    assert torch.allclose(rms(out[:2]), rms(u[:2]).detach(), rtol=1e-5)
    assert torch.equal(out[2], torch.zeros_like(out[2]))  # model.graph_zero stays off
    assert torch.allclose(out[:2] / rms(out[:2])[:, None, None, None], f[:2] / rms(f[:2])[:, None, None, None])
    out.sum().backward()
    assert u.grad is None or not u.grad.any()  # the graph does not pull the backbone's scale


def _graph_effect_after_training(frames, scale: str, steps: int = 12) -> tuple[float, float]:
    """RFSG widened from the shipped, trained FiLM (its F_env weights start at zero): Adam steps on a
    behaviour-cloning loss, then the mean |log-prob change| when the graph is zeroed, and u_4's RMS."""
    from pathlib import Path

    from rfsg.rl.checkpoint import init_from

    obs, masks = frames
    torch.manual_seed(0)
    policy = build_policy(make_cfg("rfsg", 64, graph_scale=scale), device="cpu")
    init_from(policy, Path(__file__).parents[2] / "rfsg/data/checkpoints/film_grounded_64_v2.pt")
    state = policy.initial_state(N, "cpu")
    stacked = {k: v.expand(T, *v.shape).clone() for k, v in state.items()}  # recomputed from the masks
    prev = torch.zeros(T, N, 1, dtype=torch.long)
    actions = torch.randint(0, 4, (T, N, 1), generator=torch.Generator().manual_seed(2))
    rms = []
    hook = policy.encoder.compression.register_forward_pre_hook(
        lambda _m, x: rms.append(float(x[0][:, :-32].pow(2).mean().sqrt())))
    opt = torch.optim.Adam(policy.parameters(), lr=3e-4)
    policy.train()
    for _ in range(steps):
        opt.zero_grad()
        loss = -policy.evaluate_actions(obs, stacked, prev, masks, actions)[1].mean()
        loss.backward()
        opt.step()
    hook.remove()
    policy.eval()
    with torch.no_grad():
        intact = policy.evaluate_actions(obs, stacked, prev, masks, actions)[1]
        policy.encoder.scene_graph.zero_output = True
        zeroed = policy.evaluate_actions(obs, stacked, prev, masks, actions)[1]
    return float((intact - zeroed).abs().mean()), float(np.mean(rms))


def test_backbone_scale_lets_a_trained_backbone_learn_to_read_the_graph(frames):
    """Issue 23: Eq. 15's F_env is about 0.016 by RMS, against u_4's 1.0 here and 16.6 in the trained RFSG
    (where zeroing the graph changed no episode). Adam moves each weight by about lr, so the F_env weights
    of the compression conv, widened with zeros, barely move the output; rescaled to u_4, they do."""
    scaled, u_rms = _graph_effect_after_training(frames, "backbone")
    raw, _ = _graph_effect_after_training(frames, "none")
    assert u_rms > 0.5, u_rms  # the FiLM backbone's u_4, far above F_env
    assert scaled > 3e-4 and scaled > 20 * raw, (scaled, raw)  # measured 7.3e-4 against 1.3e-5
