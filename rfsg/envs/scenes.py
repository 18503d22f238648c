"""Procedural apartments: a scene is a pure function of (split, index).

A layout is a grid of cells whose column widths and row depths are drawn from the split's room-size
range; the rooms are a connected set of cells grown from a random cell. Neighbouring rooms share a
wall, so a doorway is a gap in that wall (no corridor rooms). The doors of the growth tree keep the
apartment connected; extra doors between other neighbours add loops. Objects are MiniWorld meshes
placed inside rooms, clear of the doorways.

Nothing here touches OpenGL: scenes, wall segments and object footprints are plain numpy, so
episodes and geodesic maps can be made without a renderer, and ``ImageNavEnv`` builds the
MiniWorld world from the same description.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from rfsg.errors import ConfigError

SPLITS = ("train", "val", "test", "test_unseen")

# Disjoint seed ranges: scene `index` of `split` uses seed SPLIT_SEED_BASE[split] + index.
SPLIT_SEED_BASE = {"train": 0, "val": 10_000_000, "test": 20_000_000, "test_unseen": 30_000_000}
SPLIT_SIZE = {"train": 5000, "val": 100, "test": 100, "test_unseen": 100}

# Indoor textures (file stems under miniworld/textures). test_unseen draws only from the held-out sets.
WALL_TEXTURES = ("brick_wall_1", "concrete_1", "concrete_2", "drywall_1", "stucco_1", "wood_planks_1", "white_1")
FLOOR_TEXTURES = ("floor_tiles_bw_1", "wood_1", "concrete_tiles_1", "concrete_3")
CEIL_TEXTURES = ("ceiling_tiles_1", "ceiling_tile_noborder_1", "white_1", "concrete_4")
HELD_OUT_WALL_TEXTURES = ("cinder_blocks_1", "marble_1", "cardboard_1", "wood_2")
HELD_OUT_FLOOR_TEXTURES = ("marble_2", "wood_planks_1", "asphalt_1")
HELD_OUT_CEIL_TEXTURES = ("drywall_1", "concrete_2")
TEXTURES = tuple(sorted(set(WALL_TEXTURES + FLOOR_TEXTURES + CEIL_TEXTURES + HELD_OUT_WALL_TEXTURES
                            + HELD_OUT_FLOOR_TEXTURES + HELD_OUT_CEIL_TEXTURES)))

# Object classes; the class id in the detections observation is the index in this tuple.
CLASSES = ("office_chair", "office_desk", "barrel", "cone", "duckie", "medkit", "potion", "keycard", "key", "ball", "box")
# rfsg/ImageNav-v1 adds framed paintings as class 11 (v0's scenes have none).
CLASSES_V1 = CLASSES + ("painting",)
PAINTING_CLASS = CLASSES_V1.index("painting")
VERSIONS = ("v0", "v1")


def classes_of(version: str) -> tuple[str, ...]:
    """The detection classes of benchmark ``version``: ids index this tuple."""
    return CLASSES_V1 if version == "v1" else CLASSES

COLORS = ("blue", "green", "grey", "purple", "red", "yellow")
# (min height, max height) in metres.
CLASS_HEIGHT = {
    "office_chair": (0.9, 1.1), "office_desk": (0.75, 0.9), "barrel": (0.8, 1.0), "cone": (0.5, 0.75),
    "duckie": (0.3, 0.5), "medkit": (0.35, 0.45), "potion": (0.3, 0.4), "keycard": (0.25, 0.35),
    "key": (0.3, 0.4), "ball": (0.4, 0.6), "box": (0.5, 0.9),
}
# MiniWorld's MeshEnt radius (half-diagonal of the mesh footprint) per metre of height; checked
# against MeshEnt in tests/envs/test_scenes.py. Box: sqrt(2) * size / 2.
RADIUS_PER_HEIGHT = {
    "office_chair": 0.42272946, "office_desk": 0.58591945, "barrel": 0.48950775, "cone": 0.44863055,
    "duckie": 0.67010335, "medkit": 0.63017025, "potion": 0.36005480, "keycard": 0.39269913,
    "key": 1.22591164, "ball": 0.70853920, "box": math.sqrt(2) / 2,
}

WALL_HEIGHT = 2.74
DOOR_HEIGHT = 2.2


@dataclass(frozen=True)
class SplitLayout:
    """Layout ranges of a split."""

    rooms: tuple[int, int]
    room_size: tuple[float, float]
    grid: tuple[int, int]
    wall: tuple[str, ...]
    floor: tuple[str, ...]
    ceil: tuple[str, ...]


_SEEN = dict(wall=WALL_TEXTURES, floor=FLOOR_TEXTURES, ceil=CEIL_TEXTURES)
LAYOUTS = {
    "train": SplitLayout(rooms=(2, 8), room_size=(3.0, 6.0), grid=(3, 3), **_SEEN),
    "val": SplitLayout(rooms=(2, 8), room_size=(3.0, 6.0), grid=(3, 3), **_SEEN),
    "test": SplitLayout(rooms=(2, 8), room_size=(3.0, 6.0), grid=(3, 3), **_SEEN),
    "test_unseen": SplitLayout(
        rooms=(6, 8), room_size=(4.5, 6.0), grid=(4, 4),
        wall=HELD_OUT_WALL_TEXTURES, floor=HELD_OUT_FLOOR_TEXTURES, ceil=HELD_OUT_CEIL_TEXTURES,
    ),
}


@dataclass(frozen=True)
class Room:
    min_x: float
    max_x: float
    min_z: float
    max_z: float
    wall_tex: str
    floor_tex: str
    ceil_tex: str


@dataclass(frozen=True)
class Door:
    """A gap in the wall shared by rooms ``a`` and ``b``: at x=``at`` spanning z in [lo, hi] (axis "x"), or at z=``at`` spanning x."""

    a: int
    b: int
    axis: str
    at: float
    lo: float
    hi: float

    @property
    def center(self) -> np.ndarray:
        mid = (self.lo + self.hi) / 2
        return np.array([self.at, mid]) if self.axis == "x" else np.array([mid, self.at])


@dataclass(frozen=True)
class SceneObject:
    kind: str
    x: float
    z: float
    dir: float
    height: float
    color: str

    @property
    def class_id(self) -> int:
        return CLASSES.index(self.kind)

    @property
    def radius(self) -> float:
        return self.height * RADIUS_PER_HEIGHT[self.kind]


@dataclass(frozen=True)
class Painting:
    """A framed picture (MiniWorld ``ImageFrame``) centred at (x, y, z) on a wall, facing ``dir`` into room ``room``."""

    texture: str
    x: float
    y: float
    z: float
    dir: float
    width: float
    height: float
    room: int

    @property
    def class_id(self) -> int:
        return PAINTING_CLASS


@dataclass(frozen=True)
class Scene:
    scene_id: str
    split: str
    index: int
    rooms: tuple[Room, ...]
    doors: tuple[Door, ...]
    objects: tuple[SceneObject, ...]
    paintings: tuple[Painting, ...] = ()

    @property
    def version(self) -> str:
        """The benchmark version: "v1" for ``v1/<split>/<index>`` scenes, else "v0"."""
        return "v1" if self.scene_id.startswith("v1/") else "v0"

    @property
    def bounds(self) -> tuple[float, float, float, float]:
        """(min_x, max_x, min_z, max_z) of the floor plan."""
        return (min(r.min_x for r in self.rooms), max(r.max_x for r in self.rooms),
                min(r.min_z for r in self.rooms), max(r.max_z for r in self.rooms))

    def wall_segments(self) -> np.ndarray:
        """Floor-level wall segments (S, 2, 2) as (x, z) end points: room outlines minus doorways.

        These are exactly the segments MiniWorld collides against (``env.wall_segs``)."""
        segs = []
        for i, r in enumerate(self.rooms):
            edges = [("x", r.max_x, r.min_z, r.max_z), ("z", r.min_z, r.min_x, r.max_x),
                     ("x", r.min_x, r.min_z, r.max_z), ("z", r.max_z, r.min_x, r.max_x)]
            for axis, at, lo, hi in edges:
                gaps = sorted((d.lo, d.hi) for d in self.doors
                              if i in (d.a, d.b) and d.axis == axis and abs(d.at - at) < 1e-9)
                start = lo
                for g_lo, g_hi in gaps + [(hi, hi)]:
                    if g_lo > start:
                        p0, p1 = ((at, start), (at, g_lo)) if axis == "x" else ((start, at), (g_lo, at))
                        segs.append((p0, p1))
                    start = g_hi
        return np.asarray(segs, dtype=np.float64).reshape(-1, 2, 2)

    def object_circles(self) -> np.ndarray:
        """(N, 3) rows (x, z, radius) of the object footprints."""
        return np.asarray([(o.x, o.z, o.radius) for o in self.objects], dtype=np.float64).reshape(-1, 3)

    def room_index(self, x: float, z: float) -> int:
        for i, r in enumerate(self.rooms):
            if r.min_x <= x <= r.max_x and r.min_z <= z <= r.max_z:
                return i
        return -1


def check_split(split: str) -> None:
    if split not in SPLITS:
        raise ConfigError(f"unknown split '{split}'. Valid splits: {', '.join(SPLITS)}")


def check_texture(name: str) -> None:
    if name not in TEXTURES:
        raise ConfigError(f"unknown texture '{name}'. Valid indoor textures: {', '.join(TEXTURES)}")


def scene_seed(split: str, index: int) -> int:
    check_split(split)
    if not 0 <= index < SPLIT_SEED_BASE["val"]:
        raise ValueError(f"scene index must be in [0, {SPLIT_SEED_BASE['val']}), got {index}")
    return SPLIT_SEED_BASE[split] + index


def num_rooms(split: str, index: int) -> int:
    """The room count of a scene, drawn first from its seed so samplers can filter scenes cheaply."""
    lo, hi = LAYOUTS[split].rooms
    return int(np.random.default_rng(scene_seed(split, index)).integers(lo, hi + 1))


def parse_scene_id(scene_id: str) -> tuple[str, int]:
    """``"test/17"`` -> ("test", 17); a v1 id ``"v1/test/17"`` gives the same (see ``scene_version``)."""
    try:
        split, index = scene_id.removeprefix("v1/").rsplit("/", 1)
        index = int(index)
    except ValueError:
        raise ValueError(f"scene id must look like '<split>/<index>' (v0) or 'v1/<split>/<index>', e.g. 'test/17'; "
                         f"got {scene_id!r}") from None
    check_split(split)
    return split, index


def scene_version(scene_id: str) -> str:
    return "v1" if scene_id.startswith("v1/") else "v0"


def get_scene(scene_id: str) -> Scene:
    return scene_of(scene_version(scene_id), *parse_scene_id(scene_id))


def scene_of(version: str, split: str, index: int) -> Scene:
    """Scene ``index`` of ``split`` in benchmark ``version`` (v0: ``make_scene``; v1: ``scenes_v1``)."""
    if version == "v1":
        from rfsg.envs.scenes_v1 import make_scene_v1

        return make_scene_v1(split, index)
    if version != "v0":
        raise ConfigError(f"unknown benchmark version '{version}'. Valid versions: {', '.join(VERSIONS)}")
    return make_scene(split, index)


@lru_cache(maxsize=64)
def make_scene(split: str, index: int) -> Scene:
    """Build scene ``index`` of ``split`` (deterministic)."""
    check_split(split)
    layout = LAYOUTS[split]
    rng = np.random.default_rng(scene_seed(split, index))
    n_rooms = int(rng.integers(layout.rooms[0], layout.rooms[1] + 1))  # first draw: see num_rooms()
    cols, rows = layout.grid
    widths = np.round(rng.uniform(*layout.room_size, size=cols), 1)
    depths = np.round(rng.uniform(*layout.room_size, size=rows), 1)
    xs = np.concatenate([[0.0], np.cumsum(widths)])
    zs = np.concatenate([[0.0], np.cumsum(depths)])

    # Grow a connected set of cells; the cell each new one grew from gets a door to it (a spanning tree).
    cells = [(int(rng.integers(cols)), int(rng.integers(rows)))]
    tree = set()
    while len(cells) < n_rooms:
        frontier = sorted({(c + dc, r + dr, (c, r)) for c, r in cells for dc, dr in ((1, 0), (-1, 0), (0, 1), (0, -1))
                           if 0 <= c + dc < cols and 0 <= r + dr < rows and (c + dc, r + dr) not in cells})
        c, r, parent = frontier[int(rng.integers(len(frontier)))]
        cells.append((c, r))
        tree.add(frozenset((parent, (c, r))))
    rooms = tuple(
        Room(float(xs[c]), float(xs[c + 1]), float(zs[r]), float(zs[r + 1]),
             wall_tex=layout.wall[int(rng.integers(len(layout.wall)))],
             floor_tex=layout.floor[int(rng.integers(len(layout.floor)))],
             ceil_tex=layout.ceil[int(rng.integers(len(layout.ceil)))])
        for c, r in cells
    )
    doors = []
    for i, (c1, r1) in enumerate(cells):
        for j, (c2, r2) in enumerate(cells):
            if j <= i or abs(c1 - c2) + abs(r1 - r2) != 1:
                continue
            in_tree = frozenset(((c1, r1), (c2, r2))) in tree
            if not in_tree and rng.random() > 0.35:  # extra doors make loops
                continue
            width = float(np.round(rng.uniform(1.0, 1.4), 2))
            if c1 != c2:  # side by side: the shared wall is at constant x
                at, lo, hi = float(xs[max(c1, c2)]), float(zs[r1]), float(zs[r1 + 1])
                axis = "x"
            else:
                at, lo, hi = float(zs[max(r1, r2)]), float(xs[c1]), float(xs[c1 + 1])
                axis = "z"
            mid = float(np.round(rng.uniform(lo + 0.4 + width / 2, hi - 0.4 - width / 2), 2))
            doors.append(Door(i, j, axis, at, mid - width / 2, mid + width / 2))
    objects = _place_objects(rng, rooms, doors)
    return Scene(f"{split}/{index}", split, index, rooms, tuple(doors), objects)


def _place_objects(rng: np.random.Generator, rooms: tuple[Room, ...], doors: list[Door]) -> tuple[SceneObject, ...]:
    area = np.array([(r.max_x - r.min_x) * (r.max_z - r.min_z) for r in rooms])
    n = int(np.clip(rng.integers(5, 26), 5, max(5, int(area.sum() / 3.0))))
    door_centers = np.array([d.center for d in doors]).reshape(-1, 2)
    placed: list[SceneObject] = []
    for _ in range(n):
        kind = CLASSES[int(rng.integers(len(CLASSES)))]
        height = float(np.round(rng.uniform(*CLASS_HEIGHT[kind]), 2))
        color = COLORS[int(rng.integers(len(COLORS)))]
        radius = height * RADIUS_PER_HEIGHT[kind]
        for _try in range(50):
            r = rooms[int(rng.choice(len(rooms), p=area / area.sum()))]
            x = float(rng.uniform(r.min_x + radius + 0.05, r.max_x - radius - 0.05))
            z = float(rng.uniform(r.min_z + radius + 0.05, r.max_z - radius - 0.05))
            p = np.array([x, z])
            # Keep a walkable apron of about a metre in front of and behind every doorway.
            if len(door_centers) and np.min(np.linalg.norm(door_centers - p, axis=1)) < radius + 1.4:
                continue
            if any(math.hypot(o.x - x, o.z - z) < o.radius + radius + 0.1 for o in placed):
                continue
            placed.append(SceneObject(kind, x, z, float(rng.uniform(-math.pi, math.pi)), height, color))
            break
    return tuple(placed)
