"""Free space and geodesic distances against hand computations, a naive Dijkstra and MiniWorld's collision test."""

import heapq
import math

import numpy as np
import pytest

from rfsg.envs.geodesic import _MOVES, FreeSpace
from rfsg.envs.scenes import Door, Room, Scene


def _room(x0, x1, z0, z1):
    return Room(x0, x1, z0, z1, "white_1", "wood_1", "white_1")


ONE_ROOM = Scene("hand/0", "test", 0, (_room(0, 4, 0, 4),), (), ())
# Two 4 x 4 rooms side by side; the door in the shared wall x = 4 spans z in [2.8, 3.8].
TWO_ROOMS = Scene("hand/1", "test", 1, (_room(0, 4, 0, 4), _room(4, 8, 0, 4)), (Door(0, 1, "x", 4.0, 2.8, 3.8),), ())


def test_open_room_distance_is_euclidean_within_grid_error():
    field = FreeSpace(ONE_ROOM, 0.2).distance_field(1.0, 1.0)
    for x, z in [(3.0, 3.0), (3.5, 1.0), (1.2, 3.4), (2.0, 1.5)]:
        euclid = math.hypot(x - 1.0, z - 1.0)
        # 16-neighbour paths are at most 2.7% long; snapping start and goal to cell centres adds < 1.5 cells.
        assert euclid - 0.15 <= field.lookup(x, z) <= euclid * 1.027 + 0.15
    assert field.lookup(1.0, 1.0) < 0.15


def test_path_through_a_door_goes_round_the_jamb():
    field = FreeSpace(TWO_ROOMS, 0.2).distance_field(2.0, 1.0)
    # By hand: (2, 1) -> round the jamb at (4, 2.8), clearing it by the 0.2 m radius -> (6, 1):
    # about 2 * hypot(2, 2) = 5.66 m, against 4 m straight through the wall.
    assert 5.5 <= field.lookup(6.0, 1.0) <= 5.85
    assert math.isinf(FreeSpace(Scene("hand/2", "test", 2, TWO_ROOMS.rooms, (), ()), 0.2).distance_field(2.0, 1.0).lookup(6.0, 1.0))


def _naive_dijkstra(free, sources, cell):
    dist = np.full(free.shape, np.inf)
    heap = []
    for cell_ij, d0 in sources.items():
        dist[cell_ij] = d0
        heap.append((d0, cell_ij))
    heapq.heapify(heap)
    moves = [(m, via) for m, via in _MOVES] + [((-dz, -dx), tuple((vz - dz, vx - dx) for vz, vx in via)) for (dz, dx), via in _MOVES]
    while heap:
        d, (i, j) = heapq.heappop(heap)
        if d > dist[i, j]:
            continue
        for (dz, dx), via in moves:
            cells = [(i + dz, j + dx)] + [(i + vz, j + vx) for vz, vx in via]
            if all(0 <= a < free.shape[0] and 0 <= b < free.shape[1] and free[a, b] for a, b in cells):
                nd = d + cell * math.hypot(dz, dx)
                if nd < dist[i + dz, j + dx] - 1e-12:
                    dist[i + dz, j + dx] = nd
                    heapq.heappush(heap, (nd, (i + dz, j + dx)))
    return dist


def test_scipy_field_matches_naive_dijkstra():
    space = FreeSpace(TWO_ROOMS, 0.2, cell_size=0.2)
    goal = space.centres[5, 5] + (0.03, -0.06)
    field = space.distance_field(*goal)
    # The goal enters through its 3 x 3 neighbourhood at exact Euclidean offsets.
    sources = {(i, j): math.hypot(*(space.centres[i, j] - goal)) for i in (4, 5, 6) for j in (4, 5, 6) if space.free[i, j]}
    naive = _naive_dijkstra(space.free, sources, 0.2)
    assert np.allclose(np.where(np.isfinite(naive), naive, -1), np.where(np.isfinite(field.dist), field.dist, -1))


def test_free_cells_are_exactly_where_miniworld_lets_the_agent_stand(env):
    from miniworld.miniworld import MiniWorldEnv  # its own intersect, not the env's vectorised one

    env.reset(seed=3)
    space = env._space
    rng = np.random.default_rng(0)
    idx = np.argwhere(np.ones(space.shape, bool))
    picks = idx[rng.choice(len(idx), 400, replace=False)]
    agree = 0
    for i, j in picks:
        x, z = space.centres[i, j]
        inside = env.scene.room_index(x, z) >= 0
        ok = inside and not MiniWorldEnv.intersect(env, env.agent, np.array([x, 0.0, z]), env.agent.radius)
        agree += ok == bool(space.free[i, j])
    assert agree == len(picks)


def test_blocked_goal_is_an_error():
    with pytest.raises(ValueError, match="not in free space"):
        FreeSpace(ONE_ROOM, 0.2).distance_field(0.05, 0.05)
