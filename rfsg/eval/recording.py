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
from rfsg.envs.maps import save_png
from rfsg.eval.pathmaps import EpisodePath, crop, path_grid, window
from rfsg.eval.video import EpisodeVideo, VideoWriter


MAP_SCALE = 40.0
"""Map pixels per metre."""


@lru_cache(maxsize=32)
def scene_map(scene_id: str, scale: float = MAP_SCALE):
    """``(image, to_px)`` of a scene: the floor plan of ``rfsg.envs.maps`` (walls, objects coloured
    by class) at ``scale`` px/m, and a function (N, 2) world (x, z) -> (N, 2) pixels."""
    from rfsg.envs import maps
    from rfsg.envs.scenes import get_scene

    scene = get_scene(scene_id)
    return maps.static_layer(scene_id, scale), lambda xz: maps.to_pixels(scene, scale, xz)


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
        self.scale = MAP_SCALE
        self.win = None
        title = f"{agent_name} | {episode.episode_id} ({episode.info.get('difficulty', '?')}) | {episode.scene_id}"
        self.video = EpisodeVideo(first_obs["imagegoal"], None, title, cfg.env.max_steps, class_names)
        self.poses: list = []

    def frame(self, obs: dict, pose, distance: float, action: int | None, adjacency=None,
              outcome: str | None = None) -> None:
        """Add the frame of observation ``obs`` at ``pose``; ``action`` is the one taken from it."""
        self.poses.append(tuple(pose))
        self.writer.append(self._compose(obs, distance, action, adjacency, outcome))

    def _compose(self, obs: dict, distance: float, action: int | None, adjacency, outcome) -> np.ndarray:
        _, to_px = scene_map(self.episode.scene_id)
        self.path.path, self.path.headings = to_pixels(np.array(self.poses), to_px)
        self._follow()
        return self.video.frame(len(self.poses) - 1, obs["rgb"], distance, action, obs["detections"],
                                int(np.asarray(obs["num_detections"]).reshape(-1)[0]), adjacency, outcome)

    def _follow(self) -> None:
        """Show the part of the map around start, goal and path (at least 6 m across), widening it
        only when the path leaves it, so the view stays still for most of the episode."""
        pts = np.vstack([self.path.path, [self.path.goal]])
        inside = self.win is not None and (pts >= self.win[:2]).all() and (pts <= self.win[2:]).all()
        if not inside:
            self.win = window(pts, self.path.map_image.shape, 2.0 * self.scale, 6.0 * self.scale)
        self.video.path = crop(self.path, self.win)

    def finish(self, final_obs: dict, pose, result: EpisodeResult, adjacency=None) -> Path:
        """The final frame (with the outcome), held for one second; returns the video path."""
        if result.success:
            outcome = "SUCCESS"
        else:
            outcome = "FAILED (stopped too far)" if result.stopped else "FAILED (step limit)"
        self.poses.append(tuple(pose))
        self.writer.append(self._compose(final_obs, result.distance_to_goal, None, adjacency, outcome),
                           repeat=1 + self.fps)
        return self.writer.close()


def write_path_grid(runs: Sequence, episodes: Sequence, path: str | Path, max_panels: int) -> Path:
    """The PNG grid of the first ``max_panels`` episodes' paths on their maps."""
    panels = [episode_path(ep, run.poses, run.result) for ep, run in list(zip(episodes, runs))[:max_panels]]
    return save_png(path_grid(panels, cols=min(4, max(1, math.ceil(math.sqrt(len(panels)))))), path)
