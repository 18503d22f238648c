"""Readers for Habitat's episode datasets: PointNav-v1 (Gibson ImageNav) and ImageNav-v1 (HM3D).

Both are gzipped JSON ``{"episodes": [...]}``. A split either holds all its episodes in
``{split}/{split}.json.gz`` (the Mezghani Gibson test split, ``val/val.json.gz``) or, when a
``content/`` folder sits beside that file, one ``content/{scene}.json.gz`` per scene (the ZER training
split and the HM3D ``val_easy/medium/hard`` splits); then habitat reads only the per-scene files and
the top file only has to exist. These readers follow habitat-lab's ``PointNavDatasetV1`` rules
exactly, so a file they accept is a file habitat accepts, but they need neither habitat nor its
simulator: ``rfsg episodes inspect`` works on a laptop that only has the JSON files.

ImageNav-v1 is FGPrompt's/RFSG's registration (``R:src/dataset.py``): PointNav-v1 whose goals also
carry ``views``. habitat's PointNav-v1 loader crashes on such a goal with an attrs ``TypeError``; here
it is an error that names the fix.
"""

from __future__ import annotations

import gzip
import json
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Iterable, Literal

DatasetType = Literal["PointNav-v1", "ImageNav-v1"]
DATASET_TYPES = ("PointNav-v1", "ImageNav-v1")
ALL_SCENES = "*"
DEFAULT_SCENE_PATH_PREFIX = "data/scene_datasets/"
CONTENT_DIR = "content"
CONTENT_EXT = ".json.gz"

# Fields of habitat's NavigationEpisode / NavigationGoal(V2); habitat builds them with attrs(**kw), so
# any other key is a TypeError there and an error here.
EPISODE_FIELDS = {
    "episode_id", "scene_id", "scene_dataset_config", "additional_obj_config_paths", "start_position",
    "start_rotation", "info", "goals", "start_room", "shortest_paths",
}
REQUIRED_EPISODE_FIELDS = ("episode_id", "scene_id", "start_position", "start_rotation", "goals")
GOAL_FIELDS = {"PointNav-v1": {"position", "radius"}, "ImageNav-v1": {"position", "radius", "views"}}


class HabitatDatasetError(ValueError):
    """An episode file does not follow the PointNav-v1 / ImageNav-v1 schema."""


@dataclass(frozen=True)
class HabitatGoal:
    position: tuple[float, float, float]
    radius: float | None = None
    """Success radius stored with the goal (habitat's Success measure ignores it; it uses success_distance)."""
    views: Any = None
    """ImageNav-v1 only: the goal views as stored (habitat's and RFSG's goal sensors ignore them)."""


@dataclass
class HabitatEpisode:
    episode_id: str
    """Always a string, as habitat stores it (integer ids in a file are converted)."""
    scene_id: str
    """Scene path, with ``data/scene_datasets/`` replaced by ``scenes_dir`` when one was given."""
    start_position: tuple[float, float, float]
    start_rotation: tuple[float, float, float, float]
    """Quaternion (x, y, z, w), habitat's order."""
    goals: list[HabitatGoal]
    info: dict = field(default_factory=dict)
    shortest_paths: list | None = None
    scene_dataset_config: str = "default"
    content_scene: str | None = None
    """Name of the content/{scene}.json.gz file it was read from (habitat's content_scenes name), if any."""

    @property
    def scene(self) -> str:
        """Scene name as habitat's content_scenes use it (``Dataset.scene_from_scene_path``)."""
        return scene_from_scene_path(self.scene_id)

    @property
    def geodesic_distance(self) -> float | None:
        value = self.info.get("geodesic_distance")
        return None if value is None else float(value)

    @property
    def difficulty(self) -> str | None:
        value = self.info.get("difficulty")
        return None if value is None else str(value)


@dataclass
class HabitatDataset:
    dataset_type: DatasetType
    path: Path
    episodes: list[HabitatEpisode]
    scene_files: list[Path]
    """The files read: the content/ files of the selected scenes, or the single split file."""

    @property
    def scenes(self) -> list[str]:
        return sorted({e.scene for e in self.episodes})


def scene_from_scene_path(scene_path: str) -> str:
    return os.path.splitext(os.path.basename(scene_path))[0]


def content_dir(path: str | Path) -> Path:
    return Path(path).parent / CONTENT_DIR


def has_content_dir(path: str | Path) -> bool:
    return content_dir(path).is_dir()


def content_scenes_in(path: str | Path) -> list[str]:
    """Scenes that have a per-scene file under ``content/`` (sorted, as habitat lists them)."""
    folder = content_dir(path)
    return sorted(f.name[: -len(CONTENT_EXT)] for f in folder.iterdir() if f.name.endswith(CONTENT_EXT))


def read_json_gz(path: str | Path) -> Any:
    path = Path(path)
    try:
        with gzip.open(path, "rt", encoding="utf-8") as f:
            return json.load(f)
    except (OSError, EOFError) as e:
        raise HabitatDatasetError(f"{path}: not a readable gzip file ({e})") from e
    except json.JSONDecodeError as e:
        raise HabitatDatasetError(f"{path}: not valid JSON ({e})") from e


def is_habitat_episode_file(path: str | Path) -> bool:
    """True for a ``.json.gz`` whose top level is ``{"episodes": [...]}`` or that has a content/ folder."""
    path = Path(path)
    if not path.name.endswith(".json.gz") or not path.is_file():
        return False
    if has_content_dir(path):
        return True
    try:
        data = read_json_gz(path)
    except HabitatDatasetError:
        return False
    return isinstance(data, dict) and isinstance(data.get("episodes"), list)


def _vector(value: Any, n: int, where: str) -> tuple[float, ...]:
    if not isinstance(value, (list, tuple)) or len(value) != n:
        raise HabitatDatasetError(f"{where} must be a list of {n} numbers, got {value!r}")
    try:
        return tuple(float(v) for v in value)
    except (TypeError, ValueError):
        raise HabitatDatasetError(f"{where} must be a list of {n} numbers, got {value!r}") from None


def _parse_goal(raw: Any, dataset_type: DatasetType, where: str) -> HabitatGoal:
    if not isinstance(raw, dict):
        raise HabitatDatasetError(f"{where} must be an object with 'position', got {raw!r}")
    unknown = set(raw) - GOAL_FIELDS[dataset_type]
    if unknown == {"views"}:
        raise HabitatDatasetError(
            f"{where} has 'views', so this is an ImageNav-v1 file; set env.habitat.dataset_type=ImageNav-v1")
    if unknown:
        raise HabitatDatasetError(
            f"{where} has unknown keys {sorted(unknown)}; a {dataset_type} goal has {sorted(GOAL_FIELDS[dataset_type])}")
    if "position" not in raw:
        raise HabitatDatasetError(f"{where} has no 'position'")
    radius = raw.get("radius")
    return HabitatGoal(
        position=_vector(raw["position"], 3, f"{where}.position"),
        radius=None if radius is None else float(radius),
        views=raw.get("views"),
    )


def parse_episode(raw: Any, dataset_type: DatasetType, scenes_dir: str | None, where: str) -> HabitatEpisode:
    """One episode dict -> :class:`HabitatEpisode`, with habitat's scene-path rewriting."""
    if not isinstance(raw, dict):
        raise HabitatDatasetError(f"{where} must be an object, got {type(raw).__name__}")
    missing = [k for k in REQUIRED_EPISODE_FIELDS if k not in raw]
    if missing:
        raise HabitatDatasetError(f"{where} lacks {missing}; a {dataset_type} episode needs {list(REQUIRED_EPISODE_FIELDS)}")
    unknown = set(raw) - EPISODE_FIELDS
    if unknown:
        raise HabitatDatasetError(
            f"{where} has unknown keys {sorted(unknown)} (habitat would fail on them); known: {sorted(EPISODE_FIELDS)}")
    scene_id = str(raw["scene_id"])
    if scenes_dir is not None:
        if scene_id.startswith(DEFAULT_SCENE_PATH_PREFIX):
            scene_id = scene_id[len(DEFAULT_SCENE_PATH_PREFIX):]
        scene_id = os.path.join(scenes_dir, scene_id)
    goals = raw["goals"]
    if not isinstance(goals, list) or not goals:
        raise HabitatDatasetError(f"{where}.goals must be a non-empty list")
    return HabitatEpisode(
        episode_id=str(raw["episode_id"]),
        scene_id=scene_id,
        start_position=_vector(raw["start_position"], 3, f"{where}.start_position"),
        start_rotation=_vector(raw["start_rotation"], 4, f"{where}.start_rotation"),
        goals=[_parse_goal(g, dataset_type, f"{where}.goals[{i}]") for i, g in enumerate(goals)],
        info=dict(raw.get("info") or {}),
        shortest_paths=raw.get("shortest_paths"),
        scene_dataset_config=str(raw.get("scene_dataset_config") or "default"),
    )


def _episodes_of(path: Path, dataset_type: DatasetType, scenes_dir: str | None) -> list[HabitatEpisode]:
    data = read_json_gz(path)
    if not isinstance(data, dict) or not isinstance(data.get("episodes"), list):
        raise HabitatDatasetError(f"{path}: the top level must be an object with an 'episodes' list")
    return [parse_episode(e, dataset_type, scenes_dir, f"{path}: episodes[{i}]") for i, e in enumerate(data["episodes"])]


def detect_dataset_type(path: str | Path) -> DatasetType:
    """ImageNav-v1 if the first goal found carries ``views``, else PointNav-v1."""
    path = Path(path)
    files = [content_dir(path) / f"{s}{CONTENT_EXT}" for s in content_scenes_in(path)] if has_content_dir(path) else [path]
    for f in files:
        for episode in read_json_gz(f).get("episodes", []):
            for goal in episode.get("goals") or []:
                return "ImageNav-v1" if isinstance(goal, dict) and "views" in goal else "PointNav-v1"
    return "PointNav-v1"


def load_habitat_episodes(
    path: str | Path,
    *,
    dataset_type: DatasetType | None = None,
    content_scenes: Iterable[str] = (ALL_SCENES,),
    scenes_dir: str | None = None,
) -> HabitatDataset:
    """Read a PointNav-v1 / ImageNav-v1 split file (``.../{split}/{split}.json.gz``) as habitat does.

    ``content_scenes`` selects scenes by name (``"*"``: all); ``scenes_dir`` rewrites scene paths like
    habitat's ``dataset.scenes_dir``; ``dataset_type=None`` detects it from the goals.
    """
    path = Path(path)
    if not path.is_file():
        hint = " (a path with {split} must be formatted first)" if "{split}" in str(path) else ""
        raise HabitatDatasetError(f"episode file not found: {path}{hint}")
    dataset_type = dataset_type or detect_dataset_type(path)
    if dataset_type not in DATASET_TYPES:
        raise HabitatDatasetError(f"unknown dataset type {dataset_type!r}; use one of {list(DATASET_TYPES)}")
    scenes = list(content_scenes)
    if has_content_dir(path):
        available = content_scenes_in(path)
        if ALL_SCENES in scenes:
            scenes = available
        missing = [s for s in scenes if s not in available]
        if missing:
            raise HabitatDatasetError(
                f"{content_dir(path)} has no file for scenes {missing}; available: {', '.join(available) or 'none'}")
        files = [content_dir(path) / f"{s}{CONTENT_EXT}" for s in scenes]
        episodes = []
        for scene, f in zip(scenes, files):
            for e in _episodes_of(f, dataset_type, scenes_dir):
                e.content_scene = scene
                episodes.append(e)
    else:
        files = [path]
        episodes = _episodes_of(path, dataset_type, scenes_dir)
        if ALL_SCENES not in scenes:
            keep = set(scenes)
            episodes = [e for e in episodes if e.scene in keep]
    return HabitatDataset(dataset_type=dataset_type, path=path, episodes=episodes, scene_files=files)


def summarize(dataset: HabitatDataset) -> dict:
    """Counts and ranges for ``rfsg episodes inspect``."""
    per_scene: dict[str, int] = {}
    for e in dataset.episodes:
        per_scene[e.scene] = per_scene.get(e.scene, 0) + 1
    geo = [e.geodesic_distance for e in dataset.episodes if e.geodesic_distance is not None]
    difficulties: dict[str, int] = {}
    for e in dataset.episodes:
        if e.difficulty is not None:
            difficulties[e.difficulty] = difficulties.get(e.difficulty, 0) + 1
    return {
        "format": dataset.dataset_type,
        "path": str(dataset.path),
        "files": len(dataset.scene_files),
        "episodes": len(dataset.episodes),
        "scenes": len(per_scene),
        "episodes_per_scene": dict(sorted(per_scene.items())),
        "geodesic_distance": (
            {"min": min(geo), "mean": sum(geo) / len(geo), "max": max(geo)} if geo else None),
        "difficulty": dict(sorted(difficulties.items())) or None,
        "goal_radius": sorted({g.radius for e in dataset.episodes for g in e.goals if g.radius is not None}) or None,
        "with_views": sum(any(g.views is not None for g in e.goals) for e in dataset.episodes),
    }


def write_json_gz(data: Any, path: str | Path) -> Path:
    """Compact JSON, gzipped with no name and mtime 0 so that rewriting gives the same bytes."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, "wb") as f, gzip.GzipFile(filename="", fileobj=f, mode="wb", mtime=0) as gz:
        gz.write(json.dumps(data, separators=(",", ":")).encode())
    return path


def write_habitat_split(episodes: list[dict], out_dir: str | Path, split: str) -> list[Path]:
    """Write ``episodes`` (PointNav-v1 dicts) as habitat lays out a split: ``{out_dir}/{split}/{split}.json.gz``
    holding ``{"episodes": []}`` and one ``content/{scene}.json.gz`` per scene (habitat's scene name,
    the basename of ``scene_id`` without extension), episodes in their given order. Returns the files."""
    if not split or "/" in split or split in (".", ".."):
        raise HabitatDatasetError(f"split name must be a plain folder name, got {split!r}")
    if not episodes:
        raise HabitatDatasetError(f"split {split!r} has no episodes to write")
    by_scene: dict[str, list[dict]] = {}
    scene_ids: dict[str, str] = {}
    for e in episodes:
        scene = scene_from_scene_path(e["scene_id"])
        if scene_ids.setdefault(scene, e["scene_id"]) != e["scene_id"]:
            raise HabitatDatasetError(
                f"scenes {scene_ids[scene]!r} and {e['scene_id']!r} would share content/{scene}{CONTENT_EXT}; "
                "habitat names a scene by the basename of its path, so export them as separate splits")
        by_scene.setdefault(scene, []).append(e)
    root = Path(out_dir) / split
    files = [write_json_gz({"episodes": []}, root / f"{split}.json.gz")]
    files += [write_json_gz({"episodes": eps}, root / CONTENT_DIR / f"{scene}{CONTENT_EXT}")
              for scene, eps in sorted(by_scene.items())]
    return files


def is_official_episode_file(path: str | Path) -> bool:
    """A habitat PointNav-v1/ImageNav-v1 file rather than rfsg's own episodes (which carry the goal
    heading in ``info["goal_rotation"]``, or in ``goals[0]["rotation"]`` in the old layout): it has a
    content/ folder, or its first episode has neither."""
    if not is_habitat_episode_file(path):
        return False
    if has_content_dir(path):
        return True
    episodes = read_json_gz(path)["episodes"]
    first = episodes[0] if episodes and isinstance(episodes[0], dict) else {}
    goal = (first.get("goals") or [{}])[0]
    ours = (isinstance(goal, dict) and "rotation" in goal) or "goal_rotation" in (first.get("info") or {})
    return not ours
