"""The searching expert's memory (``env.expert=search``, issue 22 item 3): what the agent has seen.

The shortest-path expert turns towards goals the agent has never seen, which no student can infer
from its frames. The searching expert knows the map but acts only on what the agent has seen so far:

- until the goal position has been in view (field of view and a clear line of sight,
  ``rfsg.envs.visibility``), it explores: on entering a room it has not scanned it turns a full
  circle (every heading the turn step reaches), then walks to the nearest *frontier*, a seen free
  cell next to an unseen free one, by the shortest path;
- once the goal has been seen it follows the shortest path, aligns and STOPs as the plain expert.

"Seen" is exact 2-D visibility of the free-space grid cells against the walls within
``SEEN_RANGE`` metres (objects do not occlude). The memory is the agent's, not the expert's: under
DAgger the policy drives and the expert's labels follow from where the policy has looked.
"""

from __future__ import annotations

import math

import numpy as np

from rfsg.envs.visibility import in_field_of_view, line_of_sight

SEEN_RANGE = 6.0
"""Metres: grid cells farther from the camera than this do not count as seen."""
TARGET_REACHED = 0.3
"""Metres: a frontier target this close is replaced by the next one."""


class SearchMemory:
    """Seen grid cells, rooms scanned, and the current frontier target of one episode."""

    def __init__(self, space, walls: np.ndarray, hfov: float, turn_angle: float):
        """``walls``: the scene's (S, 2, 2) wall segments (``Scene.wall_segments``)."""
        self.space = space
        self.hfov = hfov
        self.bins = int(round(360 / turn_angle))
        self.turn = math.radians(turn_angle)
        self.walls = walls
        self.rooms = space.scene.rooms
        self.seen = np.zeros(space.shape, bool)
        self.goal_seen = False
        self.faced: dict[int, set[int]] = {}
        self.target: tuple[int, int] | None = None
        self.target_field = None

    def room_of(self, x: float, z: float) -> int | None:
        """Index of the room whose interior holds (x, z); None in a doorway."""
        for i, r in enumerate(self.rooms):
            if r.min_x < x < r.max_x and r.min_z < z < r.max_z:
                return i
        return None

    def observe(self, x: float, z: float, direction: float, goal_visible: bool) -> None:
        """Add what the camera sees from this pose."""
        self.goal_seen |= goal_visible
        room = self.room_of(x, z)
        if room is not None:
            self.faced.setdefault(room, set()).add(int(round(direction / self.turn)) % self.bins)
        todo = self.space.free & ~self.seen
        cand = self.space.centres[todo]
        if not len(cand):
            return
        near = np.hypot(cand[:, 0] - x, cand[:, 1] - z) <= SEEN_RANGE
        near &= in_field_of_view((x, z), direction, cand, self.hfov)
        idx = np.flatnonzero(near)
        if len(idx):
            near[idx] = line_of_sight(self.walls, (x, z), cand[idx])
        rows, cols = np.nonzero(todo)
        self.seen[rows[near], cols[near]] = True

    def needs_scan(self, x: float, z: float) -> bool:
        """The agent stands in a room it has not yet faced every heading in."""
        room = self.room_of(x, z)
        return room is not None and len(self.faced.get(room, ())) < self.bins

    def frontier(self) -> np.ndarray:
        """(nz, nx) bool: seen free cells with an unseen free 4-neighbour."""
        unseen = self.space.free & ~self.seen
        edge = np.zeros_like(unseen)
        edge[1:] |= unseen[:-1]
        edge[:-1] |= unseen[1:]
        edge[:, 1:] |= unseen[:, :-1]
        edge[:, :-1] |= unseen[:, 1:]
        return self.seen & self.space.free & edge

    def _free_point(self, x: float, z: float) -> tuple[float, float]:
        """(x, z), or the nearest free cell centre where the conservative grid blocks the agent's cell."""
        if self.space.is_free(x, z):
            return x, z
        c = self.space.centres[self.space.free]
        return tuple(c[int(np.argmin(np.hypot(c[:, 0] - x, c[:, 1] - z)))])

    def target_field_for(self, x: float, z: float):
        """The distance field to the current frontier target, choosing the nearest one (geodesic,
        from the agent) when there is none, it stopped being a frontier, or the agent reached it;
        None when no reachable frontier is left."""
        frontier = self.frontier()
        if self.target is not None:
            tx, tz = self.space.centres[self.target]
            if not frontier[self.target] or math.hypot(tx - x, tz - z) < TARGET_REACHED:
                self.target = None
        if self.target is None:
            from_agent = self.space.distance_field(*self._free_point(x, z)).dist
            d = np.where(frontier, from_agent, np.inf)
            d[np.hypot(self.space.centres[..., 0] - x, self.space.centres[..., 1] - z) < TARGET_REACHED] = np.inf
            if not np.isfinite(d).any():
                return None
            self.target = tuple(int(v) for v in np.unravel_index(int(np.argmin(d)), d.shape))
            self.target_field = self.space.distance_field(*self.space.centres[self.target])
        return self.target_field
