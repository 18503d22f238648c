"""Habitat ImageNav (Gibson, HM3D) behind the embedded benchmark's Gymnasium contract.

habitat-lab >= 0.3's ``habitat.gym`` environment (``GymHabitatEnv``: its ImageNav task, Nav-v0, with
habitat's measures) is built from ``env.*`` / ``env.habitat.*`` (``settings.py``) and adapted by the
pure functions of ``adapter.py``: observations ``rgb``, ``imagegoal``, ``detections``,
``num_detections``, ``imagegoal_detections``, ``imagegoal_num_detections`` (the detector run on the
goal image once per goal); ``info`` with habitat's own distance_to_goal / success / spl / soft_spl /
collisions; ``terminated`` on STOP, ``truncated`` at the step limit.

Needs habitat-sim (conda, GPU/EGL) and habitat-lab; see docs/habitat.md.
"""

from __future__ import annotations

import itertools
import math

import gymnasium as gym
import numpy as np

from rfsg.envs.habitat.adapter import (
    COCO_CLASSES,
    adapt_observation,
    angle_between_quaternions,
    coco_class_of,
    difficulty_of,
    final_info,
    goal_yaw,
    path_step,
    select_episodes,
    semantic_detections,
    step_reward,
    unpack_reset,
    unpack_step,
    yaw_quaternion,
)
from rfsg.envs.habitat.settings import habitat_section, habitat_settings
from rfsg.envs.task import STOP, distance_to_view

INSTALL_HINT = (
    "env.backend=habitat needs habitat-sim and habitat-lab>=0.3: `conda install habitat-sim headless "
    "-c conda-forge -c aihabitat` then `pip install 'rfsg[habitat]'` (docs/habitat.md)")


def require_habitat():
    try:
        import habitat
        import habitat_sim  # noqa: F401
    except ImportError as e:
        raise ImportError(f"{INSTALL_HINT}; import failed with: {e}") from e
    return habitat


def make_habitat_config(env_cfg, *, split: str, seed: int, content_scenes=None, semantic_sensor=False):
    """The habitat-lab config of one env: the benchmark YAML, then every setting rfsg decides."""
    habitat = require_habitat()
    from habitat.config import read_write
    from habitat.config.default_structured_configs import (
        ActionConfig,
        CollisionsMeasurementConfig,
        HabitatSimSemanticSensorConfig,
        SoftSPLMeasurementConfig,
    )
    from omegaconf import OmegaConf

    from rfsg.envs.habitat.extensions import register_extensions
    from rfsg.envs.habitat.settings import BACKWARD_ACTION_TYPE

    register_extensions()
    s = habitat_settings(env_cfg, split=split, seed=seed, content_scenes=content_scenes,
                         semantic_sensor=semantic_sensor)
    cfg = habitat.get_config(habitat_section(env_cfg).task_config, overrides=s.overrides)
    measure_configs = {"soft_spl": SoftSPLMeasurementConfig, "collisions": CollisionsMeasurementConfig}
    with read_write(cfg):
        for key in s.remove:
            parent, name = key.rsplit(".", 1)
            node = OmegaConf.select(cfg, parent)
            if node is not None and name in node:
                node.pop(name)
        for name in s.add_measurements:
            if name not in cfg.habitat.task.measurements:
                cfg.habitat.task.measurements[name] = measure_configs[name]()
        if s.semantic_sensor:
            cfg.habitat.simulator.agents.main_agent.sim_sensors["semantic_sensor"] = HabitatSimSemanticSensorConfig()
        if s.backward_action:
            cfg.habitat.task.actions["move_backward"] = ActionConfig(type=BACKWARD_ACTION_TYPE)
        for key, value in s.values.items():
            OmegaConf.update(cfg, key, value, merge=False)
        cfg.habitat.task.success_measure = "success"
    return cfg


class HabitatImageNavEnv(gym.Env):
    """One habitat ImageNav environment with the rfsg observation/info contract.

    ``detector``: a ``rfsg.detect.base.Detector`` run on every RGB frame (YOLO), or None;
    ``semantic=True`` takes ground-truth boxes from habitat's semantic sensor instead (scenes with
    annotations, e.g. HM3D-semantics). ``episodes`` (objects with scene_id and episode_id, e.g.
    ``HabitatEpisode``) makes the env play exactly those, in order and then again (evaluation).
    """

    metadata = {"render_modes": ["rgb_array"]}

    def __init__(self, env_cfg, *, seed: int = 0, split: str | None = None, content_scenes=None,
                 detector=None, semantic: bool = False, episodes=None):
        from habitat.gym import make_gym_from_config

        self.cfg = env_cfg
        self.hab = habitat_section(env_cfg)
        self.split = split or env_cfg.split
        self.detector = detector
        self.semantic = semantic
        config = make_habitat_config(env_cfg, split=self.split, seed=seed, content_scenes=content_scenes,
                                     semantic_sensor=semantic)
        self._env = make_gym_from_config(config)
        self._rl_env = self._env.unwrapped  # habitat's RLTaskEnv
        if episodes is not None:
            chosen = select_episodes(self.habitat_env.episodes, list(episodes))
            self.habitat_env.episode_iterator = itertools.cycle(chosen)
        n, k = int(env_cfg.resolution), int(env_cfg.max_detections)
        image = gym.spaces.Box(0, 255, (n, n, 3), np.uint8)
        det = gym.spaces.Box(0.0, np.tile(np.array([1, 1, 1, 1, 1, self._max_class()], np.float32), (k, 1)),
                             dtype=np.float32)
        count = gym.spaces.Box(0, k, (1,), np.int64)
        self.observation_space = gym.spaces.Dict({
            "rgb": image,
            "imagegoal": image,
            "detections": det,
            "num_detections": count,
            "imagegoal_detections": det,
            "imagegoal_num_detections": count,
        })
        self._goal_seen = None  # (goal image, its detection rows) of the last goal detected
        self.action_space = gym.spaces.Discrete(int(env_cfg.num_actions))
        self._instance_class: dict[int, int] = {}
        self._scene_of_classes = None
        self._follower = None
        self._last_rgb = None

    def _max_class(self) -> int:
        """Largest class id: the detector's vocabulary, else COCO's 80 classes (semantic boxes map to them)."""
        names = getattr(self.detector, "names", None)
        return len(names) - 1 if names else max(COCO_CLASSES.values())

    @property
    def habitat_env(self):
        return self._rl_env.habitat_env

    def _agent_state(self):
        return self.habitat_env.sim.get_agent_state()

    def _detections(self, obs) -> np.ndarray:
        if self.semantic:
            self._refresh_instance_classes()
            return semantic_detections(obs["semantic"], self._instance_class, int(self.cfg.max_detections),
                                       self.hab.semantic_min_pixels)
        if self.detector is not None:
            dets, counts = self.detector(np.asarray(obs["rgb"])[None, ..., :3])
            return dets[0, : int(counts[0])]
        return np.zeros((0, 6), np.float32)

    def _goal_detections(self, obs) -> np.ndarray:
        """The detector's rows for the goal image, computed once per goal image. None with
        ``semantic=True`` (the semantic sensor sees the agent's view, not the goal's) or no detector."""
        if self.semantic or self.detector is None:
            return np.zeros((0, 6), np.float32)
        goal = np.ascontiguousarray(np.asarray(obs["imagegoal"])[..., :3], dtype=np.uint8)
        if self._goal_seen is None or not np.array_equal(self._goal_seen[0], goal):
            dets, counts = self.detector(goal[None])
            self._goal_seen = (goal, dets[0, : int(counts[0])])
        return self._goal_seen[1]

    def _refresh_instance_classes(self) -> None:
        scene = self.habitat_env.current_episode.scene_id
        if scene == self._scene_of_classes:
            return
        table = {}
        for obj in self.habitat_env.sim.semantic_annotations().objects:
            if obj is None or obj.category is None:
                continue
            cls = coco_class_of(obj.category.name())
            if cls is not None:
                table[int(obj.semantic_id)] = cls
        self._instance_class, self._scene_of_classes = table, scene

    def _goal_angle(self) -> float:
        return angle_between_quaternions(_xyzw(self._agent_state().rotation), self._goal_rotation)

    def _potential(self, metrics, angle: float) -> float:
        d = float(metrics["distance_to_goal"])
        if self.cfg.reward == "habitat":
            return d
        return distance_to_view(d, angle, float(self.cfg.success_distance))

    def _observe(self, obs) -> dict:
        out = adapt_observation(obs, self._detections(obs), int(self.cfg.max_detections), self._goal_detections(obs))
        self._last_rgb = out["rgb"]
        return out

    def reset(self, *, seed: int | None = None, options=None):
        super().reset(seed=seed)
        if seed is not None:
            self._rl_env.seed(int(seed))
        obs = unpack_reset(self._env.reset())
        episode = self.habitat_env.current_episode
        metrics = self.habitat_env.get_metrics()
        self._episode = episode
        self._goal_rotation = yaw_quaternion(goal_yaw(episode.episode_id, self.hab.goal_yaw))
        self._steps, self._path_length = 0, 0.0
        self._position = np.asarray(self._agent_state().position, np.float64)
        self._start_distance = float(metrics["distance_to_goal"])
        self._prev_potential = self._potential(metrics, self._goal_angle())
        return self._observe(obs), self._supervise({"distance_to_goal": float(metrics["distance_to_goal"])})

    def step(self, action):
        action = int(action)
        if not self.action_space.contains(action):
            raise ValueError(f"action {action} is outside Discrete({self.action_space.n})")
        obs, _, done, metrics = unpack_step(self._env.step(action))
        self._steps += 1
        position = np.asarray(self._agent_state().position, np.float64)
        self._path_length += path_step(self._position, position)
        self._position = position
        success = bool(metrics.get("success", 0.0))
        angle = self._goal_angle()
        potential = self._potential(metrics, angle)
        reward = step_reward(self.cfg, prev_potential=self._prev_potential, potential=potential,
                             distance=float(metrics["distance_to_goal"]), success=success, angle=angle)
        self._prev_potential = potential
        terminated = action == STOP
        truncated = bool(done and not terminated)
        info = {"distance_to_goal": float(metrics["distance_to_goal"])}
        if terminated or truncated:
            episode = self._episode
            info = final_info(
                metrics, episode_id=episode.episode_id, scene_id=episode.scene_id,
                difficulty=difficulty_of(episode.info or {}, self.split),
                geodesic_distance=self._start_distance, path_length=self._path_length, steps=self._steps)
        return self._observe(obs), reward, terminated, truncated, self._supervise(info)

    def _supervise(self, info: dict) -> dict:
        """``info`` plus the privileged signals of rfsg.envs.supervision, with ``env.supervision``:
        the ShortestPathFollower's action and the goal in the agent frame (MiniWorld's heading
        convention, via rfsg.envs.episodes.quaternion_heading; habitat's x and z are MiniWorld's)."""
        if self.cfg.supervision:
            from rfsg.envs.episodes import quaternion_heading
            from rfsg.envs.supervision import goal_relative

            goal = self._episode.goals[0].position
            distance = float(self.habitat_env.get_metrics()["distance_to_goal"])
            info["expert_action"] = self.oracle_action()
            info["goal_relative"] = goal_relative(
                (self._position[0], self._position[2]), quaternion_heading(_xyzw(self._agent_state().rotation)),
                (goal[0], goal[2]), quaternion_heading(self._goal_rotation), distance, float(self.cfg.stop_label_radius),
                math.radians(self.cfg.stop_label_angle))
        return info

    def oracle_action(self) -> int:
        """Next action of habitat's ShortestPathFollower towards the goal (STOP inside success_distance)."""
        from habitat.tasks.nav.shortest_path_follower import ShortestPathFollower

        if self._follower is None:
            # a radius just inside success_distance, so the follower's STOP is a success
            self._follower = ShortestPathFollower(self.habitat_env.sim, float(self.cfg.success_distance) * 0.9,
                                                  return_one_hot=False)
        action = self._follower.get_next_action(self._episode.goals[0].position)
        return STOP if action is None else int(action)

    def render(self):
        return self._last_rgb

    def close(self):
        self._env.close()


def _xyzw(rotation) -> list[float]:
    """habitat-sim agent rotations are numpy-quaternion (w, x, y, z) objects; lists are [x, y, z, w]."""
    if hasattr(rotation, "w"):
        return [float(rotation.x), float(rotation.y), float(rotation.z), float(rotation.w)]
    return [float(v) for v in rotation]
