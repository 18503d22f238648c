"""Narrow passages: where the 0.1 m grid of ``geodesic.FreeSpace`` and continuous space disagree (issue 15, §4).

The agent (radius ``r``) fits between two obstacles when their gap is at least ``2 r``. In configuration
space each obstacle is inflated by ``r`` (objects become circles of radius ``radius + r``, walls capsules
of radius ``r``) and the passage is the *neck* between two inflated obstacles, of width
``clearance = gap - 2 r``. A grid with cells of side ``h`` can only lose a passage whose neck is
narrower than a couple of cells: free cells 4-connect across any band wider than ``h * sqrt(2)``, so
only pairs with ``clearance < NECK`` are examined. Closing needs two obstacles whose blocked cells
touch (an 8-connected chain of blocked cells between them), so checking every such pair finds every
passage the grid closes.

**Continuous-space reference.** For each neck, the straight segment through its midpoint, across the
axis of the two obstacles, is the continuous path: it is checked free against the exact inflated
circles and capsules, out to the first free grid cell centre on each side (at most ``PROBE_MAX`` m).
Its length is the true distance between those two cells up to their offset from the segment's line;
the grid distance between them must be finite and at most ``1 + max_excess`` times as long. This
costs a few Dijkstra runs per scene (one per neck), no global visibility graph.

``space`` arguments are a scene's ``geodesic.FreeSpace``; geodesic calls this module, not the other
way round, so it is not imported here.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from rfsg.envs.scenes import Scene

NECK = 0.3
"""Necks (clearance in configuration space, m) narrower than this are checked; a 0.1 m grid keeps wider ones."""
PROBE_MIN = 0.25
"""The grid cells compared lie at least this far (m) from the neck, so the grid's own snapping error stays small."""
PROBE_MAX = 0.8
"""How far (m) from a neck's midpoint, along the passage, a free grid cell is looked for on each side."""
MAX_EXCESS = 0.2
"""A grid path through a neck may be at most this much longer than the straight line (issue 15: 20%)."""


@dataclass(frozen=True)
class Neck:
    """A passage between obstacles ``a`` and ``b`` (indices into ``Obstacles``) open in continuous space."""

    a: int
    b: int
    clearance: float
    """Neck width in configuration space: the gap between the obstacles minus the agent's diameter (m)."""
    mid: tuple[float, float]
    direction: tuple[float, float]
    """Unit vector across the obstacles' axis: the way through."""
    ends: tuple[tuple[float, float], tuple[float, float]] | None
    """Free grid cell centres on either side joined to ``mid`` by free straight segments, or None (a dead end)."""
    continuous: float
    """Length (m) of the straight path end -> mid -> end (inf without ends)."""
    grid: float
    """Grid geodesic distance between the ends (inf if the grid does not connect them within twice the allowed length)."""

    @property
    def closed_on_grid(self) -> bool:
        return self.ends is not None and not self.grid <= (1 + MAX_EXCESS) * self.continuous


class Obstacles:
    """The scene's obstacles inflated by the agent radius: circles (objects) and capsules (wall segments)."""

    def __init__(self, scene: Scene, agent_radius: float):
        self.r = agent_radius
        c = scene.object_circles()
        self.circles = np.column_stack([c[:, :2], c[:, 2] + agent_radius]) if len(c) else np.zeros((0, 3))
        self.segs = scene.wall_segments()

    def __len__(self) -> int:
        return len(self.circles) + len(self.segs)

    def clearance(self, p: np.ndarray) -> np.ndarray:
        """Signed distance (..., ) of points ``p`` (..., 2) to the inflated obstacles (< 0 inside one)."""
        p = np.asarray(p, float)
        out = np.full(p.shape[:-1], np.inf)
        for x, z, rad in self.circles:
            out = np.minimum(out, np.hypot(p[..., 0] - x, p[..., 1] - z) - rad)
        for (a, b) in self.segs:
            ab = b - a
            t = np.clip(((p - a) @ ab) / float(ab @ ab), 0.0, 1.0)
            out = np.minimum(out, np.linalg.norm(a + t[..., None] * ab - p, axis=-1) - self.r)
        return out

    def segment_free(self, p: np.ndarray, q: np.ndarray, step: float = 0.005) -> bool:
        """The straight segment p -> q keeps the agent clear of every obstacle (sampled every ``step`` m;
        a neck's sides are convex, so between samples the clearance dips by less than step^2 / 8R)."""
        n = max(int(math.ceil(np.linalg.norm(q - p) / step)), 1)
        pts = p + np.linspace(0.0, 1.0, n + 1)[:, None] * (q - p)
        return bool(np.all(self.clearance(pts) >= -1e-9))

    def necks(self, limit: float = NECK) -> list[tuple[int, int, float, np.ndarray, np.ndarray]]:
        """(a, b, clearance, midpoint, unit axis from a to b) of obstacle pairs with 0 <= clearance < limit.
        Index i < len(circles) is an object, the rest wall segments (wall-wall gaps are doorways, >= 1 m)."""
        out = []
        nc = len(self.circles)
        for i in range(nc):
            ci, ri = self.circles[i, :2], self.circles[i, 2]
            for j in range(i + 1, nc):
                cj, rj = self.circles[j, :2], self.circles[j, 2]
                d = float(np.linalg.norm(cj - ci))
                gap = d - ri - rj
                if 0.0 <= gap < limit:
                    u = (cj - ci) / d
                    out.append((i, j, gap, ci + u * (ri + gap / 2), u))
            for k, (a, b) in enumerate(self.segs):
                ab = b - a
                t = float(np.clip((ci - a) @ ab / (ab @ ab), 0.0, 1.0))
                foot = a + t * ab
                d = float(np.linalg.norm(ci - foot))
                gap = d - ri - self.r
                if 0.0 <= gap < limit and d > 0:
                    u = (ci - foot) / d  # from the wall to the object
                    out.append((nc + k, i, gap, foot + u * (self.r + gap / 2), u))
        return out


def _end(space, obs: Obstacles, mid: np.ndarray, n: np.ndarray) -> np.ndarray | None:
    """The first free grid cell centre reached from ``mid`` along ``n`` by a free straight segment."""
    for t in np.arange(PROBE_MIN, PROBE_MAX + 1e-9, 0.05):
        i, j = space.cell_of(*(mid + t * n))
        if not space.free[i, j]:
            continue
        c = space.centres[i, j]
        if obs.segment_free(mid, c):
            return c
    return None


def _grid_distance(space, a, b, limit: float) -> float:
    """Grid geodesic distance between the free cell centres ``a`` and ``b`` (inf beyond ``limit``)."""
    from scipy.sparse.csgraph import dijkstra

    src, dst = int(space._node[space.cell_of(*a)]), int(space._node[space.cell_of(*b)])
    return float(dijkstra(space._graph, directed=False, indices=src, limit=limit)[dst])


def find_necks(scene: Scene, space, agent_radius: float) -> list[Neck]:
    """Every passage between two obstacles narrower than ``NECK`` in configuration space, with the grid's
    distance through it against the continuous straight line."""
    obs = Obstacles(scene, agent_radius)
    out, seen = [], set()
    for a, b, gap, mid, u in obs.necks():
        key = (round(float(mid[0]), 3), round(float(mid[1]), 3))
        if key in seen:  # a wall shared by two rooms is two segments
            continue
        seen.add(key)
        n = np.array([-u[1], u[0]])
        e1, e2 = _end(space, obs, mid, n), _end(space, obs, mid, -n)
        if e1 is None or e2 is None:
            out.append(Neck(a, b, gap, tuple(mid), tuple(n), None, math.inf, math.inf))
            continue
        cont = float(np.linalg.norm(e1 - mid) + np.linalg.norm(e2 - mid))
        grid = _grid_distance(space, e1, e2, limit=2 * (1 + MAX_EXCESS) * cont)
        out.append(Neck(a, b, gap, tuple(mid), tuple(n), (tuple(e1), tuple(e2)), cont, grid))
    return out


def closed_necks(scene: Scene, space, agent_radius: float) -> list[Neck]:
    """The passages open in continuous space that the grid closes or lengthens by more than ``MAX_EXCESS``."""
    return [k for k in find_necks(scene, space, agent_radius) if k.closed_on_grid]


def check_scene(scene: Scene, space, agent_radius: float) -> None:
    """Raise ``ValueError`` naming the first passage of ``scene`` that the grid closes (issue 15, §4)."""
    bad = closed_necks(scene, space, agent_radius)
    if bad:
        k = bad[0]
        raise ValueError(f"scene {scene.scene_id}: the {space.cell} m grid closes a passage open in continuous space "
                         f"at ({k.mid[0]:.2f}, {k.mid[1]:.2f}) (neck {100 * k.clearance:.1f} cm): grid {k.grid:.2f} m "
                         f"against {k.continuous:.2f} m straight; {len(bad)} such passage(s)")


def add_portals(space, agent_radius: float) -> list[Neck]:
    """Make ``space`` keep every passage open in continuous space (the grid made conservative the other way).

    For each neck the grid closes (``closed_necks``), its two end cells are joined by one graph edge as
    long as the straight path end -> midpoint -> end, which is free in continuous space. Free cells do
    not change; a distance never drops below a real path's length. Returns the necks bridged."""
    from scipy.sparse import coo_matrix

    bad = closed_necks(space.scene, space, agent_radius)
    if bad:
        n = space._graph.shape[0]
        edges: dict[tuple[int, int], float] = {}
        for k in bad:
            u, v = sorted(int(space._node[space.cell_of(*e)]) for e in k.ends)
            edges[u, v] = min(edges.get((u, v), math.inf), k.continuous)
        (rows, cols), weights = zip(*edges), list(edges.values())
        extra = coo_matrix((weights, (rows, cols)), shape=(n, n)).tocsr()
        space._graph = (space._graph + extra).tocsr()
        space.portals = tuple(bad)
    return bad
