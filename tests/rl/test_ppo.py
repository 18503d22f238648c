"""PPO loss by hand, recurrent minibatches against step-by-step acting, and the NaN-skip guard."""

import copy
import math

import pytest
import torch

from rfsg.config import load_config
from rfsg.models import build_policy
from rfsg.rl.config import PPOConfig
from rfsg.rl.ppo import PPO, ppo_loss
from rfsg.rl.rollout import RolloutStorage


def test_loss_matches_hand_computation():
    # Two samples. Sample 0: ratio e^0.5 = 1.65 > 1.2 with A = 1, so the clipped term (1.2) wins;
    # its value moved 0.5 >= clip from V_old = 0 and counts as the constant V_old + 0.2.
    # Sample 1: ratio 1, A = -2; value moved 0.1 < clip and counts as is.
    values = torch.tensor([[0.5], [1.1]], requires_grad=True)
    out = (values, torch.tensor([[0.5], [0.0]]), torch.tensor([[1.0], [3.0]]), {"distill": torch.tensor(0.25)})
    batch = {"advantages": torch.tensor([[1.0], [-2.0]]), "log_probs": torch.tensor([[0.0], [0.0]]),
             "values": torch.tensor([[0.0], [1.0]]), "returns": torch.tensor([[1.0], [2.0]])}
    cfg = PPOConfig()
    total, parts = ppo_loss(out, batch, 0.2, cfg)
    action_loss = -(1.2 * 1.0 + 1.0 * -2.0) / 2
    value_loss = 0.5 * ((0.2 - 1.0) ** 2 + (1.1 - 2.0) ** 2) / 2
    assert parts["action_loss"].item() == pytest.approx(action_loss)
    assert parts["value_loss"].item() == pytest.approx(value_loss)
    assert total.item() == pytest.approx(action_loss + 0.5 * value_loss - 0.01 * 2.0 + 0.25)
    total.backward()
    # d total / d v: only sample 1 passes a gradient: 0.5 * 0.5 * 2 * (1.1 - 2) / 2.
    assert values.grad.flatten().tolist() == pytest.approx([0.0, 0.5 * 0.5 * (1.1 - 2.0)])


def _filled_storage(policy, T, N, res, seed=0):
    g = torch.Generator().manual_seed(seed)
    obs = {"rgb": torch.randint(0, 256, (N, res, res, 3), generator=g, dtype=torch.uint8),
           "imagegoal": torch.randint(0, 256, (N, res, res, 3), generator=g, dtype=torch.uint8),
           "detections": torch.rand(N, 16, 6, generator=g),
           "num_detections": torch.randint(0, 4, (N, 1), generator=g)}
    state = policy.initial_state(N, "cpu")
    st = RolloutStorage(T, N, obs, state, "cpu")
    st.start(obs, state)
    with torch.no_grad():
        for _ in range(T):
            o, s, pa, m = st.current()
            value, action, log_prob, state = policy.act(o, s, pa, m)
            # New observations each step; about one env in four starts a new episode.
            nxt = {k: (torch.randint(0, 256, v.shape, generator=g, dtype=torch.uint8) if v.dtype == torch.uint8 else v)
                   for k, v in o.items()}
            ended = (torch.rand(N, 1, generator=g) < 0.25).float()
            st.insert(nxt, state, action, log_prob, value, torch.randn(N, 1, generator=g), ended, torch.zeros(N, 1))
        st.compute_returns(policy.get_value(*st.current()), 0.99, 0.95)
    return st


@pytest.mark.parametrize("fusion,graph", [("film", False), ("rfsg", True)])
def test_recurrent_minibatches_equal_step_by_step(fusion, graph):
    torch.manual_seed(0)
    cfg = load_config(None, [f"model.fusion={fusion}", f"model.scene_graph={str(graph).lower()}",
                             "env.resolution=64", "device=cpu"])
    policy = build_policy(cfg).eval()
    T, N = 7, 4
    st = _filled_storage(policy, T, N, 64)
    with torch.no_grad():
        for batch in st.minibatches(2):
            values, log_probs, _, _ = policy.evaluate_actions(batch["obs"], batch["states"], batch["prev_actions"],
                                                              batch["masks"], batch["actions"])
            assert values.shape == (T, N // 2, 1)
            torch.testing.assert_close(log_probs, batch["log_probs"], atol=1e-4, rtol=1e-4)
            torch.testing.assert_close(values, batch["values"], atol=1e-4, rtol=1e-4)
    assert st.bytes_per_step > 2 * 64 * 64 * 3


def _ppo_setup(lr=2.5e-4):
    torch.manual_seed(0)
    cfg = load_config(None, ["model.fusion=film", "model.scene_graph=false", "env.resolution=64", "device=cpu"])
    policy = build_policy(cfg).eval()
    ppo = PPO(policy, PPOConfig(lr=lr, num_mini_batch=2))
    return policy, ppo, _filled_storage(policy, 6, 4, 64, seed=1)


def test_update_changes_weights():
    policy, ppo, st = _ppo_setup()
    before = copy.deepcopy(policy.state_dict())
    stats = ppo.update(st)
    assert stats["skipped"] == 0.0 and math.isfinite(stats["loss"])
    assert not torch.equal(before["actor.weight"], policy.state_dict()["actor.weight"])
    # The normaliser statistics are updated by the PPO minibatches (train mode), as in habitat.
    assert policy.state_dict()["encoder.normalizer._count"] > before["encoder.normalizer._count"]


@pytest.mark.parametrize("bad", [math.nan, math.inf])
def test_non_finite_loss_skips_update_and_keeps_weights(bad):
    policy, ppo, st = _ppo_setup()
    ppo.update(st)  # so the optimizer has state that must survive too
    before = copy.deepcopy(policy.state_dict())
    opt_before = copy.deepcopy(ppo.optimizer.state_dict())
    st.returns[2, 3] = bad
    with pytest.warns(RuntimeWarning, match="PPO update skipped"):
        stats = ppo.update(st)
    assert stats["skipped"] == 1.0
    after = policy.state_dict()
    assert all(torch.equal(before[k], after[k]) for k in before)
    for k, v in opt_before["state"].items():
        assert torch.equal(v["exp_avg"], ppo.optimizer.state_dict()["state"][k]["exp_avg"])
    assert not policy.training
