"""Generalised advantage estimation with time-limit bootstrapping.

Schulman et al. 2016, Eq. 16: ``A_t = sum_l (gamma lambda)^l delta_{t+l}`` with
``delta_t = r_t + gamma V_next(t) - V(s_t)``. The next-state value depends on how step t ended:

- the episode goes on: ``V(s_{t+1})``;
- it terminated (STOP): 0;
- it was truncated at the step limit: ``V`` of the final observation, which the vectorised env hands
  back in ``final_obs`` because the returned observation already belongs to the next episode.
  Treating a truncation as a termination (what habitat does) teaches the critic that time runs out,
  which it cannot observe.

The recursion is cut wherever an episode ended, so advantages never leak across episodes.
"""

from __future__ import annotations

import torch


def compute_gae(
    rewards: torch.Tensor,
    values: torch.Tensor,
    next_value: torch.Tensor,
    ended: torch.Tensor,
    bootstrap_values: torch.Tensor,
    gamma: float,
    gae_lambda: float,
) -> tuple[torch.Tensor, torch.Tensor]:
    """Return ``(advantages, returns)``, both ``(T, N, 1)``.

    ``rewards``, ``values``, ``ended`` (1.0 where the episode ended at step t, by termination or
    truncation) and ``bootstrap_values`` (``V(final_obs)`` where step t was a truncation, else 0) are
    ``(T, N, 1)``; ``next_value`` is ``V(s_T)``, ``(N, 1)``. ``returns = advantages + values`` are
    the value-function targets (TD(lambda) returns).
    """
    T = rewards.shape[0]
    advantages = torch.zeros_like(rewards)
    last = torch.zeros_like(next_value)
    for t in reversed(range(T)):
        following = next_value if t == T - 1 else values[t + 1]
        keep = 1.0 - ended[t]
        v_next = keep * following + bootstrap_values[t]
        delta = rewards[t] + gamma * v_next - values[t]
        last = delta + gamma * gae_lambda * keep * last
        advantages[t] = last
    return advantages, advantages + values
