"""Top-down maps: floor plan, objects, start, goal, path and agent, as an RGB array or PNG.

The static layer (floor, walls, objects) of a scene is drawn once and cached, so drawing a map per
video frame costs only the path and markers (about a millisecond).
"""

from __future__ import annotations

import math
from functools import lru_cache
from pathlib import Path

import numpy as np
from PIL import Image, ImageDraw

from rfsg.envs.scenes import CLASSES_V1, Scene, get_scene

MARGIN = 0.5  # metres around the floor plan
FLOOR = (235, 232, 222)
OUTSIDE = (90, 90, 90)
WALL = (30, 30, 30)
START = (40, 90, 220)
GOAL = (30, 160, 60)
PATH = (220, 120, 20)
AGENT = (210, 30, 30)
# One colour per class, in CLASSES_V1 order (v0's classes, then v1's painting).
CLASS_COLORS = ((150, 110, 70), (120, 80, 40), (80, 100, 120), (240, 130, 30), (240, 210, 40), (220, 60, 60),
                (170, 60, 200), (60, 180, 200), (200, 170, 60), (70, 140, 230), (160, 160, 160), (200, 40, 120))
assert len(CLASS_COLORS) == len(CLASSES_V1)


def to_pixels(scene: Scene, scale: float, xz) -> np.ndarray:
    """World (x, z) points (N, 2) -> pixel (col, row) on a map of ``scene`` at ``scale`` px/m."""
    min_x, _, min_z, _ = scene.bounds
    p = np.asarray(xz, dtype=np.float64).reshape(-1, 2)
    return (p - (min_x - MARGIN, min_z - MARGIN)) * scale


@lru_cache(maxsize=16)
def static_layer(scene_id: str, scale: float = 20.0, objects: bool = True) -> np.ndarray:
    """Floor plan, walls and object footprints of a scene, (H, W, 3) uint8, cached."""
    scene = get_scene(scene_id)
    min_x, max_x, min_z, max_z = scene.bounds
    w = int(math.ceil((max_x - min_x + 2 * MARGIN) * scale))
    h = int(math.ceil((max_z - min_z + 2 * MARGIN) * scale))
    img = Image.new("RGB", (w, h), OUTSIDE)
    draw = ImageDraw.Draw(img)
    for r in scene.rooms:
        (x0, y0), (x1, y1) = to_pixels(scene, scale, [(r.min_x, r.min_z), (r.max_x, r.max_z)])
        draw.rectangle([x0, y0, x1, y1], fill=FLOOR)
    width = max(2, int(round(0.08 * scale)))
    for seg in scene.wall_segments():
        (x0, y0), (x1, y1) = to_pixels(scene, scale, seg)
        draw.line([x0, y0, x1, y1], fill=WALL, width=width)
    if objects:
        for o in scene.objects:
            (cx, cy), = to_pixels(scene, scale, [(o.x, o.z)])
            rad = o.radius * scale
            draw.ellipse([cx - rad, cy - rad, cx + rad, cy + rad], fill=CLASS_COLORS[o.class_id], outline=WALL)
    return np.asarray(img).copy()


def _marker(draw: ImageDraw.ImageDraw, p, direction: float | None, color, size: float) -> None:
    cx, cy = p
    if direction is None:
        draw.ellipse([cx - size, cy - size, cx + size, cy + size], fill=color, outline=WALL)
        return
    # Heading arrow; MiniWorld's dir_vec (cos d, -sin d) in (x, z) is (col, row) on the map.
    f = np.array([math.cos(direction), -math.sin(direction)])
    s = np.array([-f[1], f[0]])
    c = np.array([cx, cy])
    pts = [c + 1.6 * size * f, c - size * f + size * s, c - size * f - size * s]
    draw.polygon([tuple(q) for q in pts], fill=color, outline=WALL)


def render_topdown(env_or_scene, path=None, *, episode=None, agent_pose=None, scale: float = 20.0,
                   objects: bool = True) -> np.ndarray:
    """Map of a scene with the optional ``path`` [(x, z), ...], episode start and goal, and agent pose.

    ``env_or_scene`` is an ``ImageNavEnv`` (wrapped or not; its scene, episode and agent pose are
    used unless given), a ``Scene`` or a scene id such as ``"test/17"``."""
    env = getattr(env_or_scene, "unwrapped", None)
    if env is not None and hasattr(env, "scene"):
        scene = env.scene
        episode = episode if episode is not None else env.episode
        if agent_pose is None:
            agent_pose = (float(env.agent.pos[0]), float(env.agent.pos[2]), float(env.agent.dir))
    elif isinstance(env_or_scene, Scene):
        scene = env_or_scene
    else:
        scene = get_scene(str(env_or_scene))
    img = Image.fromarray(static_layer(scene.scene_id, float(scale), objects))
    draw = ImageDraw.Draw(img)
    size = 0.25 * scale
    if path is not None and len(path) > 1:
        pts = [tuple(p) for p in to_pixels(scene, scale, path)]
        draw.line(pts, fill=PATH, width=max(2, int(round(0.06 * scale))), joint="curve")
    if episode is not None:
        _marker(draw, to_pixels(scene, scale, [episode.start_xz])[0], episode.start_dir, START, size)
        _marker(draw, to_pixels(scene, scale, [episode.goal_xz])[0], episode.goal_dir, GOAL, size)
    if agent_pose is not None:
        _marker(draw, to_pixels(scene, scale, [agent_pose[:2]])[0], agent_pose[2], AGENT, size)
    return np.asarray(img)


def save_png(image: np.ndarray, path: str | Path) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    Image.fromarray(image).save(path)
    return path
