"""Habitat-specific settings (``env.habitat.*``; owned by ``rfsg.envs.habitat``).

The task settings shared with the embedded benchmark (resolution, HFOV, forward step, turn angle,
success distance, step limit, actions, reward) stay in ``EnvConfig``; this section holds only what
exists in Habitat alone. Defaults are the official Gibson setup (reference §4.3, §5.5). Import-light:
``rfsg.config`` imports it.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal

from rfsg.errors import ConfigError


@dataclass
class HabitatConfig:
    task_config: str = "benchmark/nav/imagenav/imagenav_gibson.yaml"
    """habitat-lab benchmark config the task starts from (its ImageNav task, Nav-v0); every setting that
    changes results is then overwritten from env.* and env.habitat.*, see rfsg.envs.habitat.settings."""
    dataset_type: Literal["PointNav-v1", "ImageNav-v1"] = "PointNav-v1"
    """PointNav-v1: Gibson (ZER train, Mezghani test); ImageNav-v1: HM3D val_easy/medium/hard (goals with views)."""
    data_path: str = "data/datasets/imagenav/gibson/v1/{split}/{split}.json.gz"
    """Episode file; {split} is replaced by env.split. A content/ folder beside it holds per-scene files."""
    scenes_dir: str = "data/scene_datasets"
    """Replaces the data/scene_datasets/ prefix of every episode's scene_id."""
    content_scenes: list[str] = field(default_factory=lambda: ["*"])
    """Scenes to load ("*": all). DD-PPO workers get disjoint subsets of these, like habitat-baselines."""
    split_names: dict = field(default_factory=lambda: {"test": "val"})
    """Maps an rfsg split name to the folder name on disk: the Mezghani Gibson test episodes live in val/."""
    agent_height: float = 1.5
    """Agent cylinder height (m), habitat's default."""
    agent_radius: float = 0.1
    """Agent cylinder radius (m) of habitat's navmesh, habitat's default (env.agent_radius is MiniWorld's).
    The camera height is env.camera_height (1.25 m), shared with the embedded benchmark."""
    allow_sliding: bool = True
    """Slide along walls on a blocked FORWARD (habitat's default, which the official runs used). Sliding
    changes SR by many points, so it is part of every reported result; false: stop at the wall."""
    goal_yaw: Literal["stable", "python_hash"] = "stable"
    """Goal-image heading per episode. stable: seeded by a CRC32 of the episode id (same in every run);
    python_hash: abs(hash(episode_id)) like habitat's ImageGoalSensor and the official code, which changes
    between runs for string ids unless PYTHONHASHSEED is fixed."""
    semantic_min_pixels: int = 20
    """detector.kind=simulator: an object instance needs this many visible pixels to count as detected."""
    max_scene_repeat_steps: int = 50000
    """Training: steps in one scene before the episode iterator moves to the next (official value)."""
    gpu_device_id: int = -1
    """CUDA device that renders; -1: LOCAL_RANK under torchrun, else 0."""
    overrides: list[str] = field(default_factory=list)
    """Extra habitat hydra overrides for keys rfsg does not set, e.g. ["habitat.simulator.habitat_sim_v0.enable_physics=False"];
    a key that env.* decides (see rfsg.envs.habitat.settings) is overwritten by env.*."""

    def validate(self) -> None:
        if "{split}" not in self.data_path and not self.data_path.endswith(".json.gz"):
            raise ConfigError(f"'env.habitat.data_path' must be a .json.gz path (with {{split}}), got {self.data_path!r}")
        for name in ("agent_height", "agent_radius"):
            if getattr(self, name) <= 0:
                raise ConfigError(f"'env.habitat.{name}' must be positive, got {getattr(self, name)}")
        if not self.content_scenes:
            raise ConfigError("'env.habitat.content_scenes' must name at least one scene, or '*'")
