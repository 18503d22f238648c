"""ImageNav episodes: the dataclass, Habitat-style JSON.gz files, and deterministic generation.

Poses follow Habitat: ``start_position``/``goals[i].position`` are ``[x, y, z]`` with y up (the floor
is y = 0), rotations are ``[x, y, z, w]`` quaternions about y, and yaw 0 looks down -z. MiniWorld's
heading ``dir`` (0 looks down +x) is ``yaw + pi/2``.

The files are plain PointNav-v1, so habitat-lab's own ``PointNavDatasetV1`` loads them unchanged. The
heading the goal image was taken with is ``info["goal_rotation"]``: habitat's ``NavigationGoal``
rejects any goal key beside ``position`` and ``radius``, while ``info`` is free. Files written before
that kept it in ``goals[0]["rotation"]``; :meth:`Episode.from_dict` still reads them.

Difficulty bins by start-to-goal geodesic distance (the bins of Mezghani et al.'s Gibson ImageNav
episodes): easy [1.5, 3) m, medium [3, 5) m, hard [5, 10] m.
"""

from __future__ import annotations

import gzip
import json
import math
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from rfsg.envs.geodesic import DistanceField, FreeSpace
from rfsg.envs.passages import closed_necks
from rfsg.envs.scenes import SPLIT_SIZE, SPLITS, Scene, check_split, num_rooms, scene_of

DIFFICULTIES = {"easy": (1.5, 3.0), "medium": (3.0, 5.0), "hard": (5.0, 10.0)}
EPISODE_KEYS = ("episode_id", "scene_id", "start_position", "start_rotation", "goals", "info")
GOAL_ROTATION = "goal_rotation"
"""The ``info`` key of the goal image's rotation quaternion [x, y, z, w]."""


def yaw_quaternion(direction: float) -> list[float]:
    """MiniWorld heading -> Habitat rotation quaternion [x, y, z, w]."""
    yaw = direction - math.pi / 2
    return [0.0, math.sin(yaw / 2), 0.0, math.cos(yaw / 2)]


def quaternion_heading(q) -> float:
    """Habitat rotation quaternion [x, y, z, w] about y -> MiniWorld heading in (-pi, pi]."""
    yaw = 2 * math.atan2(q[1], q[3])
    return (yaw + math.pi / 2 + math.pi) % (2 * math.pi) - math.pi


def difficulty_of(distance: float) -> str:
    for name, (lo, hi) in DIFFICULTIES.items():
        if lo <= distance < hi or (name == "hard" and distance == hi):
            return name
    return "none"


@dataclass
class Episode:
    episode_id: str
    scene_id: str
    start_position: list[float]
    start_rotation: list[float]
    goals: list[dict] = field(default_factory=list)
    """``[{"position": [x, y, z]}]``, habitat's NavigationGoal; the first goal is the one imaged."""
    info: dict = field(default_factory=dict)
    """``{"geodesic_distance": float, "difficulty": "easy" | "medium" | "hard" | "none",
    "goal_rotation": [x, y, z, w]}``; ``geodesic_distance`` may be absent (the env computes it)."""

    @property
    def start_xz(self) -> tuple[float, float]:
        return float(self.start_position[0]), float(self.start_position[2])

    @property
    def start_dir(self) -> float:
        return quaternion_heading(self.start_rotation)

    @property
    def goal_xz(self) -> tuple[float, float]:
        p = self.goals[0]["position"]
        return float(p[0]), float(p[2])

    @property
    def goal_dir(self) -> float:
        return quaternion_heading(self.info[GOAL_ROTATION])

    @classmethod
    def from_dict(cls, d: dict) -> Episode:
        """One episode of a file, in the current layout or the old one (``goals[0]["rotation"]``)."""
        missing = [k for k in EPISODE_KEYS if k not in d]
        if missing:
            raise ValueError(f"episode {d.get('episode_id', '?')} lacks keys {missing}; an episode needs {list(EPISODE_KEYS)}")
        goals = d["goals"]
        if not isinstance(goals, list) or not goals or not all(isinstance(g, dict) and "position" in g for g in goals):
            raise ValueError(f"episode {d['episode_id']}: goals must be a non-empty list of {{position}}")
        info = dict(d["info"] or {})
        if "rotation" in goals[0]:  # the old layout: move the heading to where habitat tolerates it
            info.setdefault(GOAL_ROTATION, goals[0]["rotation"])
            goals = [{k: v for k, v in g.items() if k != "rotation"} for g in goals]
        if GOAL_ROTATION not in info:
            raise ValueError(f"episode {d['episode_id']}: info has no '{GOAL_ROTATION}' (the goal image's rotation "
                             "[x, y, z, w]); an official Habitat file is read by rfsg.envs.habitat.datasets")
        rotation = info[GOAL_ROTATION]
        if not isinstance(rotation, (list, tuple)) or len(rotation) != 4:
            raise ValueError(f"episode {d['episode_id']}: info.{GOAL_ROTATION} must be a quaternion [x, y, z, w], "
                             f"got {rotation!r}")
        return cls(d["episode_id"], d["scene_id"], d["start_position"], d["start_rotation"], goals, info)


def save_episodes(episodes: list[Episode], path: str | Path) -> None:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    data = json.dumps({"episodes": [asdict(e) for e in episodes]}, separators=(",", ":"))
    # No name and mtime=0 in the gzip header keep the file byte-identical across regenerations.
    with open(path, "wb") as f, gzip.GzipFile(filename="", fileobj=f, mode="wb", mtime=0) as gz:
        gz.write(data.encode())


def load_episodes(path: str | Path) -> list[Episode]:
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"episode file not found: {path} (shipped sets: {', '.join(shipped_episode_sets())})")
    with gzip.open(path, "rt") as f:
        data = json.load(f)
    return [Episode.from_dict(d) for d in data["episodes"]]


EPISODE_DIR = Path(__file__).resolve().parent.parent / "data" / "episodes"


def shipped_episode_sets() -> list[str]:
    """Names like ``test_easy`` (v0) and ``v1/test_easy`` (v1) of the episode files shipped in rfsg/data/episodes."""
    return sorted(p.relative_to(EPISODE_DIR).as_posix()[: -len(".json.gz")] for p in EPISODE_DIR.rglob("*.json.gz"))


def shipped_set_name(version: str, split: str, difficulty: str) -> str:
    """``test_easy`` for v0, ``v1/test_easy`` for v1."""
    return f"{split}_{difficulty}" if version == "v0" else f"{version}/{split}_{difficulty}"


def episode_set_path(name: str) -> Path:
    """Path of a shipped set (``"test_hard"``), or ``name`` itself if it is a file."""
    if Path(name).is_file():
        return Path(name)
    path = EPISODE_DIR / f"{name}.json.gz"
    if not path.is_file():
        raise FileNotFoundError(f"no episode set '{name}'. Shipped sets: {', '.join(shipped_episode_sets())}")
    return path


def view_depths(scene: Scene, x: float, z: float, direction: float, hfov_deg: float, n_rays: int = 9) -> np.ndarray:
    """Free distance (m) along ``n_rays`` floor-plane rays across the field of view, to walls and objects."""
    half = math.radians(hfov_deg) / 2
    angles = direction + np.linspace(-half, half, n_rays)
    d = np.stack([np.cos(angles), -np.sin(angles)], -1)  # MiniWorld dir_vec in (x, z)
    o = np.array([x, z])
    depth = np.full(n_rays, 50.0)
    segs = scene.wall_segments()
    if len(segs):
        a, e = segs[:, 0], segs[:, 1] - segs[:, 0]
        denom = d[:, None, 0] * e[None, :, 1] - d[:, None, 1] * e[None, :, 0]
        w = a[None] - o
        with np.errstate(divide="ignore", invalid="ignore"):
            t = (w[..., 0] * e[None, :, 1] - w[..., 1] * e[None, :, 0]) / denom
            u = (w[..., 0] * d[:, None, 1] - w[..., 1] * d[:, None, 0]) / denom
        hit = (np.abs(denom) > 1e-12) & (t > 0) & (u >= 0) & (u <= 1)
        depth = np.minimum(depth, np.where(hit, t, np.inf).min(axis=1))
    for cx, cz, r in scene.object_circles():
        oc = o - (cx, cz)
        b = d @ oc
        disc = b * b - (oc @ oc - r * r)
        t = -b - np.sqrt(np.maximum(disc, 0))
        depth = np.where((disc > 0) & (t > 0), np.minimum(depth, t), depth)
    return depth


def sample_episode(scene: Scene, space: FreeSpace, rng: np.random.Generator, episode_id: str, *,
                   min_distance: float, max_distance: float, hfov: float, min_view_depth: float,
                   tries: int = 30, goal_ok=None) -> tuple[Episode, DistanceField] | None:
    """Draw a goal pose that looks into the room and a start reachable from it within the distance range.

    ``goal_ok(x, z, heading) -> bool`` (v1's informative-goal rule) must also accept the goal heading;
    the headings that see far enough are tried in random order, and a cell with none is redrawn."""
    free = space.centres[space.free]
    for _ in range(tries):
        gx, gz = free[int(rng.integers(len(free)))]
        base = rng.uniform(-math.pi, math.pi)
        headings = [base + k * math.pi / 6 for k in range(12)]
        ok = [h for h in headings if np.median(view_depths(scene, gx, gz, h, hfov)) >= min_view_depth]
        if not ok:
            continue
        if goal_ok is None:
            goal_dir = ok[int(rng.integers(len(ok)))]
        else:
            goal_dir = next((ok[k] for k in rng.permutation(len(ok)) if goal_ok(gx, gz, ok[k])), None)
            if goal_dir is None:
                continue
        field_ = space.distance_field(gx, gz)
        starts = field_.cells_within(min_distance, max_distance)
        if len(starts) == 0:
            continue
        sx, sz = starts[int(rng.integers(len(starts)))]
        start_dir = float(rng.uniform(-math.pi, math.pi))
        geo = field_.lookup(sx, sz)
        ep = Episode(
            episode_id=episode_id,
            scene_id=scene.scene_id,
            start_position=[round(float(sx), 4), 0.0, round(float(sz), 4)],
            start_rotation=yaw_quaternion(start_dir),
            goals=[{"position": [round(float(gx), 4), 0.0, round(float(gz), 4)]}],
            info={"geodesic_distance": round(geo, 4), "difficulty": difficulty_of(geo),
                  GOAL_ROTATION: yaw_quaternion(goal_dir)},
        )
        return ep, field_
    return None


def scene_indices(split: str, num_scenes: int, min_rooms: int, max_rooms: int) -> list[int]:
    """The scenes of ``split`` a sampler may use: the first ``num_scenes`` (0: all) with an allowed room count."""
    check_split(split)
    n = SPLIT_SIZE[split] if num_scenes <= 0 else num_scenes
    out = [i for i in range(n) if min_rooms <= num_rooms(split, i) <= max_rooms]
    if not out:
        from rfsg.config import ConfigError

        raise ConfigError(f"no scene of split '{split}' among the first {n} has {min_rooms}-{max_rooms} rooms")
    return out


def generate_episodes(split: str, seed: int, count: int, difficulty: str | None = None, *, agent_radius: float = 0.2,
                      hfov: float = 90.0, min_view_depth: float = 1.5, cell_size: float = 0.1,
                      min_rooms: int = 2, max_rooms: int = 8, version: str = "v1",
                      goal_ok_for=None, open_necks: bool = True) -> list[Episode]:
    """``count`` episodes of ``split`` (one difficulty bin, or 1.5-10 m), a pure function of the arguments.

    Episodes are ordered by scene so that playing them in order rebuilds each scene once. ``version``
    v1 draws v1 scenes (ids ``v1_<split>_...``); ``goal_ok_for(scene)`` returns that scene's goal
    rule for ``sample_episode`` (``ImageNavEnv.goal_checker`` renders it).

    A scene whose grid closes a passage open in continuous space, or lengthens the way through it by
    more than 20%, is rejected (``passages.closed_necks``) and another drawn. ``open_necks=False``
    samples on the grid without bridged passages and checks nothing: the grid v0's shipped sets were
    drawn on (issue 15, section 4; docs/envs.md)."""
    check_split(split)
    if difficulty is not None and difficulty not in DIFFICULTIES:
        raise ValueError(f"unknown difficulty '{difficulty}'. Valid: {', '.join(DIFFICULTIES)}")
    lo, hi = DIFFICULTIES[difficulty] if difficulty else (DIFFICULTIES["easy"][0], DIFFICULTIES["hard"][1])
    rng = np.random.default_rng([seed, SPLITS.index(split), list(DIFFICULTIES).index(difficulty) if difficulty else 9])
    pool = scene_indices(split, 0, min_rooms, max_rooms)
    picks = sorted(int(pool[i]) for i in rng.integers(len(pool), size=count))
    episodes: list[Episode] = []
    cache: tuple[int, Scene, FreeSpace] | None = None
    rejected: set[int] = set()
    for k, index in enumerate(picks):
        while True:
            if index in rejected:
                index = int(pool[int(rng.integers(len(pool)))])
                continue
            if cache is None or cache[0] != index:
                scene = scene_of(version, split, index)
                space = FreeSpace(scene, agent_radius, cell_size, open_necks)
                if open_necks and closed_necks(scene, space, agent_radius):
                    rejected.add(index)
                    continue
                cache = (index, scene, space)
            prefix = "v1_" if version == "v1" else ""
            got = sample_episode(cache[1], cache[2], rng, f"{prefix}{split}_{difficulty or 'all'}_{k:04d}",
                                 min_distance=lo, max_distance=hi, hfov=hfov, min_view_depth=min_view_depth,
                                 goal_ok=goal_ok_for(cache[1]) if goal_ok_for else None)
            if got is not None:
                episodes.append(got[0])
                break
            index = int(pool[int(rng.integers(len(pool)))])  # this scene has no such pair; try another
    return episodes
