"""Geodesic distance on an occupancy grid of the agent's configuration space.

A grid cell is free when its centre is inside a room, at least the agent radius from every wall
segment and at least ``agent_radius + object_radius`` from every object centre: exactly the test
MiniWorld's ``intersect()`` applies to the agent, so free cells are the positions the agent can occupy.

Distances come from one Dijkstra run per goal (``scipy.sparse.csgraph``) on a 16-neighbour grid graph
(the 8 king moves plus the 8 knight moves, which bounds the error against the true Euclidean
shortest path to about 2.7% instead of 8% for 8 neighbours). Moves never cut a blocked corner.
Each step then looks its distance up in O(1).
"""

from __future__ import annotations

import math

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra

from rfsg.envs.scenes import Scene

# (dz, dx) moves of half the neighbourhood (the graph is undirected) and the cells each must keep free.
_MOVES = (
    ((0, 1), ()), ((1, 0), ()),
    ((1, 1), ((0, 1), (1, 0))), ((1, -1), ((0, -1), (1, 0))),
    ((1, 2), ((0, 1), (1, 1))), ((2, 1), ((1, 0), (1, 1))),
    ((1, -2), ((0, -1), (1, -1))), ((2, -1), ((1, 0), (1, -1))),
)


def segment_distance(points: np.ndarray, segs: np.ndarray) -> np.ndarray:
    """Distance from each point (P, 2) to the nearest segment of ``segs`` (S, 2, 2)."""
    if len(segs) == 0:
        return np.full(len(points), np.inf)
    a, ab = segs[:, 0], segs[:, 1] - segs[:, 0]
    out = np.empty(len(points))
    for s in range(0, len(points), 8192):  # chunked to bound the (P, S) temporaries
        p = points[s : s + 8192, None, :]
        t = np.clip(np.sum((p - a) * ab, -1) / np.maximum(np.sum(ab * ab, -1), 1e-12), 0.0, 1.0)
        out[s : s + 8192] = np.min(np.linalg.norm(a + t[..., None] * ab - p, axis=-1), axis=1)
    return out


class FreeSpace:
    """Occupancy grid and grid graph of a scene for an agent of radius ``agent_radius``."""

    def __init__(self, scene: Scene, agent_radius: float, cell_size: float = 0.1):
        self.scene = scene
        self.cell = cell_size
        min_x, max_x, min_z, max_z = scene.bounds
        self.origin = np.array([min_x, min_z])
        self.shape = (int(math.ceil((max_z - min_z) / cell_size)), int(math.ceil((max_x - min_x) / cell_size)))
        nz, nx = self.shape
        cx = min_x + (np.arange(nx) + 0.5) * cell_size
        cz = min_z + (np.arange(nz) + 0.5) * cell_size
        centres = np.stack(np.meshgrid(cx, cz), -1).reshape(-1, 2)  # (nz*nx, 2) as (x, z)
        inside = np.zeros(len(centres), bool)
        for r in scene.rooms:
            inside |= (centres[:, 0] > r.min_x) & (centres[:, 0] < r.max_x) & (centres[:, 1] > r.min_z) & (centres[:, 1] < r.max_z)
        free = inside.copy()
        idx = np.flatnonzero(inside)
        free[idx] = segment_distance(centres[idx], scene.wall_segments()) >= agent_radius
        for x, z, r in scene.object_circles():
            free &= np.hypot(centres[:, 0] - x, centres[:, 1] - z) >= agent_radius + r
        self.free = free.reshape(nz, nx)
        self.centres = centres.reshape(nz, nx, 2)
        self._graph = self._build_graph()

    def _build_graph(self):
        nz, nx = self.shape
        free = self.free
        node = np.full(self.shape, -1, np.int64)
        node[free] = np.arange(int(free.sum()))
        rows, cols, weights = [], [], []
        pad = 2
        fp = np.zeros((nz + 2 * pad, nx + 2 * pad), bool)
        fp[pad:-pad, pad:-pad] = free
        npad = np.full(fp.shape, -1, np.int64)
        npad[pad:-pad, pad:-pad] = node

        def shifted(arr, dz, dx):
            return arr[pad + dz : pad + dz + nz, pad + dx : pad + dx + nx]

        for (dz, dx), via in _MOVES:
            ok = free & shifted(fp, dz, dx)
            for vz, vx in via:
                ok &= shifted(fp, vz, vx)
            rows.append(node[ok])
            cols.append(shifted(npad, dz, dx)[ok])
            weights.append(np.full(int(ok.sum()), self.cell * math.hypot(dz, dx)))
        n = int(free.sum())
        return coo_matrix((np.concatenate(weights), (np.concatenate(rows), np.concatenate(cols))), shape=(n, n)).tocsr()

    def cell_of(self, x: float, z: float) -> tuple[int, int]:
        i = int((z - self.origin[1]) // self.cell)
        j = int((x - self.origin[0]) // self.cell)
        return min(max(i, 0), self.shape[0] - 1), min(max(j, 0), self.shape[1] - 1)

    def is_free(self, x: float, z: float) -> bool:
        return bool(self.free[self.cell_of(x, z)])

    def distance_field(self, goal_x: float, goal_z: float) -> DistanceField:
        """Geodesic distance from every free cell to the goal (inf where unreachable)."""
        i, j = self.cell_of(goal_x, goal_z)
        if not self.free[i, j]:
            raise ValueError(f"goal ({goal_x:.2f}, {goal_z:.2f}) of scene {self.scene.scene_id} is not in free space")
        source = int(np.count_nonzero(self.free.reshape(-1)[: i * self.shape[1] + j]))
        d = dijkstra(self._graph, directed=False, indices=source)
        dist = np.full(self.shape, np.inf)
        dist[self.free] = d + math.hypot(*(self.centres[i, j] - (goal_x, goal_z)))
        return DistanceField(self, dist)


class DistanceField:
    """Geodesic distances to one goal on the grid of ``space``; ``lookup`` is O(1)."""

    def __init__(self, space: FreeSpace, dist: np.ndarray):
        self.space = space
        self.dist = dist

    def lookup(self, x: float, z: float) -> float:
        """Distance at a continuous position: the best of the nearby cells plus the straight hop to it."""
        sp = self.space
        i, j = sp.cell_of(x, z)
        for k in (1, 2):
            sl = (slice(max(i - k, 0), i + k + 1), slice(max(j - k, 0), j + k + 1))
            d = self.dist[sl]
            if np.isfinite(d).any():
                c = sp.centres[sl]
                return float(np.min(d + np.hypot(c[..., 0] - x, c[..., 1] - z)))
        return math.inf

    def cells_within(self, lo: float, hi: float) -> np.ndarray:
        """(N, 2) centres (x, z) of the free cells whose distance is in [lo, hi]."""
        mask = (self.dist >= lo) & (self.dist <= hi)
        return self.space.centres[mask]
