"""The inference fast path (goal cache) reproduces RFSGPolicy.act step for step."""

from pathlib import Path

import pytest
import torch

from rfsg.models import build_policy
from rfsg.models.fast import FastPolicy, goal_cache_names
from tests.models.helpers import make_cfg, random_obs

RES = 64
CONFIGS = [
    ("rfsg", {}),
    ("film", {"scene_graph": False}),
    ("film_wo_w1_w2", {"graph_goal_residual": True, "graph_adjacency_norm": "none", "graph_last_relu": False,
                       "graph_scale": "none"}),
]


def _rollout(ref, fast, steps=12, batch=2, seed=1, sample=False):
    """Run both policies on the same inputs; resets at 0 (all) and 5 (env 1, new goal), a goal swap without
    a reset at 9 (env 0), so the cache must notice the new image. Returns the max abs difference."""
    g = torch.Generator().manual_seed(seed)
    goal = random_obs((batch,), RES, g)["imagegoal"]
    s_ref, s_fast = ref.initial_state(batch, "cpu"), fast.initial_state(batch, "cpu")
    prev = torch.zeros(batch, 1, dtype=torch.long)
    worst = 0.0
    for t in range(steps):
        masks = torch.ones(batch, 1)
        if t == 0:
            masks[:] = 0
        if t == 5:
            masks[1] = 0
            goal[1] = random_obs((1,), RES, g)["imagegoal"][0]
        if t == 9:
            goal[0] = random_obs((1,), RES, g)["imagegoal"][0]
        obs = random_obs((batch,), RES, g)
        obs["imagegoal"] = goal.clone()
        torch.manual_seed(100 + t)
        with torch.no_grad():
            v1, a1, l1, s_ref = ref.act(obs, s_ref, prev, masks, deterministic=not sample)
        torch.manual_seed(100 + t)
        v2, a2, l2, s_fast = fast.act(obs, s_fast, prev, masks, deterministic=not sample)
        assert torch.equal(a1, a2), f"step {t}: actions differ"
        worst = max([worst, (v1 - v2).abs().max().item(), (l1 - l2).abs().max().item()]
                    + [(s_ref[k] - s_fast[k]).abs().max().item() for k in s_ref])
        prev = a1
    return worst


@pytest.mark.parametrize("fusion,model", CONFIGS, ids=[c[0] for c in CONFIGS])
def test_fast_path_matches_reference(fusion, model):
    ref = build_policy(make_cfg(fusion, RES, **model)).eval()
    assert _rollout(ref, FastPolicy(ref)) < 1e-5


def test_fast_path_sampled_actions_and_value():
    ref = build_policy(make_cfg("rfsg", RES)).eval()
    fast = FastPolicy(ref)
    assert _rollout(ref, fast, steps=8, sample=True) < 1e-5
    obs = random_obs((2,), RES, torch.Generator().manual_seed(3))
    masks, prev = torch.zeros(2, 1), torch.zeros(2, 1, dtype=torch.long)
    with torch.no_grad():
        v_ref = ref.get_value(obs, ref.initial_state(2, "cpu"), prev, masks)
    torch.testing.assert_close(fast.get_value(obs, fast.initial_state(2, "cpu"), prev, masks), v_ref,
                               atol=1e-5, rtol=0)


def test_fast_path_state_holds_graph_memory_and_goal_cache():
    ref = build_policy(make_cfg("rfsg", RES)).eval()
    fast = FastPolicy(ref)
    state = fast.initial_state(3, "cpu")
    assert set(ref.initial_state(3, "cpu")) < set(state)
    for name in (*goal_cache_names(ref), "goal_image"):
        assert state[name].shape[0] == 3
    # Stage 1 of RFSG's fusion at 64 px: W1 and W2.g are (32, 16, 16) maps.
    assert state["goal_w1_0"].shape == (3, 32, 16, 16) and state["goal_t2_0"].shape == (3, 32, 16, 16)


def test_channels_last_matches_reference():
    ref = build_policy(make_cfg("rfsg", RES)).eval()
    ref_cl = build_policy(make_cfg("rfsg", RES)).eval()
    ref_cl.load_state_dict(ref.state_dict())
    assert _rollout(ref, FastPolicy(ref_cl, channels_last=True), steps=8) < 1e-4


def test_bf16_close_to_fp32_and_memory_stays_fp32():
    ref = build_policy(make_cfg("rfsg", RES)).eval()
    fast = FastPolicy(ref, bf16=True)
    g = torch.Generator().manual_seed(0)
    obs = random_obs((2,), RES, g)
    masks, prev = torch.zeros(2, 1), torch.zeros(2, 1, dtype=torch.long)
    with torch.no_grad():
        v_ref, _, _, s_ref = ref.act(obs, ref.initial_state(2, "cpu"), prev, masks, deterministic=True)
    v, _, _, s = fast.act(obs, fast.initial_state(2, "cpu"), prev, masks, deterministic=True)
    assert s["graph_nodes"].dtype == torch.float32 and s["rnn"].dtype == torch.float32
    scale = s_ref["rnn"].abs().max()
    assert (s["rnn"] - s_ref["rnn"]).abs().max() < 0.05 * scale
    assert (v - v_ref).abs().max() < 0.05 * v_ref.abs().max() + 1e-3


def test_paired_streams_match_reference():
    """Batched encoders: the observation stream and the node encoder as one double-width network."""
    ref = build_policy(make_cfg("rfsg", RES, graph_goal_residual=True)).eval()
    assert _rollout(ref, FastPolicy(ref, paired=True), steps=8) < 1e-5


@pytest.mark.parametrize("paired", [False, True], ids=["two_streams", "paired"])
def test_fast_path_centres_node_features_as_the_reference(paired):
    """model.node_center with a file's feature_mean and feature_scale: the fast path standardises its own F_Image too."""
    ref = build_policy(make_cfg("rfsg", RES)).eval()
    node = ref.encoder.scene_graph.node_encoder
    with torch.no_grad():
        node.feature_mean.copy_(torch.rand(256, generator=torch.Generator().manual_seed(5)))
        node.feature_scale.fill_(0.3)
    assert _rollout(ref, FastPolicy(ref, paired=paired), steps=8) < 1e-5
    uncentred = build_policy(make_cfg("rfsg", RES)).eval()
    uncentred.load_state_dict(ref.state_dict())
    uncentred.encoder.scene_graph.node_encoder.center = False
    with pytest.raises(AssertionError):  # the test can fail: centring changes the graph memory
        assert _rollout(ref, FastPolicy(uncentred, paired=paired), steps=8) < 1e-5


SHIPPED = sorted(p for p in (Path(__file__).resolve().parents[2] / "configs").rglob("*.yaml"))


@pytest.mark.parametrize("path", SHIPPED, ids=[str(p.relative_to(p.parents[1])) if p.parent.name != "configs"
                                               else p.name for p in SHIPPED])
def test_fast_path_matches_reference_for_every_shipped_config(path):
    """rfsg eval, the Navigator and the rollouts act through FastPolicy for whatever model a checkpoint
    holds: every shipped config (ablation rows included) at 64 px gives the reference's actions."""
    from rfsg.config import load_config

    torch.manual_seed(0)
    ref = build_policy(load_config(path, [f"env.resolution={RES}", "device=cpu"]), load_node_encoder=False).eval()
    assert _rollout(ref, FastPolicy(ref), steps=6) < 1e-5
