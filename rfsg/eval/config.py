"""Evaluation settings (owned by ``rfsg.eval``)."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass
class EvalConfig:
    split: str = "test"
    deterministic: bool = True
    """Greedy actions (the official code samples; set false and a seed for sampling)."""
    num_envs: int = 2
