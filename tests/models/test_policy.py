"""The habitat API: act over a rollout, then evaluate_actions on the stored rollout, must agree."""

from pathlib import Path

import pytest
import torch

from rfsg.config import load_config
from rfsg.models import build_policy
from rfsg.models.policy import trainable_parameters
from tests.models.helpers import make_cfg, random_obs

ROOT = Path(__file__).resolve().parents[2]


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


def test_environments_do_not_share_a_graph():
    """Each env's output depends only on its own inputs (the official code shares one graph)."""
    policy = build_policy(make_cfg("rfsg", 64, graph_nodes=3), device="cpu").eval()
    gen = torch.Generator().manual_seed(5)
    seq = random_obs((4, 3), 64, gen)
    both, alone = policy.initial_state(3, "cpu"), policy.initial_state(1, "cpu")
    prev3, prev1 = torch.zeros(3, 1, dtype=torch.long), torch.zeros(1, 1, dtype=torch.long)
    for t in range(4):
        masks = torch.full((3, 1), 0.0 if t == 0 else 1.0)
        with torch.no_grad():
            v3, _, _, both = policy.act({k: v[t] for k, v in seq.items()}, both, prev3, masks)
            v1, _, _, alone = policy.act({k: v[t, :1] for k, v in seq.items()}, alone, prev1, masks[:1])
        torch.testing.assert_close(v3[:1], v1, atol=1e-5, rtol=1e-5)


@pytest.mark.parametrize("res", [64, 128])
@pytest.mark.parametrize("fusion,graph", [("film", False), ("rfsg", True)])
def test_shapes(res, fusion, graph):
    policy = build_policy(make_cfg(fusion, res, num_actions=5, scene_graph=graph), device="cpu").eval()
    obs = random_obs((2,), res, torch.Generator().manual_seed(6))
    state = policy.initial_state(2, "cpu")
    masks = torch.zeros(2, 1)
    with torch.no_grad():
        visual, aux, graph_state = policy.encoder(obs, {k: v for k, v in state.items() if k != "rnn"}, masks)
        value, action, log_prob, new_state = policy.act(obs, state, torch.zeros(2, 1, dtype=torch.long), masks)
    assert visual.shape == (2, 128) and aux is None
    assert value.shape == action.shape == log_prob.shape == (2, 1)
    assert 0 <= action.min() and action.max() < 5
    assert {k: v.shape for k, v in new_state.items()} == {k: v.shape for k, v in state.items()}
    assert new_state["rnn"].shape == (2, 2, 128)
    if graph:
        assert state["graph_nodes"].shape == (2, 16, 288)


def test_wrong_image_size_names_the_setting():
    policy = build_policy(make_cfg("film", 64, scene_graph=False), device="cpu")
    obs = random_obs((1,), 128, torch.Generator().manual_seed(0))
    with pytest.raises(ValueError, match="env.resolution"):
        policy.act(obs, policy.initial_state(1, "cpu"), torch.zeros(1, 1, dtype=torch.long), torch.zeros(1, 1))


def test_resolution_must_suit_resnet9():
    from rfsg.config import ConfigError

    with pytest.raises(ConfigError, match="multiple of 32"):
        build_policy(make_cfg("film", 48), device="cpu")


def test_parameter_counts():
    # FGPrompt mid-fusion with Habitat's 4 actions: Embedding(5, 32), actor 128 -> 4.
    film = build_policy(load_config(ROOT / "configs/film.yaml", ["env.resolution=128", "env.num_actions=4"]), device="cpu")
    assert trainable_parameters(film) == 2_979_877
    # RFSG: official 4,150,641 - conv_trans (8,224, off by default) + instance MLP (1,280, trained here).
    rfsg4 = build_policy(load_config(ROOT / "configs/rfsg.yaml", ["env.resolution=128", "env.num_actions=4"]), device="cpu")
    assert trainable_parameters(rfsg4) == 4_150_641 - 8_224 + 1_280
    official = load_config(ROOT / "configs/rfsg.yaml", ["env.num_actions=4", "model.graph_goal_residual=true",
                                                 "model.instance_mlp_frozen=true"])
    assert trainable_parameters(build_policy(official, device="cpu")) == 4_150_641
    rfsg5 = build_policy(load_config(ROOT / "configs/rfsg.yaml", ["env.resolution=128"]), device="cpu")
    assert trainable_parameters(rfsg5) == 4_143_697 + 32 + 129  # one more embedding row and actor row


ABLATIONS = sorted((ROOT / "configs/ablations").glob("*.yaml")) + [ROOT / "configs/film.yaml", ROOT / "configs/rfsg.yaml"]


@pytest.mark.parametrize("path", ABLATIONS, ids=lambda p: p.stem)
def test_every_config_builds_and_runs_forward_and_backward(path):
    cfg = load_config(path, ["env.resolution=64", "model.graph_nodes=2"])
    policy = build_policy(cfg, device="cpu").train()
    T, N = 2, 2
    obs = random_obs((T, N), 64, torch.Generator().manual_seed(7))
    states = {k: v.expand(T, *v.shape).clone() for k, v in policy.initial_state(N, "cpu").items()}
    masks = torch.tensor([[[0.0], [0.0]], [[1.0], [0.0]]])
    actions = torch.randint(0, cfg.env.num_actions, (T, N, 1))
    values, log_probs, entropy, aux = policy.evaluate_actions(obs, states, actions, masks, actions)
    loss = values.square().mean() - log_probs.mean() - 0.01 * entropy.mean() + sum(aux.values())
    loss.backward()
    assert torch.isfinite(loss)
    assert ("distill" in aux) == cfg.model.distill
    grads = [p.grad for p in policy.encoder.fusions.parameters()]
    assert all(g is not None for g in grads)


def test_runs_on_meta_device():
    """Nothing is pinned to a device: the whole film policy builds and encodes on 'meta'."""
    policy = build_policy(make_cfg("film", 64, scene_graph=False), device="meta").eval()
    assert all(p.device.type == "meta" for p in policy.parameters())
    obs = {k: v.to("meta") for k, v in random_obs((2,), 64, torch.Generator().manual_seed(0)).items()}
    state = policy.initial_state(2, "meta")
    visual, _, _ = policy.encoder(obs, {}, torch.zeros(2, 1, device="meta"))
    out, rnn = policy.core.step(torch.cat([visual, visual[:, :32]], -1), state["rnn"], torch.ones(2, 1, device="meta"))
    assert visual.device.type == out.device.type == "meta" and rnn.shape == (2, 2, 128)


def test_model_info_prints_parameter_count(capsys):
    from rfsg.cli import main

    assert main(["model-info", "--config", str(ROOT / "configs/film.yaml"), "env.num_actions=4"]) == 0
    assert "trainable parameters: 2979877" in capsys.readouterr().out


def test_bf16_autocast_keeps_graph_memory_and_distillation_in_float32():
    policy = build_policy(make_cfg("rfsg", 64), device="cpu").train()
    T, N = 2, 2
    obs = random_obs((T, N), 64, torch.Generator().manual_seed(8))
    states = {k: v.expand(T, *v.shape).clone() for k, v in policy.initial_state(N, "cpu").items()}
    masks, prev = torch.zeros(T, N, 1), torch.zeros(T, N, 1, dtype=torch.long)
    with torch.autocast("cpu", dtype=torch.bfloat16):
        values, _, _, aux = policy.evaluate_actions(obs, states, prev, masks, prev)
        *_, new_state = policy.act({k: v[0] for k, v in obs.items()}, {k: v[0] for k, v in states.items()},
                                   prev[0], masks[0])
    assert aux["distill"].dtype == torch.float32
    assert all(v.dtype == torch.float32 for k, v in new_state.items() if k.startswith("graph"))
    (values.float().sum() + aux["distill"]).backward()
