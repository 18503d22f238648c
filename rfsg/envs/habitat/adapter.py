"""Habitat observations and measures -> the rfsg env contract (docs/architecture.md).

Pure numpy functions of what habitat returns (observation dicts, ``get_metrics()`` dicts, agent
poses), so they are tested without the simulator; ``rfsg.envs.habitat.env`` calls them.
"""

from __future__ import annotations

import math
import zlib
from typing import Mapping

import numpy as np

from rfsg.envs import task

# COCO-80 indices (the YOLO vocabulary), so semantic-sensor detections and YOLO detections share class ids.
COCO_CLASSES = {
    "person": 0, "bicycle": 1, "bench": 13, "backpack": 24, "umbrella": 25, "handbag": 26, "suitcase": 28,
    "bottle": 39, "wine glass": 40, "cup": 41, "fork": 42, "knife": 43, "spoon": 44, "bowl": 45,
    "chair": 56, "couch": 57, "potted plant": 58, "bed": 59, "dining table": 60, "toilet": 61, "tv": 62,
    "laptop": 63, "mouse": 64, "remote": 65, "keyboard": 66, "cell phone": 67, "microwave": 68,
    "oven": 69, "toaster": 70, "sink": 71, "refrigerator": 72, "book": 73, "clock": 74, "vase": 75,
    "scissors": 76, "teddy bear": 77, "hair drier": 78, "toothbrush": 79,
}
# Names used by HM3D / MP3D / Gibson annotations for the same things.
CATEGORY_SYNONYMS = {
    "sofa": "couch", "table": "dining table", "plant": "potted plant", "flower pot": "potted plant",
    "television": "tv", "tv_monitor": "tv", "tv monitor": "tv", "monitor": "tv", "fridge": "refrigerator",
    "books": "book", "stool": "chair", "armchair": "chair", "office chair": "chair", "washbasin": "sink",
}


def coco_class_of(category: str) -> int | None:
    """COCO id of a scene-annotation category name, or None when YOLO has no such class."""
    name = category.strip().lower().replace("_", " ")
    name = CATEGORY_SYNONYMS.get(name, name)
    return COCO_CLASSES.get(name)


def pad_detections(rows: np.ndarray, max_detections: int) -> tuple[np.ndarray, np.ndarray]:
    """(n, 6) rows -> the contract's zero-padded (K, 6) float32 array and its count (1,) int64."""
    rows = np.asarray(rows, dtype=np.float32).reshape(-1, 6)[:max_detections]
    out = np.zeros((max_detections, 6), dtype=np.float32)
    out[: len(rows)] = rows
    return out, np.array([len(rows)], dtype=np.int64)


def semantic_detections(semantic: np.ndarray, instance_class: Mapping[int, int], max_detections: int,
                        min_pixels: int = 1) -> np.ndarray:
    """Boxes of the visible object instances in a semantic frame, as (n, 6) detection rows.

    ``semantic`` is habitat's (H, W, 1) instance-id image; ``instance_class`` maps an instance id to a
    COCO class (instances not in it, e.g. walls, are skipped). Box corners are pixel edges over (W, H),
    so a one-pixel object at column c spans [c/W, (c+1)/W]; confidence is 1. The ``max_detections``
    largest instances are kept, largest first (ties by instance id).
    """
    ids = np.asarray(semantic).reshape(semantic.shape[0], semantic.shape[1])
    h, w = ids.shape
    labels, counts = np.unique(ids, return_counts=True)
    keep = [(int(c), int(i)) for i, c in zip(labels, counts) if int(i) in instance_class and c >= min_pixels]
    keep.sort(key=lambda t: (-t[0], t[1]))
    rows = []
    for _, inst in keep[:max_detections]:
        ys, xs = np.nonzero(ids == inst)
        rows.append([xs.min() / w, ys.min() / h, (xs.max() + 1) / w, (ys.max() + 1) / h, 1.0,
                     instance_class[inst]])
    return np.asarray(rows, dtype=np.float32).reshape(-1, 6)


def adapt_observation(hab_obs: Mapping[str, np.ndarray], detections: np.ndarray, max_detections: int,
                      goal_detections: np.ndarray | None = None) -> dict:
    """habitat's ``{"rgb", "imagegoal", ...}`` -> ``{"rgb", "imagegoal", "detections", "num_detections",
    "imagegoal_detections", "imagegoal_num_detections"}``; ``goal_detections`` (n, 6) rows of the goal
    image (None: none)."""
    missing = [k for k in ("rgb", "imagegoal") if k not in hab_obs]
    if missing:
        raise KeyError(f"habitat observation lacks {missing} (has {sorted(hab_obs)}); the task needs an RGB "
                       "sensor named rgb and the image-goal sensor")
    dets, n = pad_detections(detections, max_detections)
    goal_dets, goal_n = pad_detections(np.zeros((0, 6)) if goal_detections is None else goal_detections, max_detections)
    return {
        "rgb": np.ascontiguousarray(np.asarray(hab_obs["rgb"])[..., :3], dtype=np.uint8),
        "imagegoal": np.ascontiguousarray(np.asarray(hab_obs["imagegoal"])[..., :3], dtype=np.uint8),
        "detections": dets,
        "num_detections": n,
        "imagegoal_detections": goal_dets,
        "imagegoal_num_detections": goal_n,
    }


def goal_yaw(episode_id: str, rule: str) -> float:
    """Heading of the goal camera, uniform in [0, 2 pi) and fixed per episode (reference §4.1).

    ``python_hash`` is habitat's and the official rule, ``abs(hash(id)) % 2**32`` as the RandomState
    seed: salted for strings, so it differs between runs. ``stable`` uses CRC32 of the id instead.
    """
    if rule == "python_hash":
        seed = abs(hash(episode_id)) % (2**32)
    elif rule == "stable":
        seed = zlib.crc32(str(episode_id).encode("utf-8"))
    else:
        raise ValueError(f"unknown goal_yaw rule {rule!r}; use stable or python_hash")
    return float(np.random.RandomState(seed).uniform(0, 2 * np.pi))


def yaw_quaternion(yaw: float) -> list[float]:
    """Rotation about +y by ``yaw``, as habitat's [x, y, z, w]."""
    return [0.0, math.sin(yaw / 2), 0.0, math.cos(yaw / 2)]


def angle_between_quaternions(q1, q2) -> float:
    """Rotation angle (rad, in [0, pi]) between two [x, y, z, w] unit quaternions (habitat's geometry_utils)."""
    a = np.asarray(q1, dtype=np.float64)
    b = np.asarray(q2, dtype=np.float64)
    # q1^-1 * q2 for unit quaternions: w = a.b (the 4-d dot), |v| from the rest of the product.
    w = float(np.dot(a, b))
    v = np.cross(a[:3], b[:3]) * -1 + a[3] * b[:3] - b[3] * a[:3]
    return 2.0 * math.atan2(float(np.linalg.norm(v)), abs(w))


def path_step(prev_position, position) -> float:
    """Euclidean displacement of one step; summed, the path length that habitat's SPL divides by."""
    return float(np.linalg.norm(np.asarray(position, np.float64) - np.asarray(prev_position, np.float64)))


def difficulty_of(episode_info: Mapping, split: str) -> str:
    """The episode's stored difficulty, else the split suffix (HM3D ``val_easy`` -> ``easy``), else ''."""
    if episode_info.get("difficulty") is not None:
        return str(episode_info["difficulty"])
    for level in ("easy", "medium", "hard"):
        if split.endswith(f"_{level}"):
            return level
    return ""


def final_info(metrics: Mapping, *, episode_id: str, scene_id: str, difficulty: str, geodesic_distance: float,
               path_length: float, steps: int) -> dict:
    """The end-of-episode info of the contract from habitat's measures.

    success, spl, soft_spl and distance_to_goal are habitat's own measures; collisions is its
    Collisions measure's count; path_length and steps are counted by the wrapper.
    """
    collisions = metrics.get("collisions", 0)
    if isinstance(collisions, Mapping):
        collisions = collisions.get("count", 0)
    return {
        "distance_to_goal": float(metrics["distance_to_goal"]),
        "success": float(metrics["success"]),
        "spl": float(metrics["spl"]),
        "soft_spl": float(metrics.get("soft_spl", 0.0)),
        "path_length": float(path_length),
        "collisions": int(collisions),
        "steps": int(steps),
        "episode_id": str(episode_id),
        "scene_id": str(scene_id),
        "difficulty": difficulty,
        "geodesic_distance": float(geodesic_distance),
    }


def step_reward(env_cfg, *, prev_potential: float, potential: float, distance: float, success: bool,
                angle: float) -> float:
    """The embedded benchmark's reward rules (``rfsg.envs.task``) on habitat's measures.

    ``habitat``: potential = geodesic distance; ``distance_to_view``: potential = DtV and the success
    bonus is scaled by ViewMatch, which ``env.official_view_match_bug`` zeroes like the official code.
    """
    slack, bonus = float(env_cfg.slack_reward), float(env_cfg.success_reward)
    if env_cfg.reward == "habitat":
        return task.habitat_reward(prev_potential, potential, success, slack, bonus)
    if env_cfg.reward == "distance_to_view":
        radius = 0.0 if getattr(env_cfg, "official_view_match_bug", False) else float(env_cfg.success_distance)
        match = task.view_match(success, distance, angle, radius, float(env_cfg.view_match_weight),
                                math.radians(float(env_cfg.view_match_angle)))
        return task.distance_to_view_reward(prev_potential, potential, match, slack, bonus)
    raise ValueError(f"unknown reward {env_cfg.reward!r}")


def episode_key(scene_id: str, episode_id) -> tuple[str, str]:
    """Episodes are identified by (scene name, id): ids repeat across the per-scene files of a split."""
    import os

    return os.path.splitext(os.path.basename(str(scene_id)))[0], str(episode_id)


def select_episodes(available, wanted) -> list:
    """The habitat episodes of ``available`` named by ``wanted`` (objects with scene_id and episode_id),
    in the order of ``wanted``; an episode the simulator did not load is an error naming it."""
    index = {episode_key(e.scene_id, e.episode_id): e for e in available}
    keys = [episode_key(w.scene_id, w.episode_id) for w in wanted]
    missing = [k for k in keys if k not in index]
    if missing:
        raise KeyError(f"{len(missing)} requested episodes are not in the loaded habitat dataset, e.g. "
                       f"{missing[:3]} (scene, episode_id); check env.habitat.data_path and content_scenes")
    return [index[k] for k in keys]


def unpack_step(result: tuple) -> tuple:
    """habitat.gym returns the old gym 4-tuple; newer releases the gymnasium 5-tuple. -> (obs, reward, done, info)."""
    if len(result) == 5:
        obs, reward, terminated, truncated, info = result
        return obs, reward, bool(terminated or truncated), info
    obs, reward, done, info = result
    return obs, reward, bool(done), info


def unpack_reset(result) -> dict:
    """``reset()`` gives obs (old gym) or (obs, info) (gymnasium)."""
    return result[0] if isinstance(result, tuple) else result
