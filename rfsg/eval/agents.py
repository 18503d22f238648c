"""The agents ``rfsg eval`` runs: the trained policy, and the two reference rows on the same
episodes, a uniform random agent (lower bound) and a shortest-path follower (upper bound).

Every agent sees a batch of observations from the vector env and ``starts``, True where that
observation is the first of a new episode, and returns one action per env.
"""

from __future__ import annotations

from typing import Protocol

import numpy as np


class Agent(Protocol):
    name: str

    def reset(self, num_envs: int) -> None: ...

    def act(self, obs: dict, starts: np.ndarray, envs) -> np.ndarray: ...


class RandomAgent:
    """Uniform over the whole action set, STOP included, as habitat's benchmark random agent: it
    mostly stops within a few steps, so its SR is the rate of episodes that start within the
    success distance. Env i draws from ``default_rng([seed, i])``, so the row depends on the seed
    and on ``num_envs``."""

    name = "random"

    def __init__(self, num_actions: int, seed: int):
        self.num_actions = num_actions
        self.seed = seed

    def reset(self, num_envs: int) -> None:
        self.rngs = [np.random.default_rng([self.seed, i]) for i in range(num_envs)]

    def act(self, obs: dict, starts: np.ndarray, envs) -> np.ndarray:
        return np.array([r.integers(self.num_actions) for r in self.rngs], dtype=np.int64)


class OracleAgent:
    """Follows the geodesic distance field of each env (``env.unwrapped.oracle_action()``) and
    calls STOP at the goal: the upper bound on the same episodes."""

    name = "oracle"

    def reset(self, num_envs: int) -> None:
        pass

    def act(self, obs: dict, starts: np.ndarray, envs) -> np.ndarray:
        return np.asarray(envs.call("oracle_action"), dtype=np.int64)


class PolicyAgent:
    """A policy with the ``act`` contract of docs/architecture.md, stepping a batch of envs. It
    keeps the recurrent state (GRU and scene-graph memory, and the goal cache) and the previous
    actions; the state of an env is reset by ``masks = 0`` on the first observation of each of its
    episodes.

    An ``RFSGPolicy`` acts through ``rfsg.models.fast.FastPolicy`` (its goal side encoded once per
    episode), the same step the training rollouts take; any other object with the ``act`` contract
    (``OnnxPolicy``, a ``FastPolicy``, the reference ``RFSGPolicy.act`` wrapped for a test) is used as is."""

    name = "policy"

    def __init__(self, policy, device, deterministic: bool = True, seed: int = 0, sample_moves: bool = False,
                 move_temperature: float = 1.0):
        from rfsg.models.fast import FastPolicy
        from rfsg.models.policy import RFSGPolicy

        self.policy = FastPolicy(policy) if isinstance(policy, RFSGPolicy) else policy
        if sample_moves and not hasattr(self.policy, "forward_step"):
            raise ValueError("eval.sample_moves needs the action logits: use a torch checkpoint (the fast path), "
                             f"not {type(self.policy).__name__}")
        self.device = device
        self.deterministic = deterministic
        self.sample_moves, self.move_temperature = sample_moves, move_temperature
        self.seed = seed
        self.state = None
        self.generator = None

    def reset(self, num_envs: int) -> None:
        import torch

        if not self.deterministic:
            torch.manual_seed(self.seed)
        if self.sample_moves:
            self.generator = torch.Generator(device=self.device).manual_seed(self.seed)
        self.state = self.policy.initial_state(num_envs, self.device)
        self.prev_actions = torch.zeros(num_envs, 1, dtype=torch.long, device=self.device)

    def act(self, obs: dict, starts: np.ndarray, envs=None) -> np.ndarray:
        import torch

        from rfsg.rl.rollout import obs_to_torch

        obs = obs_to_torch(obs, self.device)
        masks = torch.as_tensor(~np.asarray(starts, bool), dtype=torch.float32, device=self.device)[:, None]
        with torch.inference_mode():
            if self.sample_moves:
                from rfsg.models.policy import greedy_stop_sampled_moves

                logits, _, self.state = self.policy.forward_step(obs, self.state, self.prev_actions, masks)
                action = greedy_stop_sampled_moves(logits, self.generator, self.move_temperature)
            else:
                _, action, _, self.state = self.policy.act(obs, self.state, self.prev_actions, masks,
                                                           deterministic=self.deterministic)
        self.prev_actions = action.reshape(-1, 1).long()
        return action.reshape(-1).cpu().numpy().astype(np.int64)


def make_agent(kind: str, cfg, device=None, policy=None):
    """``kind`` is policy, random or oracle; ``policy`` is needed for the first."""
    if kind == "random":
        return RandomAgent(cfg.env.num_actions, cfg.seed)
    if kind == "oracle":
        return OracleAgent()
    if policy is None:
        raise ValueError("the policy agent needs a policy: pass --checkpoint PATH")
    return PolicyAgent(policy, device, cfg.eval.deterministic, cfg.seed, cfg.eval.sample_moves,
                       cfg.eval.move_temperature)


def load_policy(path, device):
    """``(policy, cfg)`` from a checkpoint (the format of docs/architecture.md, Checkpoints)."""
    from pathlib import Path

    from rfsg.rl.checkpoint import CheckpointError
    from rfsg.rl.checkpoint import load_policy as _load

    if not Path(path).is_file():
        raise CheckpointError(f"checkpoint not found: {path} (train one with `rfsg train`; "
                              f"`rfsg eval --agent oracle` or `--agent random` needs none)")
    return _load(path, device)


def graph_adjacency(state: dict | None, i: int) -> np.ndarray | None:
    """Env ``i``'s scene-graph adjacency (n x n, the n filled nodes) from the policy state, or None
    when the agent has no scene graph (``graph_adj`` / ``graph_valid`` of rfsg.models.scene_graph)."""
    if not state or "graph_adj" not in state:
        return None
    n = int((state["graph_valid"][i] > 0.5).sum())
    return state["graph_adj"][i, :n, :n].float().cpu().numpy()
