"""Per-episode videos and the path-map grid, from what ``rfsg.eval.runner`` records.

Poses are MiniWorld ``(x, z, dir)``; the top-down map of ``rfsg.envs.maps`` gives the image and
the world-to-pixel transform, and headings are carried through that transform so a flipped or
rotated map still shows the agent pointing the right way.
"""

from __future__ import annotations

import math
from functools import lru_cache
from pathlib import Path
from typing import Sequence

import numpy as np

from rfsg.eval.metrics import EpisodeResult
from rfsg.eval.pathmaps import EpisodePath, path_grid, save_png
from rfsg.eval.video import EpisodeVideo, VideoWriter


@lru_cache(maxsize=32)
def scene_map(scene_id: str, px_per_m: float = 40.0, margin: float = 0.3):
    """``(image, to_px)`` of a scene: RGB top-down map and a function (N, 2) world (x, z) -> (N, 2) pixels."""
    from PIL import Image, ImageDraw

    from rfsg.envs.scenes import get_scene

    scene = get_scene(scene_id)
    x0, x1, z0, z1 = scene.bounds

    def to_px(xz):
        xz = np.asarray(xz, dtype=np.float64).reshape(-1, 2)
        return np.stack([(xz[:, 0] - x0 + margin) * px_per_m, (xz[:, 1] - z0 + margin) * px_per_m], 1)

    w, h = to_px([[x1 + margin, z1 + margin]])[0]
    img = Image.new("RGB", (int(w), int(h)), (215, 215, 215))
    d = ImageDraw.Draw(img)
    for r in scene.rooms:
        (a, b), (c, e) = to_px([[r.min_x, r.min_z], [r.max_x, r.max_z]])
        d.rectangle([a, b, c, e], fill=(255, 255, 255))
    for (p, q) in scene.wall_segments():
        (a, b), (c, e) = to_px([p, q])
        d.line([a, b, c, e], fill=(60, 60, 60), width=3)
    for x, z, r in scene.object_circles():
        (a, b), = to_px([[x, z]])
        d.ellipse([a - r * px_per_m, b - r * px_per_m, a + r * px_per_m, b + r * px_per_m], fill=(170, 170, 170))
    return np.asarray(img), to_px


def to_pixels(poses: np.ndarray, to_px) -> tuple[np.ndarray, np.ndarray]:
    """(T, 3) poses (x, z, dir) -> (T, 2) map pixels and (T,) headings in the pixel frame."""
    poses = np.asarray(poses, dtype=np.float64).reshape(-1, 3)
    xz = poses[:, :2]
    ahead = xz + 0.5 * np.stack([np.cos(poses[:, 2]), -np.sin(poses[:, 2])], 1)  # MiniWorld dir_vec
    px, pa = to_px(xz), to_px(ahead)
    return px, np.arctan2(pa[:, 1] - px[:, 1], pa[:, 0] - px[:, 0])


def episode_path(episode, poses: np.ndarray, result: EpisodeResult | None = None) -> EpisodePath:
    image, to_px = scene_map(episode.scene_id)
    px, headings = to_pixels(poses, to_px)
    goal = to_px(np.array([episode.goal_xz]))[0]
    title = f"{episode.episode_id} ({episode.info.get('difficulty', '?')})"
    if result is not None:
        title += f"  SPL {result.spl:.2f}" if result.success else "  failed"
    return EpisodePath(image, px, headings, (float(goal[0]), float(goal[1])), title,
                       None if result is None else result.success)


class EpisodeRecorder:
    """Streams one episode's video: a frame per observation, then the final frame held one second."""

    def __init__(self, episode, first_obs: dict, cfg, out_dir: str | Path, agent_name: str,
                 class_names: Sequence[str] | None = None):
        ec = cfg.eval
        self.episode = episode
        self.fps = ec.video_fps
        self.writer = VideoWriter(Path(out_dir) / f"{episode.episode_id}.{ec.video_format}", ec.video_fps)
        self.path = episode_path(episode, np.zeros((0, 3)))
        title = f"{agent_name} | {episode.episode_id} ({episode.info.get('difficulty', '?')}) | {episode.scene_id}"
        self.video = EpisodeVideo(first_obs["imagegoal"], self.path, title, cfg.env.max_steps, class_names)
        self.poses: list = []

    def frame(self, obs: dict, pose, distance: float, action: int | None, adjacency=None,
              outcome: str | None = None) -> np.ndarray:
        """Add the frame of observation ``obs`` at ``pose``; ``action`` is the one taken from it."""
        self.poses.append(tuple(pose))
        _, to_px = scene_map(self.episode.scene_id)
        self.path.path, self.path.headings = to_pixels(np.array(self.poses), to_px)
        f = self.video.frame(len(self.poses) - 1, obs["rgb"], distance, action, obs["detections"],
                             int(np.asarray(obs["num_detections"]).reshape(-1)[0]), adjacency, outcome)
        self.writer.append(f)
        return f

    def finish(self, final_obs: dict, pose, result: EpisodeResult, adjacency=None) -> Path:
        """The final frame (with the outcome), held for one second; returns the video path."""
        outcome = "SUCCESS" if result.success else ("FAILED (stopped too far)" if result.stopped else "FAILED (step limit)")
        last = self.frame(final_obs, pose, result.distance_to_goal, None, adjacency, outcome)
        for _ in range(self.fps):
            self.writer.append(last)
        return self.writer.close()


def write_path_grid(runs: Sequence, episodes: Sequence, path: str | Path, max_panels: int) -> Path:
    """The PNG grid of the first ``max_panels`` episodes' paths on their maps."""
    panels = [episode_path(ep, run.poses, run.result) for ep, run in list(zip(episodes, runs))[:max_panels]]
    return save_png(path_grid(panels, cols=min(4, max(1, math.ceil(math.sqrt(len(panels)))))), path)
