"""Translate ``env.*`` / ``env.habitat.*`` into habitat-lab (>= 0.3, hydra) config edits.

Pure: no habitat import, so the values that decide results (camera, step sizes, success distance,
sliding, step limit) are tested here against the paper, and ``rfsg.envs.habitat.env`` only applies
them. Keys are habitat-lab 0.3's structured-config paths.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from typing import Any

AGENT = "habitat.simulator.agents.main_agent"
RGB = f"{AGENT}.sim_sensors.rgb_sensor"
SEMANTIC = f"{AGENT}.sim_sensors.semantic_sensor"
GOAL_SENSOR_TYPE = "RFSGImageGoalSensor"
BACKWARD_ACTION_TYPE = "RFSGMoveBackwardAction"


@dataclass
class HabitatSettings:
    values: dict[str, Any]
    """Dotted habitat config key -> value, applied with OmegaConf.update under habitat.config.read_write."""
    remove: list[str]
    """Dotted keys to delete (the depth sensor of rgbd_agent, the costly top_down_map measure)."""
    add_measurements: list[str]
    """Measures added to the ImageNav task: soft_spl and collisions (the task has success, spl, distance)."""
    semantic_sensor: bool
    """Add a semantic camera at the RGB sensor's pose (detections from annotations)."""
    backward_action: bool
    """Register MOVE_BACKWARD as action 4 (env.num_actions=5)."""
    overrides: list[str] = field(default_factory=list)
    """env.habitat.overrides, passed to habitat.get_config (so the values above win over them)."""


def habitat_section(env_cfg):
    """``env_cfg.habitat`` (EnvConfig's HabitatConfig field), or the defaults where an EnvConfig has none."""
    from rfsg.envs.habitat.config import HabitatConfig

    return getattr(env_cfg, "habitat", None) or HabitatConfig()


def _number(x: float) -> int | float:
    # habitat declares hfov and turn_angle as int fields; OmegaConf rejects 90.0 for them.
    return int(x) if float(x).is_integer() else float(x)


def disk_split(split: str, split_names: dict) -> str:
    """The split's folder name on disk (``test`` -> ``val`` for the Gibson Mezghani episodes)."""
    return str(split_names.get(split, split))


def render_device(gpu_device_id: int, environ=os.environ) -> int:
    """-1 means: this torchrun worker's LOCAL_RANK (one GPU per worker), else GPU 0."""
    if gpu_device_id >= 0:
        return gpu_device_id
    return int(environ.get("LOCAL_RANK", 0))


def split_scenes(scenes: list[str], num_parts: int, part: int) -> list[str]:
    """Scenes of env ``part`` of ``num_parts``: round-robin like habitat-baselines' construct_envs.

    With fewer scenes than envs, envs share scenes (habitat-baselines refuses; evaluating then repeats
    episodes, so ``rfsg eval`` should use at most as many envs as scenes).
    """
    if not scenes:
        raise ValueError("no scenes to split")
    if len(scenes) < num_parts:
        return [scenes[part % len(scenes)]]
    return [s for i, s in enumerate(scenes) if i % num_parts == part]


def habitat_settings(env_cfg, *, split: str, seed: int, content_scenes: list[str] | None = None,
                     semantic_sensor: bool = False, environ=os.environ) -> HabitatSettings:
    """Every habitat setting that ``env_cfg`` decides (reference §4.3, paper Sec. IV)."""
    hab = habitat_section(env_cfg)
    size = int(env_cfg.resolution)
    camera = [0.0, float(env_cfg.camera_height), 0.0]
    values: dict[str, Any] = {
        "habitat.seed": int(seed),
        "habitat.environment.max_episode_steps": int(env_cfg.max_steps),
        # training draws episodes shuffled, scene by scene (official: 50000 steps per scene); any other
        # split plays them in file order so every evaluation sees the same sequence
        "habitat.environment.iterator_options.shuffle": split == "train",
        "habitat.environment.iterator_options.max_scene_repeat_steps": int(hab.max_scene_repeat_steps),
        "habitat.simulator.forward_step_size": float(env_cfg.forward_step),
        "habitat.simulator.turn_angle": _number(env_cfg.turn_angle),
        "habitat.simulator.habitat_sim_v0.allow_sliding": bool(hab.allow_sliding),
        "habitat.simulator.habitat_sim_v0.gpu_device_id": render_device(hab.gpu_device_id, environ),
        f"{AGENT}.height": float(hab.agent_height),
        f"{AGENT}.radius": float(hab.agent_radius),
        f"{RGB}.width": size,
        f"{RGB}.height": size,
        f"{RGB}.hfov": _number(env_cfg.hfov),
        f"{RGB}.position": camera,
        "habitat.task.measurements.success.success_distance": float(env_cfg.success_distance),
        "habitat.task.slack_reward": float(env_cfg.slack_reward),
        "habitat.task.success_reward": float(env_cfg.success_reward),
        "habitat.task.lab_sensors.imagegoal_sensor.type": (
            GOAL_SENSOR_TYPE if hab.goal_yaw == "stable" else "ImageGoalSensor"),
        "habitat.dataset.type": hab.dataset_type,
        "habitat.dataset.split": disk_split(split, hab.split_names),
        "habitat.dataset.data_path": hab.data_path,
        "habitat.dataset.scenes_dir": hab.scenes_dir,
        "habitat.dataset.content_scenes": list(content_scenes if content_scenes is not None else hab.content_scenes),
    }
    if semantic_sensor:
        values.update({f"{SEMANTIC}.width": size, f"{SEMANTIC}.height": size,
                       f"{SEMANTIC}.hfov": _number(env_cfg.hfov), f"{SEMANTIC}.position": camera})
    return HabitatSettings(
        values=values,
        remove=[f"{AGENT}.sim_sensors.depth_sensor", "habitat.task.measurements.top_down_map"],
        add_measurements=["soft_spl", "collisions"],
        semantic_sensor=semantic_sensor,
        backward_action=int(env_cfg.num_actions) == 5,
        overrides=list(hab.overrides),
    )
