"""Is a floor point in the camera's view: inside the horizontal field of view, with a clear line of
sight past the walls.

Exact 2-D geometry on the floor plan (``Scene.wall_segments``, the walls MiniWorld collides against,
doorways open); objects and furniture do not occlude. This is what "the goal position has been in
view" means for ``rfsg diagnose`` and the searching expert.
"""

from __future__ import annotations

import math

import numpy as np


def _cross(o: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """z of (a - o) x (b - o), broadcast over leading axes of (..., 2) arrays."""
    return (a[..., 0] - o[..., 0]) * (b[..., 1] - o[..., 1]) - (a[..., 1] - o[..., 1]) * (b[..., 0] - o[..., 0])


def line_of_sight(walls: np.ndarray, origin, points: np.ndarray) -> np.ndarray:
    """(K,) bool: the segment from ``origin`` (x, z) to each of the (K, 2) ``points`` crosses no wall of
    the (S, 2, 2) ``walls``. Touching a wall's end point does not block (a doorway's edge)."""
    p = np.broadcast_to(np.asarray(origin, np.float64), (len(points), 2))[:, None]  # (K, 1, 2)
    q = np.asarray(points, np.float64)[:, None]
    a, b = walls[None, :, 0], walls[None, :, 1]  # (1, S, 2)
    d1, d2 = _cross(p, q, a), _cross(p, q, b)
    d3, d4 = _cross(a, b, p), _cross(a, b, q)
    crosses = (d1 * d2 < 0) & (d3 * d4 < 0)
    return ~crosses.any(axis=1)


def in_field_of_view(agent_xz, agent_dir: float, points: np.ndarray, hfov_deg: float) -> np.ndarray:
    """(K,) bool: each (K, 2) point lies within half the horizontal field of view of the heading
    (MiniWorld's convention: forward is ``(cos dir, -sin dir)`` in (x, z)). A point at the camera counts."""
    v = np.asarray(points, np.float64) - np.asarray(agent_xz, np.float64)
    c, s = math.cos(agent_dir), math.sin(agent_dir)
    forward = v[:, 0] * c - v[:, 1] * s
    left = -v[:, 0] * s - v[:, 1] * c
    bearing = np.abs(np.arctan2(left, forward))
    return (bearing <= math.radians(hfov_deg) / 2 + 1e-9) | (np.hypot(forward, left) < 1e-6)


def sees(walls: np.ndarray, agent_xz, agent_dir: float, points: np.ndarray, hfov_deg: float) -> np.ndarray:
    """(K,) bool: in the field of view and in line of sight."""
    points = np.asarray(points, np.float64).reshape(-1, 2)
    return in_field_of_view(agent_xz, agent_dir, points, hfov_deg) & line_of_sight(walls, agent_xz, points)
