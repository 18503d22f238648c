"""``rfsg/ImageNav-v1`` apartments: v0's floor plans, furnished so that views hold landmarks.

Scene ``v1/<split>/<index>`` has the rooms and doorways of v0's ``<split>/<index>`` and draws the rest
from its own seed ``[scene_seed, 1]``, so v0 stays exactly as it was:

- **Looks.** Each room draws a wall, floor and ceiling texture; rooms that share a wall never share
  any of the three (a backtracking colouring of the room adjacency graph). v1 adds MiniWorld's unused
  indoor textures; test_unseen keeps held-out sets per role, as in v0.
- **Paintings.** 1-4 framed portraits (``miniworld.entity.ImageFrame``) per room, centred 1.4-1.6 m
  high, at least 0.4 m beyond each doorway edge and 0.25 m from corners; never two alike in an
  apartment, and test_unseen hangs only portraits that the other splits never use.
- **Furniture.** 3-8 objects per room in groups: a desk with its chair against a wall, barrels and
  boxes in a corner, a medkit with potions, toys, single items. Groups keep a 1.1 m apron clear in
  front of every doorway, and every gap between a group and another group or a wall it does not
  stand against is at least ``OPEN_GAP`` (one grid cell wider than the agent, with margin), so the
  0.1 m grid never closes a passage that is open in continuous space (issue 15, section 4).

Pure numpy, like ``scenes``: nothing here touches OpenGL.
"""

from __future__ import annotations

import importlib.util
import math
import struct
from dataclasses import replace
from functools import lru_cache
from pathlib import Path

import numpy as np

from rfsg.envs.scenes import (CLASS_HEIGHT, COLORS, RADIUS_PER_HEIGHT, Painting, Room, Scene, SceneObject, check_split,
                              make_scene, scene_seed)

# Textures per role. Seen sets are used by train/val/test, held-out ones by test_unseen only.
WALL_V1 = ("brick_wall_1", "concrete_1", "concrete_2", "drywall_1", "stucco_1", "wood_planks_1", "white_1",
           "airduct_grate_1", "picket_fence_1", "rock_1")
FLOOR_V1 = ("floor_tiles_bw_1", "wood_1", "concrete_tiles_1", "concrete_3", "metal_grill_1", "cardboard_2")
CEIL_V1 = ("ceiling_tiles_1", "ceiling_tile_noborder_1", "white_1", "concrete_4", "metal_grill_2")
HELD_OUT_WALL_V1 = ("cinder_blocks_1", "marble_1", "cardboard_1", "wood_2", "cardboard_3")
HELD_OUT_FLOOR_V1 = ("marble_2", "wood_planks_1", "asphalt_1", "cardboard_4", "rock_1")
HELD_OUT_CEIL_V1 = ("drywall_1", "concrete_2", "stucco_1")

OPEN_GAP = 0.6
"""Smallest gap (m) between a furniture group and anything it does not touch: 2 x agent radius + 2 cells."""
TOUCH = 0.1
"""A member closer than this to a wall stands against it (no passage there in any model)."""
DOOR_APRON = 1.1
"""Metres of floor kept clear in front of and behind each doorway (and 0.15 m beyond its edges)."""

# Furniture groups: (name, where, kinds). "wall": a row along a wall; "corner": a row out of a corner;
# "desk": desk against a wall with its chair in front.
_GROUPS = (
    ("desk", "desk", ("office_desk", "office_chair")),
    ("storage", "corner", ("barrel", "box")),
    ("medical", "wall", ("medkit", "potion")),
    ("toys", "wall", ("ball", "duckie", "cone")),
    ("single", "wall", ("cone", "barrel", "box", "key", "keycard", "duckie", "ball", "potion")),
)


def _portrait_dir() -> Path:
    spec = importlib.util.find_spec("miniworld")  # the package folder, without importing pyglet
    return Path(next(iter(spec.submodule_search_locations))) / "textures" / "portraits"


def _png_size(path: Path) -> tuple[int, int]:
    with open(path, "rb") as f:
        head = f.read(24)
    return struct.unpack(">II", head[16:24])


@lru_cache(maxsize=1)
def portraits() -> dict[str, float]:
    """Texture name (``portraits/<stem>``) -> height / width, for MiniWorld's 82 portraits."""
    return {f"portraits/{p.stem}": (lambda wh: wh[1] / wh[0])(_png_size(p))
            for p in sorted(_portrait_dir().glob("*.png"))}


def painting_pool(split: str) -> tuple[str, ...]:
    """The portraits ``split`` may hang: test_unseen gets every portrait at index 1 or 3 mod 5 (33 of 82),
    the other splits the rest (49)."""
    names = sorted(portraits())
    held = tuple(n for i, n in enumerate(names) if i % 5 in (1, 3))
    return held if split == "test_unseen" else tuple(n for n in names if n not in held)


def textures_v1(split: str) -> tuple[tuple[str, ...], tuple[str, ...], tuple[str, ...]]:
    if split == "test_unseen":
        return HELD_OUT_WALL_V1, HELD_OUT_FLOOR_V1, HELD_OUT_CEIL_V1
    return WALL_V1, FLOOR_V1, CEIL_V1


def adjacent_rooms(rooms) -> list[tuple[int, int]]:
    """Pairs (i, j), i < j, of rooms sharing a stretch of wall (with or without a doorway)."""
    out = []
    for i, a in enumerate(rooms):
        for j in range(i + 1, len(rooms)):
            b = rooms[j]
            z_overlap = min(a.max_z, b.max_z) - max(a.min_z, b.min_z)
            x_overlap = min(a.max_x, b.max_x) - max(a.min_x, b.min_x)
            touch_x = abs(a.max_x - b.min_x) < 1e-9 or abs(b.max_x - a.min_x) < 1e-9
            touch_z = abs(a.max_z - b.min_z) < 1e-9 or abs(b.max_z - a.min_z) < 1e-9
            if (touch_x and z_overlap > 1e-9) or (touch_z and x_overlap > 1e-9):
                out.append((i, j))
    return out


def _colour(rng: np.random.Generator, n: int, edges, options: tuple[str, ...]) -> list[str]:
    """A texture per room, no two adjacent rooms alike: depth-first search in random option order."""
    nbrs = {i: set() for i in range(n)}
    for i, j in edges:
        nbrs[i].add(j)
        nbrs[j].add(i)
    orders = [rng.permutation(len(options)) for _ in range(n)]
    pick: list[str | None] = [None] * n

    def fill(i: int) -> bool:
        if i == n:
            return True
        for k in orders[i]:
            if all(pick[j] != options[k] for j in nbrs[i]):
                pick[i] = options[k]
                if fill(i + 1):
                    return True
        pick[i] = None
        return False

    if not fill(0):
        raise RuntimeError(f"cannot give {n} rooms distinct neighbouring textures from {options}")
    return pick


def _sides(room: Room):
    """(axis, at, lo, hi, inward normal (x, z), facing dir) of the room's four walls."""
    return (("x", room.min_x, room.min_z, room.max_z, (1.0, 0.0), 0.0),
            ("x", room.max_x, room.min_z, room.max_z, (-1.0, 0.0), math.pi),
            ("z", room.min_z, room.min_x, room.max_x, (0.0, 1.0), -math.pi / 2),
            ("z", room.max_z, room.min_x, room.max_x, (0.0, -1.0), math.pi / 2))


def _on_side(axis: str, at: float, u: float, depth: float, normal) -> tuple[float, float]:
    """World (x, z) of the point ``u`` along a wall and ``depth`` into the room."""
    return (at + depth * normal[0], u) if axis == "x" else (u, at + depth * normal[1])


def _place_paintings(rng, rooms, doors, pool) -> tuple[Painting, ...]:
    aspect = portraits()
    order = [pool[k] for k in rng.permutation(len(pool))]
    out: list[Painting] = []
    hung: list[tuple[int, str, float, float, float]] = []  # (room, axis, at, u, width)
    for ri, room in enumerate(rooms):
        want = int(rng.integers(1, 5))
        placed = 0
        for _try in range(60):
            if placed == want:
                break
            axis, at, lo, hi, normal, facing = _sides(room)[int(rng.integers(4))]
            tex = order[len(out)]
            width = float(np.round(rng.uniform(0.6, 1.0), 2))
            width = min(width, round(1.0 / aspect[tex], 2))  # at most 1 m tall
            height = width * aspect[tex]
            u = float(rng.uniform(lo + width / 2 + 0.25, hi - width / 2 - 0.25))
            blocked = [(d.lo - 0.4, d.hi + 0.4) for d in doors
                       if ri in (d.a, d.b) and d.axis == axis and abs(d.at - at) < 1e-9]
            blocked += [(pu - pw / 2 - 0.3, pu + pw / 2 + 0.3) for pr, pa, pat, pu, pw in hung
                        if pr == ri and pa == axis and abs(pat - at) < 1e-9]
            if any(b_lo < u + width / 2 and u - width / 2 < b_hi for b_lo, b_hi in blocked):
                continue
            x, z = _on_side(axis, at, u, 0.0, normal)
            y = float(np.round(rng.uniform(1.4, 1.6), 2))
            out.append(Painting(tex, x, y, z, facing, width, height, ri))
            hung.append((ri, axis, at, u, width))
            placed += 1
    return tuple(out)


def _seg_distance(p: np.ndarray, segs: np.ndarray) -> np.ndarray:
    a, ab = segs[:, 0], segs[:, 1] - segs[:, 0]
    t = np.clip(np.sum((p - a) * ab, axis=1) / np.sum(ab * ab, axis=1), 0.0, 1.0)
    return np.linalg.norm(a + t[:, None] * ab - p, axis=1)


def _member(rng, kind: str) -> tuple[str, float, str, float]:
    height = float(np.round(rng.uniform(*CLASS_HEIGHT[kind]), 2))
    return kind, height, COLORS[int(rng.integers(len(COLORS)))], height * RADIUS_PER_HEIGHT[kind]


def _draw_group(rng, room: Room, room_left: int, single: bool = False, free: bool = False):
    """One furniture group's members [(kind, x, z, dir, height, colour, radius)] in ``room``, or None.
    ``single``: one small item against a wall; ``free``: one small item anywhere on the floor."""
    pick = len(_GROUPS) - 1 if single else int(rng.choice(len(_GROUPS), p=(0.25, 0.25, 0.15, 0.15, 0.2)))
    name, where, kinds = _GROUPS[pick]
    if single:  # filling a crowded room: small items fit where larger ones do not
        kinds = ("potion", "keycard", "duckie", "key")
    if where == "desk":
        members = [_member(rng, "office_desk")] + ([_member(rng, "office_chair")] if rng.random() < 0.85 else [])
    elif name == "single":
        members = [_member(rng, kinds[int(rng.integers(len(kinds)))])]
    else:
        k = int(rng.integers(2, 4))
        first = "medkit" if name == "medical" else kinds[int(rng.integers(len(kinds)))]
        rest = ["potion"] * (k - 1) if name == "medical" else [kinds[int(rng.integers(len(kinds)))] for _ in range(k - 1)]
        members = [_member(rng, kind) for kind in [first] + rest]
    members = members[:room_left]
    if not members:
        return None
    if free:
        kind, height, color, radius = members[0]
        x = float(rng.uniform(room.min_x + radius, room.max_x - radius))
        z = float(rng.uniform(room.min_z + radius, room.max_z - radius))
        return [(kind, x, z, float(rng.uniform(-math.pi, math.pi)), height, color, radius)]
    axis, at, lo, hi, normal, facing = _sides(room)[int(rng.integers(4))]
    out = []
    if where == "desk":
        desk = members[0]
        u = float(rng.uniform(lo + desk[3] + 0.03, hi - desk[3] - 0.03))
        x, z = _on_side(axis, at, u, desk[3] + 0.03, normal)
        out.append((desk[0], x, z, facing, desk[1], desk[2], desk[3]))
        if len(members) > 1:
            chair = members[1]
            x, z = _on_side(axis, at, u, desk[3] + 0.03 + 0.85 * (desk[3] + chair[3]), normal)
            out.append((chair[0], x, z, facing + math.pi + float(rng.uniform(-0.4, 0.4)), chair[1], chair[2], chair[3]))
        return out
    # A row along the wall, from a corner or from a random point.
    step = 1.0 if rng.random() < 0.5 else -1.0
    r0 = members[0][3]
    if where == "corner":
        u = lo + r0 + 0.03 if step > 0 else hi - r0 - 0.03
    else:
        u = float(rng.uniform(lo + r0 + 0.03, hi - r0 - 0.03))
    prev_r = None
    for kind, height, color, radius in members:
        if prev_r is not None:
            u += step * (prev_r + radius + 0.02)
        x, z = _on_side(axis, at, u, radius + 0.03, normal)
        out.append((kind, x, z, float(rng.uniform(-math.pi, math.pi)), height, color, radius))
        prev_r = radius
    return out


def _group_fits(group, room: Room, doors, segs: np.ndarray, placed: list[SceneObject]) -> bool:
    for kind, x, z, _dir, _h, _c, r in group:
        if not (room.min_x + r <= x <= room.max_x - r and room.min_z + r <= z <= room.max_z - r):
            return False
        for d in doors:  # the doorway's apron: the door span (+0.15 m) times DOOR_APRON on both sides
            along, across = (z, x) if d.axis == "x" else (x, z)
            da = max(d.lo - 0.15 - along, 0.0, along - d.hi - 0.15)
            dc = max(abs(across - d.at) - DOOR_APRON, 0.0)
            if math.hypot(da, dc) < r:
                return False
        gaps = _seg_distance(np.array([x, z]), segs) - r
        if np.any((gaps >= TOUCH) & (gaps < OPEN_GAP)):
            return False
        for o in placed:
            if math.hypot(o.x - x, o.z - z) - o.radius - r < OPEN_GAP:
                return False
    return True


def _place_furniture(rng, rooms, doors, segs) -> tuple[SceneObject, ...]:
    placed: list[SceneObject] = []
    for room in rooms:
        want = int(rng.integers(3, 9))
        mine: list[SceneObject] = []
        for attempt in range(480):  # after 80 tries, small single items until the room has 3
            if len(mine) >= want or (attempt >= 80 and len(mine) >= 3):
                break
            group = _draw_group(rng, room, want - len(mine), single=attempt >= 80, free=attempt >= 280)
            if group is None or not _group_fits(group, room, doors, segs, placed + mine):
                continue
            mine += [SceneObject(k, x, z, d, h, c) for k, x, z, d, h, c, _r in group]
        placed += mine
    return tuple(placed)


@lru_cache(maxsize=64)
def make_scene_v1(split: str, index: int) -> Scene:
    """Scene ``v1/<split>/<index>`` (deterministic): v0's floor plan, v1's looks, paintings and furniture."""
    check_split(split)
    base = make_scene(split, index)
    rng = np.random.default_rng([scene_seed(split, index), 1])
    walls, floors, ceils = textures_v1(split)
    edges = adjacent_rooms(base.rooms)
    n = len(base.rooms)
    looks = zip(_colour(rng, n, edges, walls), _colour(rng, n, edges, floors), _colour(rng, n, edges, ceils))
    rooms = tuple(replace(r, wall_tex=w, floor_tex=f, ceil_tex=c) for r, (w, f, c) in zip(base.rooms, looks))
    paintings = _place_paintings(rng, rooms, base.doors, painting_pool(split))
    bare = Scene(f"v1/{split}/{index}", split, index, rooms, base.doors, ())
    objects = _place_furniture(rng, rooms, base.doors, bare.wall_segments())
    return replace(bare, objects=objects, paintings=paintings)

