"""The ImageNav task rules as plain functions: actions, success, SPL and the two rewards.

No simulator state here, so the arithmetic is tested on hand-made cases.
"""

from __future__ import annotations

import math

# Habitat numbering.
STOP, MOVE_FORWARD, TURN_LEFT, TURN_RIGHT, MOVE_BACKWARD = range(5)
ACTION_NAMES = ("STOP", "MOVE_FORWARD", "TURN_LEFT", "TURN_RIGHT", "MOVE_BACKWARD")


def is_success(called_stop: bool, distance: float, success_distance: float) -> bool:
    """Habitat's Success: STOP was called closer than ``success_distance`` (geodesic)."""
    return bool(called_stop and distance < success_distance)


def _efficiency(shortest: float, path_length: float) -> float:
    """l / max(l, p), taken as 1 when l = 0: an episode that starts at the goal has nothing to waste."""
    if shortest < 0 or path_length < 0:
        raise ValueError(f"shortest ({shortest}) and path_length ({path_length}) must be >= 0")
    return 1.0 if shortest == 0 else shortest / max(shortest, path_length)


def spl(success: bool, shortest: float, path_length: float) -> float:
    """SPL = S * l / max(p, l) (Anderson et al. 2018), ``l`` the start geodesic distance, ``p`` the path walked.

    With l = 0 (start at the goal) SPL is S, habitat's convention."""
    return float(success) * _efficiency(shortest, path_length)


def soft_spl(final_distance: float, shortest: float, path_length: float) -> float:
    """Habitat's soft SPL: max(0, 1 - d_T / l) * l / max(l, p).

    With l = 0 the progress term is its limit for l -> 0: 1 if the agent ends on the goal (d_T = 0),
    else 0, and the efficiency term is 1 as in :func:`spl`."""
    if shortest == 0:
        return float(final_distance <= 0) * _efficiency(shortest, path_length)
    return max(0.0, 1.0 - final_distance / shortest) * _efficiency(shortest, path_length)


def heading_error(dir_a: float, dir_b: float) -> float:
    """Absolute angle (rad, in [0, pi]) between two headings: the yaw part of habitat's angle_between_quaternions."""
    return abs((dir_a - dir_b + math.pi) % (2 * math.pi) - math.pi)


def distance_to_view(distance: float, angle: float, success_distance: float) -> float:
    """FGPrompt/ZER DistanceToView: DtV = d + (theta if d <= success distance else pi)."""
    return distance + (angle if distance <= success_distance else math.pi)


def view_match(success: bool, distance: float, angle: float, radius: float, weight: float, max_angle: float) -> float:
    """FGPrompt's ViewMatch: S * [(1 - w) + w * 1(theta <= max_angle)] within ``radius`` of the goal, else 0.

    The official code reads ``radius`` from a config key that does not exist and gets 0, so the
    score (and with it the success bonus) is 0; pass ``radius=0.0`` to reproduce that."""
    if not success or distance > radius:
        return 0.0
    return (1.0 - weight) + weight * float(angle <= max_angle)


def habitat_reward(prev_distance: float, distance: float, success: bool, slack: float, success_reward: float) -> float:
    """slack + (d_{t-1} - d_t) + success_reward * S."""
    return slack + (prev_distance - distance) + success_reward * float(success)


def distance_to_view_reward(prev_dtv: float, dtv: float, match: float, slack: float, success_reward: float) -> float:
    """slack + (DtV_{t-1} - DtV_t) + success_reward * ViewMatch."""
    return slack + (prev_dtv - dtv) + success_reward * match
