"""Evaluation settings (owned by ``rfsg.eval``)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

from rfsg.errors import ConfigError


@dataclass
class EvalConfig:
    split: str = "test"
    """Episode split: val, test or test_unseen (scenes never seen in training)."""
    difficulty: Literal["easy", "medium", "hard", "all"] = "all"
    """Which difficulty of the split to run; all runs every difficulty and reports each."""
    episodes: int | None = None
    """Run the first N episodes of each selected difficulty (null: all of them)."""
    episodes_file: str | None = None
    """Evaluate this episode file instead of the split's shipped sets: an rfsg file (generated, or a
    user's own) on the MiniWorld backend, or a habitat PointNav-v1/ImageNav-v1 split file on the
    habitat backend (it replaces env.habitat.data_path). null: the shipped ``{split}_{difficulty}`` sets."""
    num_envs: int = 2
    """Parallel environments (one process each)."""
    agent: Literal["policy", "random", "oracle"] = "policy"
    """policy: the checkpoint; random: uniform over the action set (lower bound); oracle: shortest-path
    follower (upper bound)."""
    max_steps: int = 500
    """Step limit in evaluation; replaces env.max_steps (the official eval uses 500, training 1000)."""
    deterministic: bool = True
    """Greedy (argmax) actions. The official code samples in evaluation; set false to sample, seeded by
    the top-level seed."""
    sample_moves: bool = False
    """With greedy actions: where the greedy action is not STOP, draw the move from the policy's move
    probabilities instead (``rfsg.models.policy.greedy_stop_sampled_moves``), seeded by the top-level
    seed. STOP stays greedy. It breaks the loops a greedy policy can fall into; not the official
    protocol (which samples every action, STOP included: ``deterministic: false``)."""
    move_temperature: float = 1.0
    """With ``sample_moves``: the moves are drawn from the softmax of their logits / this (below 1 nearer the
    greedy move, above 1 nearer uniform; PPO with ``ppo.sample_moves`` trains the policy at 1)."""
    spl_interval: Literal["t", "bootstrap"] = "t"
    """95% interval of SPL: Student-t of the mean (clipped to [0, 1]) or percentile bootstrap. SR always uses Wilson."""
    out_dir: str = "outputs/eval"
    """Where the per-episode CSV, the summary JSON, videos and maps go."""
    video: bool = False
    """Write one video per episode (observation | goal | map | detections | scene-graph adjacency)."""
    max_videos: int | None = None
    """Videos of the first N episodes only (null: every episode)."""
    video_format: Literal["mp4", "gif"] = "mp4"
    video_fps: int = 6
    maps: bool = False
    """Write a PNG grid of the walked paths on top-down maps."""
    max_map_panels: int = 12
    """At most this many episodes in the map grid (the first ones)."""

    def validate(self) -> None:
        if self.num_envs < 1:
            raise ConfigError(f"'eval.num_envs' must be at least 1, got {self.num_envs}")
        if self.episodes is not None and self.episodes < 1:
            raise ConfigError(f"'eval.episodes' must be at least 1 (or null for all), got {self.episodes}")
        if self.max_steps < 1:
            raise ConfigError(f"'eval.max_steps' must be at least 1, got {self.max_steps}")
        if self.sample_moves and not self.deterministic:
            raise ConfigError("'eval.sample_moves' draws the moves of greedy actions: it needs eval.deterministic=true "
                              "(--sample already draws every action)")
        if self.move_temperature <= 0 or (self.move_temperature != 1.0 and not self.sample_moves):
            raise ConfigError(f"'eval.move_temperature' ({self.move_temperature}) must be > 0 and applies to the moves "
                              "of eval.sample_moves: set eval.sample_moves=true (--sample-moves) or leave it at 1")
        if self.video_fps < 1:
            raise ConfigError(f"'eval.video_fps' must be at least 1, got {self.video_fps}")
