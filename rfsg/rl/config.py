"""PPO and training-run settings (owned by ``rfsg.rl``)."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass
class PPOConfig:
    lr: float = 2.5e-4
    eps: float = 1e-5
    clip: float = 0.2
    value_loss_coef: float = 0.5
    entropy_coef: float = 0.01
    max_grad_norm: float = 0.2
    ppo_epochs: int = 2
    num_mini_batch: int = 2
    num_steps: int = 128
    gamma: float = 0.99
    gae_lambda: float = 0.95


@dataclass
class TrainConfig:
    num_envs: int = 10
    total_frames: int = 1_000_000
    run_dir: str = "runs/default"
