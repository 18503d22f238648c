"""Rollout storage: one PPO rollout of ``T`` steps from ``N`` environments, time-major.

Index ``t`` of ``obs``, ``states``, ``prev_actions`` and ``masks`` is what was fed to ``policy.act``
at step t; these have ``T + 1`` slots so that the input of the step after the rollout (needed for
the bootstrap value, and the first input of the next rollout) lives in slot T. ``actions``,
``log_probs``, ``values``, ``rewards``, ``ended`` and ``bootstrap_values`` are per step, ``T`` slots.

Images stay uint8 (the policy normalises them), so a step costs about ``2 * 3 * H * W`` bytes of
images plus the recurrent state (which includes the scene-graph memory); ``bytes_per_step`` reports
the exact figure and docs/training.md lists it for the shipped configs.
"""

from __future__ import annotations

from typing import Iterator

import numpy as np
import torch

from rfsg.rl.gae import compute_gae


def _alloc(template: dict[str, torch.Tensor], length: int, num_envs: int, device) -> dict[str, torch.Tensor]:
    return {k: torch.zeros((length, num_envs, *v.shape[1:]), dtype=v.dtype, device=device) for k, v in template.items()}


def obs_to_torch(obs: dict, device) -> dict[str, torch.Tensor]:
    """Batched numpy observations from the vector env to tensors on ``device`` (dtypes kept)."""
    return {k: torch.as_tensor(np.asarray(v)).to(device) for k, v in obs.items()}


class RolloutStorage:
    def __init__(
        self,
        num_steps: int,
        num_envs: int,
        obs_template: dict[str, torch.Tensor],
        state_template: dict[str, torch.Tensor],
        device,
        label_template: dict[str, torch.Tensor] | None = None,
    ):
        """``obs_template`` / ``state_template``: a batch (first dim = envs) of observations and of
        ``policy.initial_state``; only their shapes and dtypes are used. ``label_template``: the
        privileged per-observation training signals (rfsg.envs.supervision), stored like ``obs``."""
        T, N = num_steps, num_envs
        self.num_steps, self.num_envs, self.device = T, N, torch.device(device)
        self.obs = _alloc(obs_template, T + 1, N, device)
        self.labels = _alloc(label_template or {}, T + 1, N, device)
        self.states = _alloc(state_template, T + 1, N, device)
        self.prev_actions = torch.zeros(T + 1, N, 1, dtype=torch.long, device=device)
        self.masks = torch.zeros(T + 1, N, 1, device=device)
        self.actions = torch.zeros(T, N, 1, dtype=torch.long, device=device)
        self.log_probs = torch.zeros(T, N, 1, device=device)
        self.values = torch.zeros(T, N, 1, device=device)
        self.rewards = torch.zeros(T, N, 1, device=device)
        self.ended = torch.zeros(T, N, 1, device=device)
        self.bootstrap_values = torch.zeros(T, N, 1, device=device)
        self.advantages = torch.zeros(T, N, 1, device=device)
        self.returns = torch.zeros(T, N, 1, device=device)
        self.step = 0

    @property
    def bytes_per_step(self) -> int:
        """Storage bytes per environment step (all buffers, divided by T * N)."""
        tensors = [*self.obs.values(), *self.labels.values(), *self.states.values(), self.prev_actions, self.masks, self.actions,
                   self.log_probs, self.values, self.rewards, self.ended, self.bootstrap_values,
                   self.advantages, self.returns]
        total = sum(t.numel() * t.element_size() for t in tensors)
        return total // (self.num_steps * self.num_envs)

    def start(self, obs: dict[str, torch.Tensor], state: dict[str, torch.Tensor],
              labels: dict[str, torch.Tensor] | None = None) -> None:
        """Begin from fresh episodes (at the start of training and after each environment reset)."""
        for k, v in obs.items():
            self.obs[k][0].copy_(v)
        for k, v in (labels or {}).items():
            self.labels[k][0].copy_(v)
        for k, v in state.items():
            self.states[k][0].copy_(v)
        self.prev_actions[0].zero_()
        self.masks[0].zero_()
        self.step = 0

    def current(self) -> tuple[dict, dict, torch.Tensor, torch.Tensor]:
        """The ``(obs, state, prev_actions, masks)`` to feed to ``policy.act`` now."""
        t = self.step
        return ({k: v[t] for k, v in self.obs.items()}, {k: v[t] for k, v in self.states.items()},
                self.prev_actions[t], self.masks[t])

    def insert(self, next_obs, next_state, actions, log_probs, values, rewards, ended, bootstrap_values,
               next_labels: dict[str, torch.Tensor] | None = None) -> None:
        """Record step t (its action, log-prob, value, reward, end flag) and the input of step t + 1."""
        t = self.step
        for k, v in next_obs.items():
            self.obs[k][t + 1].copy_(v)
        for k, v in (next_labels or {}).items():
            self.labels[k][t + 1].copy_(v)
        for k, v in next_state.items():
            self.states[k][t + 1].copy_(v)
        self.actions[t].copy_(actions)
        self.prev_actions[t + 1].copy_(actions)
        self.log_probs[t].copy_(log_probs)
        self.values[t].copy_(values)
        self.rewards[t].copy_(rewards)
        self.ended[t].copy_(ended)
        self.masks[t + 1].copy_(1.0 - ended)
        self.bootstrap_values[t].copy_(bootstrap_values)
        self.step = t + 1

    def compute_returns(self, next_value: torch.Tensor, gamma: float, gae_lambda: float) -> None:
        """GAE over the steps collected so far (fewer than T after a DD-PPO preemption)."""
        n = self.step
        adv, ret = compute_gae(self.rewards[:n], self.values[:n], next_value, self.ended[:n],
                               self.bootstrap_values[:n], gamma, gae_lambda)
        self.advantages[:n] = adv
        self.returns[:n] = ret

    def minibatches(self, num_mini_batch: int, generator: torch.Generator | None = None) -> Iterator[dict]:
        """Yield ``num_mini_batch`` batches of whole env sequences, ``(T, N / num_mini_batch, ...)``.

        Splitting by environment keeps each recurrent sequence intact: the GRU restarts from the
        state stored at step 0 and the masks reset it wherever an episode started.
        """
        n, N = self.step, self.num_envs
        if num_mini_batch > N:
            raise ValueError(f"ppo.num_mini_batch ({num_mini_batch}) must not exceed train.num_envs ({N})")
        perm = torch.randperm(N, generator=generator)
        for envs in perm.chunk(num_mini_batch):
            envs = envs.to(self.device)
            yield {
                "obs": {k: v[:n, envs] for k, v in self.obs.items()},
                "labels": {k: v[:n, envs] for k, v in self.labels.items()},
                "states": {k: v[:n, envs] for k, v in self.states.items()},
                "prev_actions": self.prev_actions[:n, envs],
                "masks": self.masks[:n, envs],
                "actions": self.actions[:n, envs],
                "log_probs": self.log_probs[:n, envs],
                "values": self.values[:n, envs],
                "returns": self.returns[:n, envs],
                "advantages": self.advantages[:n, envs],
            }

    def after_update(self) -> None:
        """Carry the input of the step after this rollout into slot 0 for the next one."""
        n = self.step
        for buf in (*self.obs.values(), *self.labels.values(), *self.states.values(), self.prev_actions, self.masks):
            buf[0].copy_(buf[n])
        self.step = 0
