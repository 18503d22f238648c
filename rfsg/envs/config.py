"""Environment and task settings (owned by ``rfsg.envs``)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal


@dataclass
class EnvConfig:
    backend: Literal["miniworld", "habitat"] = "miniworld"
    """Simulator: the embedded MiniWorld apartments, or habitat-lab (Gibson/HM3D, see docs/habitat.md)."""
    split: str = "train"
    """Scene split: train, val, test or test_unseen."""
    resolution: int = 128
    """Square RGB and goal image size in pixels (64 for fast runs)."""
    hfov: float = 90.0
    """Horizontal field of view in degrees."""
    num_actions: Literal[4, 5] = 5
    """5: STOP, FORWARD, LEFT, RIGHT, BACKWARD (the paper); 4: Habitat parity without BACKWARD."""
    forward_step: float = 0.25
    """Metres per FORWARD/BACKWARD."""
    turn_angle: float = 30.0
    """Degrees per TURN_LEFT/TURN_RIGHT."""
    success_distance: float = 1.0
    """STOP within this geodesic distance (m) of the goal is a success."""
    max_steps: int = 500
    """Episode step limit (the paper trains with 1000 and evaluates with 500)."""
    reward: Literal["habitat", "distance_to_view"] = "distance_to_view"
    """habitat: slack + decrease in geodesic distance + success bonus; distance_to_view: FGPrompt/ZER."""
    slack_reward: float = -0.01
    success_reward: float = 2.5
    max_detections: int = 16
    """K: the detections observation is a K x 6 array (x1, y1, x2, y2, confidence, class id)."""
