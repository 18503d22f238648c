"""Geodesic distance on an occupancy grid of the agent's configuration space.

A grid cell is free when its centre is inside a room, at least the agent radius from every wall
segment and at least ``agent_radius + object_radius`` from every object centre: exactly the test
MiniWorld's ``intersect()`` applies to the agent, so free cells are the positions the agent can occupy.

Distances come from one Dijkstra run per goal (``scipy.sparse.csgraph``) on a 16-neighbour grid graph
(the 8 king moves plus the 8 knight moves, which bounds the error against the true Euclidean
shortest path to about 2.7% instead of 8% for 8 neighbours). Moves never cut a blocked corner.
Each step then looks its distance up in O(1).

A 0.1 m grid closes passages whose neck (gap minus the agent's diameter) is narrower than about a
cell, though the agent fits through them (issue 15, section 4; ``rfsg.envs.passages``). With
``open_necks`` (the default) each such passage gets one graph edge between free cells on its two sides,
as long as the straight path through it, so the grid never closes a passage open in continuous space.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra

from rfsg.envs.passages import add_portals
from rfsg.envs.scenes import Scene

# (dz, dx) moves of half the neighbourhood (the graph is undirected) and the cells each must keep free.
_MOVES = (
    ((0, 1), ()), ((1, 0), ()),
    ((1, 1), ((0, 1), (1, 0))), ((1, -1), ((0, -1), (1, 0))),
    ((1, 2), ((0, 1), (1, 1))), ((2, 1), ((1, 0), (1, 1))),
    ((1, -2), ((0, -1), (1, -1))), ((2, -1), ((1, 0), (1, -1))),
)


def _segment_distance(p: np.ndarray, a: np.ndarray, ab: np.ndarray) -> np.ndarray:
    """Distance from points ``p`` (..., 2) to the segment from ``a`` to ``a + ab``."""
    t = np.clip(((p - a) @ ab) / max(float(ab @ ab), 1e-12), 0.0, 1.0)
    return np.linalg.norm(a + t[..., None] * ab - p, axis=-1)


class FreeSpace:
    """Occupancy grid and grid graph of a scene for an agent of radius ``agent_radius``."""

    def __init__(self, scene: Scene, agent_radius: float, cell_size: float = 0.1, open_necks: bool = True):
        self.scene = scene
        self.cell = cell_size
        min_x, max_x, min_z, max_z = scene.bounds
        self.origin = np.array([min_x, min_z])
        self.shape = (int(math.ceil((max_z - min_z) / cell_size)), int(math.ceil((max_x - min_x) / cell_size)))
        nz, nx = self.shape
        cx = min_x + (np.arange(nx) + 0.5) * cell_size
        cz = min_z + (np.arange(nz) + 0.5) * cell_size
        self.centres = np.stack(np.meshgrid(cx, cz), -1)  # (nz, nx, 2) as (x, z)
        free = np.zeros(self.shape, bool)
        for r in scene.rooms:
            free[np.ix_((cz > r.min_z) & (cz < r.max_z), (cx > r.min_x) & (cx < r.max_x))] = True
        # Only cells in a box around each obstacle can be within reach of it, so test just those.
        for (x0, z0), (x1, z1) in scene.wall_segments():
            self._block(free, min(x0, x1), max(x0, x1), min(z0, z1), max(z0, z1), agent_radius,
                        lambda p, a=np.array([x0, z0]), ab=np.array([x1 - x0, z1 - z0]): _segment_distance(p, a, ab))
        for x, z, r in scene.object_circles():
            self._block(free, x, x, z, z, agent_radius + r, lambda p, c=np.array([x, z]): np.linalg.norm(p - c, axis=-1))
        self.free = free
        self._graph = self._build_graph()
        self.portals: tuple = ()
        """The necks bridged by an extra edge (``passages.Neck``); empty without ``open_necks``."""
        if open_necks:
            add_portals(self, agent_radius)

    def _block(self, free, x0, x1, z0, z1, reach, distance) -> None:
        """Mark cells closer than ``reach`` to an obstacle inside the box [x0, x1] x [z0, z1] as blocked."""
        j0, j1 = np.searchsorted(self.centres[0, :, 0], [x0 - reach, x1 + reach])
        i0, i1 = np.searchsorted(self.centres[:, 0, 1], [z0 - reach, z1 + reach])
        if i1 > i0 and j1 > j0:
            free[i0:i1, j0:j1] &= distance(self.centres[i0:i1, j0:j1]) >= reach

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
        n = int(free.sum()) + 1  # the last node is the goal, linked to the cells around it per query
        self._node = node
        return coo_matrix((np.concatenate(weights), (np.concatenate(rows), np.concatenate(cols))), shape=(n, n)).tocsr()

    def cell_of(self, x: float, z: float) -> tuple[int, int]:
        i = int((z - self.origin[1]) // self.cell)
        j = int((x - self.origin[0]) // self.cell)
        return min(max(i, 0), self.shape[0] - 1), min(max(j, 0), self.shape[1] - 1)

    def is_free(self, x: float, z: float) -> bool:
        return bool(self.free[self.cell_of(x, z)])

    def distance_field(self, goal_x: float, goal_z: float) -> DistanceField:
        """Geodesic distance from every free cell to the goal (inf where unreachable).

        The goal is a node of its own, joined to the free cells of its 3 x 3 neighbourhood by their
        exact Euclidean distances (no wall can pass between free cells that close), so distances
        do not inherit the snapping of the goal to a cell centre."""
        i, j = self.cell_of(goal_x, goal_z)
        if not self.free[i, j]:
            raise ValueError(f"goal ({goal_x:.2f}, {goal_z:.2f}) of scene {self.scene.scene_id} is not in free space")
        sl = (slice(max(i - 1, 0), i + 2), slice(max(j - 1, 0), j + 2))
        near = self._node[sl]
        ok = near >= 0
        offsets = np.hypot(self.centres[sl][..., 0] - goal_x, self.centres[sl][..., 1] - goal_z)[ok]
        if self.portals:  # a goal on a cell centre keeps its 0 m link (sparse sums drop zeros), so it reaches a bridge
            offsets = np.maximum(offsets, 1e-12)
        n = self._graph.shape[0]
        link = coo_matrix((offsets, (np.full(len(offsets), n - 1), near[ok])), shape=(n, n)).tocsr()
        d = dijkstra(self._graph + link, directed=False, indices=n - 1)
        dist = np.full(self.shape, np.inf)
        dist[self.free] = d[:-1]
        return DistanceField(self, dist, (goal_x, goal_z))


class DistanceField:
    """Geodesic distances to one goal on the grid of ``space``; ``lookup`` is O(1)."""

    def __init__(self, space: FreeSpace, dist: np.ndarray, goal: tuple[float, float]):
        self.space = space
        self.dist = dist
        self.goal = goal

    def lookup(self, x: float, z: float) -> float:
        """Distance at a continuous position: bilinear between the four surrounding cell centres when
        all are reachable, else the best nearby cell plus the straight hop to it (next to obstacles)."""
        sp = self.space
        straight = math.hypot(x - self.goal[0], z - self.goal[1])
        if straight <= sp.cell:  # within a cell of the goal the straight line is free (see distance_field)
            return straight
        fz = (z - sp.origin[1]) / sp.cell - 0.5
        fx = (x - sp.origin[0]) / sp.cell - 0.5
        i0, j0 = int(math.floor(fz)), int(math.floor(fx))
        if 0 <= i0 < sp.shape[0] - 1 and 0 <= j0 < sp.shape[1] - 1:
            q = self.dist[i0 : i0 + 2, j0 : j0 + 2]
            if np.isfinite(q).all():
                tz, tx = fz - i0, fx - j0
                return float((q[0, 0] * (1 - tx) + q[0, 1] * tx) * (1 - tz) + (q[1, 0] * (1 - tx) + q[1, 1] * tx) * tz)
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
