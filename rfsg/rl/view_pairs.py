"""The rendered views of ``rfsg pretrain`` and the labels of their (goal, observation) pairs: one
:class:`ViewPairs` per split, cached as ``.npz`` (rfsg.rl.pretrain renders them, rfsg.rl.rollout_pairs
records them from an agent's episodes)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from rfsg.envs.supervision import goal_relative

COVIS_CELL = 16
"""Pixels per side of a co-visibility cell: the stride of the third ResNet9 stage, whose map the head reads."""


@dataclass
class ViewPairs:
    """Rendered views of some scenes and the geodesic distance of every (goal, observation) pair (or, from
    rfsg.rl.rollout_pairs, an agent's episodes: one "scene" per episode, its goal the only goal).

    Observations of scene ``s`` are rows ``obs_start[s]:obs_start[s + 1]``; goal ``g`` (of scene
    ``goal_scene[g]``) has the distances to them, and the expert's action at them, in
    ``dist[dist_start[g]:dist_start[g + 1]]`` and ``action[...]``."""

    obs: np.ndarray         # (N, H, W, 3) uint8
    obs_pose: np.ndarray    # (N, 3) x, z, heading
    obs_start: np.ndarray   # (S + 1,)
    goals: np.ndarray       # (G, H, W, 3) uint8
    goal_pose: np.ndarray   # (G, 3)
    goal_scene: np.ndarray  # (G,)
    dist: np.ndarray        # (sum over goals of its scene's observation count,) float32, inf = unreachable
    action: np.ndarray      # like dist, int8: the shortest-path expert's action from the observation pose
    dist_start: np.ndarray  # (G + 1,)
    visible: np.ndarray     # like dist, bool: the goal position in view from the observation pose (rfsg.envs.visibility)
    obs_cells: np.ndarray   # (N, C, C) uint8: per cell of 16 x 16 px, the object id covering >= COVIS_COVER of it, else 0
    goal_objects: np.ndarray  # (G, 256) bool: the object ids in view in each goal image (>= env.det_min_pixels pixels)
    obs_depth: np.ndarray   # (N, C, C) float16: per cell of 16 x 16 px, the mean depth (m, at most DEPTH_MAX)

    def save(self, path: str | Path) -> None:
        path = Path(path)
        tmp = path.with_name(path.name + ".tmp.npz")
        np.savez(tmp, **self.__dict__)
        tmp.replace(path)

    @classmethod
    def load(cls, path: str | Path) -> "ViewPairs":
        with np.load(path) as f:
            return cls(**{k: f[k] for k in cls.__dataclass_fields__})

    @classmethod
    def concatenate(cls, parts: list["ViewPairs"]) -> "ViewPairs":
        """The scenes of ``parts``, in order, as one set."""
        obs_off = np.cumsum([0] + [len(p.obs) for p in parts])
        scene_off = np.cumsum([0] + [len(p.obs_start) - 1 for p in parts])
        dist_off = np.cumsum([0] + [len(p.dist) for p in parts])
        return cls(np.concatenate([p.obs for p in parts]), np.concatenate([p.obs_pose for p in parts]),
                   np.concatenate([[0]] + [p.obs_start[1:] + o for p, o in zip(parts, obs_off)]),
                   np.concatenate([p.goals for p in parts]), np.concatenate([p.goal_pose for p in parts]),
                   np.concatenate([p.goal_scene + o for p, o in zip(parts, scene_off)]),
                   np.concatenate([p.dist for p in parts]), np.concatenate([p.action for p in parts]),
                   np.concatenate([[0]] + [p.dist_start[1:] + o for p, o in zip(parts, dist_off)]),
                   np.concatenate([p.visible for p in parts]), np.concatenate([p.obs_cells for p in parts]),
                   np.concatenate([p.goal_objects for p in parts]), np.concatenate([p.obs_depth for p in parts]))

    def distances(self, g: int) -> np.ndarray:
        return self.dist[self.dist_start[g]:self.dist_start[g + 1]]

    def visibility(self, goal_ids: np.ndarray, obs_rows: np.ndarray, max_yaw: float = math.pi) -> np.ndarray:
        """(M * K,) bool for goals ``goal_ids`` with K rows each (the layout of ``sample_batch``): is the
        goal position in view from the observation, with the two cameras' headings at most ``max_yaw``
        (rad) apart (:meth:`shares_view`)."""
        k = len(obs_rows) // len(goal_ids)
        out = np.empty(len(obs_rows), bool)
        for i, g in enumerate(goal_ids):
            rows = obs_rows[i * k:(i + 1) * k]
            out[i * k:(i + 1) * k] = self.shares_view(g, max_yaw)[rows - self.obs_start[self.goal_scene[g]]]
        return out

    def shares_view(self, g: int, max_yaw: float = math.pi) -> np.ndarray:
        """(K,) bool over goal ``g``'s scene's observations: the goal position is in view and the
        cameras' headings differ by at most ``max_yaw`` (rad; pi: in view is enough). The goal position
        in view says where the goal camera stands, not what it shows: facing back at the observer it
        shows nothing the observation does (docs/results.md, "What the direction target asks")."""
        seen = self.visible[self.dist_start[g]:self.dist_start[g + 1]]
        if max_yaw >= math.pi:
            return seen
        s = self.goal_scene[g]
        yaw = self.goal_pose[g, 2] - self.obs_pose[self.obs_start[s]:self.obs_start[s + 1], 2]
        return seen & (np.abs(np.arctan2(np.sin(yaw), np.cos(yaw))) <= max_yaw)

    def covisibility(self, goal_ids: np.ndarray, obs_rows: np.ndarray) -> np.ndarray:
        """(M * K, C, C) float32 for goals ``goal_ids`` with K rows each: 1 where the observation's cell
        shows an object that is also in view in the goal image (ids are per scene, and a pair never
        leaves its scene). It says where in the view the goal's contents lie."""
        goal = np.repeat(goal_ids, len(obs_rows) // len(goal_ids))[:, None, None]
        cells = self.obs_cells[obs_rows]
        return ((cells > 0) & self.goal_objects[goal, cells]).astype(np.float32)

    def actions(self, g: int, obs_rows: np.ndarray) -> np.ndarray:
        """The expert's action at observation rows ``obs_rows`` towards goal ``g`` -> (K,) int64."""
        seg = self.action[self.dist_start[g]:self.dist_start[g + 1]]
        return seg[obs_rows - self.obs_start[self.goal_scene[g]]].astype(np.int64)

    def labels(self, g: int, obs_rows: np.ndarray, success_distance: float,
               max_heading_error: float = math.pi) -> np.ndarray:
        """``goal_relative`` of observation rows ``obs_rows`` (of goal ``g``'s scene) -> (K, 6), the STOP
        bit a view match within ``max_heading_error`` (rad)."""
        s = self.goal_scene[g]
        gx, gz, gdir = self.goal_pose[g]
        d = self.distances(g)[obs_rows - self.obs_start[s]]
        return np.stack([goal_relative(self.obs_pose[o, :2], self.obs_pose[o, 2], (gx, gz), gdir, float(dd),
                                       success_distance, max_heading_error) for o, dd in zip(obs_rows, d)])
