"""GAE, returns and time-limit bootstrapping on synthetic data (in the style of SB3's test_gae.py)."""

import pytest
import torch

from rfsg.rl.gae import compute_gae


def _naive_gae(rewards, values, next_value, ended, boot, gamma, lam):
    """Direct sum A_t = sum_l (gamma lam)^l delta_{t+l}, stopping at the end of the episode."""
    T, N = rewards.shape[:2]
    adv = torch.zeros(T, N)
    for n in range(N):
        for t in range(T):
            total, coef = 0.0, 1.0
            for u in range(t, T):
                following = next_value[n, 0] if u == T - 1 else values[u + 1, n, 0]
                v_next = boot[u, n, 0] if ended[u, n, 0] else following
                delta = rewards[u, n, 0] + gamma * v_next - values[u, n, 0]
                total += coef * delta
                if ended[u, n, 0]:
                    break
                coef *= gamma * lam
            adv[t, n] = total
    return adv.unsqueeze(-1)


def _random_rollout(T=17, N=5, seed=0):
    g = torch.Generator().manual_seed(seed)
    rewards = torch.randn(T, N, 1, generator=g)
    values = torch.randn(T, N, 1, generator=g)
    next_value = torch.randn(N, 1, generator=g)
    ended = (torch.rand(T, N, 1, generator=g) < 0.2).float()
    truncated = ended * (torch.rand(T, N, 1, generator=g) < 0.5).float()
    boot = truncated * torch.randn(T, N, 1, generator=g)
    return rewards, values, next_value, ended, boot


@pytest.mark.parametrize("gamma,lam", [(0.99, 0.95), (0.9, 1.0), (0.5, 0.0), (1.0, 1.0)])
def test_matches_direct_sum(gamma, lam):
    data = _random_rollout()
    adv, ret = compute_gae(*data, gamma, lam)
    torch.testing.assert_close(adv, _naive_gae(*data, gamma, lam), rtol=1e-5, atol=1e-5)
    torch.testing.assert_close(ret, adv + data[1])


def test_lambda_one_is_monte_carlo_return():
    rewards, values, next_value, ended, boot = _random_rollout(seed=1)
    _, ret = compute_gae(rewards, values, next_value, ended, boot, 0.9, 1.0)
    T, N = rewards.shape[:2]
    for n in range(N):
        g = next_value[n, 0]
        for t in reversed(range(T)):
            g = rewards[t, n, 0] + 0.9 * (boot[t, n, 0] if ended[t, n, 0] else g)
            assert ret[t, n, 0] == pytest.approx(float(g), abs=1e-5)


def _one_env(T, ended_at=None, boot=0.0):
    ended = torch.zeros(T, 1, 1)
    bv = torch.zeros(T, 1, 1)
    if ended_at is not None:
        ended[ended_at] = 1.0
        bv[ended_at] = boot
    return torch.ones(T, 1, 1), torch.zeros(T, 1, 1), torch.zeros(1, 1), ended, bv


def test_hand_computed_termination_and_truncation():
    # Reward 1 per step, V = 0, gamma 0.5, lambda 1, episode ends at the last of 3 steps.
    # Terminated: returns 1.75, 1.5, 1.  Truncated with V(final_obs) = 4: 1 + 0.5 * 4 = 3, 2.5, 2.25.
    _, ret = compute_gae(*_one_env(3, ended_at=2, boot=0.0), 0.5, 1.0)
    assert ret.flatten().tolist() == [1.75, 1.5, 1.0]
    _, ret = compute_gae(*_one_env(3, ended_at=2, boot=4.0), 0.5, 1.0)
    assert ret.flatten().tolist() == [2.25, 2.5, 3.0]


def test_episode_boundary_cuts_the_recursion():
    # An episode ends (terminated) at step 1; the next one runs on to the rollout end with V(s_T) = 10.
    rewards, values, next_value, ended, boot = _one_env(4, ended_at=1)
    next_value[:] = 10.0
    _, ret = compute_gae(rewards, values, next_value, ended, boot, 0.5, 1.0)
    assert ret.flatten().tolist() == [1.5, 1.0, 1 + 0.5 * (1 + 0.5 * 10), 1 + 0.5 * 10]


def test_constant_reward_infinite_horizon_fixed_point():
    # With the true value V = r / (1 - gamma) everywhere, every TD error and advantage is 0,
    # also across a truncation bootstrapped with the same V.
    gamma, T = 0.9, 20
    v = 1.0 / (1 - gamma)
    rewards, values, next_value, ended, boot = _one_env(T, ended_at=7, boot=v)
    values[:] = v
    next_value[:] = v
    adv, ret = compute_gae(rewards, values, next_value, ended, boot, gamma, 0.95)
    torch.testing.assert_close(adv, torch.zeros_like(adv), atol=1e-5, rtol=0)
