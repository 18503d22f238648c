"""Privileged training signals: the expert's action and the goal relative to the agent.

Both come from the simulator's state, not from the images, so they exist in training only: the env
puts them in ``info`` (``env.supervision=true``) and the trainer stores them next to the
observation they describe. ``goal_relative`` is, for the returned observation::

    [geodesic distance (m), goal forward (m), goal left (m), cos(dyaw), sin(dyaw), STOP would succeed]

with the goal position in the agent's frame (forward along the camera axis, left to its left) and
``dyaw`` the goal view's heading minus the agent's, wrapped to (-pi, pi]. "STOP would succeed" is a
view match (``env.stop_label_angle``): within the success distance *and* facing the goal view's way,
because a label that ignores the heading marks frames facing away from the goal as the goal, which
no camera can tell from the pixels.
"""

from __future__ import annotations

import math

import numpy as np

GOAL_RELATIVE = ("distance", "forward", "left", "cos_dyaw", "sin_dyaw", "stop_success")
"""The components of ``goal_relative``, in order."""


def goal_relative(agent_xz, agent_dir: float, goal_xz, goal_dir: float, distance: float,
                  success_distance: float, max_heading_error: float = math.pi) -> np.ndarray:
    """The ``goal_relative`` vector (float32, len(GOAL_RELATIVE)); headings in MiniWorld's convention
    (yaw 0 looks down +x, forward is ``(cos yaw, -sin yaw)`` in (x, z), turning left adds yaw).
    ``max_heading_error`` (rad) is the view-match tolerance of the STOP bit (pi: any heading)."""
    dx, dz = goal_xz[0] - agent_xz[0], goal_xz[1] - agent_xz[1]
    c, s = math.cos(agent_dir), math.sin(agent_dir)
    forward = dx * c - dz * s
    left = -dx * s - dz * c
    dyaw = (goal_dir - agent_dir + math.pi) % (2 * math.pi) - math.pi
    return np.array([distance, forward, left, math.cos(dyaw), math.sin(dyaw), float(distance < success_distance and abs(dyaw) <= max_heading_error + 1e-9)],
                    np.float32)
