"""What rfsg registers with habitat-lab: the ImageNav-v1 dataset, the goal sensor, MOVE_BACKWARD.

Needs habitat-lab (imported inside ``register_extensions`` so this module imports anywhere).
"""

from __future__ import annotations

from rfsg.envs.habitat.adapter import goal_yaw, yaw_quaternion
from rfsg.envs.habitat.settings import BACKWARD_ACTION_TYPE, GOAL_SENSOR_TYPE


def register_extensions() -> None:
    """Register once per process (habitat's registry is global; re-registering is skipped)."""
    from habitat.core.registry import registry

    if registry.get_dataset("ImageNav-v1") is None:
        registry.register_dataset(name="ImageNav-v1")(_imagenav_dataset_class())
    if registry.get_sensor(GOAL_SENSOR_TYPE) is None:
        registry.register_sensor(name=GOAL_SENSOR_TYPE)(_goal_sensor_class())
    if registry.get_task_action(BACKWARD_ACTION_TYPE) is None:
        registry.register_task_action(name=BACKWARD_ACTION_TYPE)(_backward_action_class())


def _imagenav_dataset_class():
    """FGPrompt's ImageNav-v1 (``R:src/dataset.py``): PointNav-v1 whose goals also have ``views``."""
    import json
    import os
    from typing import List, Optional

    import attr
    from habitat.core.utils import not_none_validator
    from habitat.datasets.pointnav.pointnav_dataset import (
        CONTENT_SCENES_PATH_FIELD,
        DEFAULT_SCENE_PATH_PREFIX,
        PointNavDatasetV1,
    )
    from habitat.tasks.nav.nav import NavigationEpisode, NavigationGoal, ShortestPathPoint

    @attr.s(auto_attribs=True, kw_only=True)
    class NavigationGoalV2(NavigationGoal):
        position: List[float] = attr.ib(default=None, validator=not_none_validator)
        radius: Optional[float] = None
        views: Optional[List[float]] = None

    class ImageNavDatasetV1(PointNavDatasetV1):
        def from_json(self, json_str: str, scenes_dir: Optional[str] = None) -> None:
            deserialized = json.loads(json_str)
            if CONTENT_SCENES_PATH_FIELD in deserialized:
                self.content_scenes_path = deserialized[CONTENT_SCENES_PATH_FIELD]
            for raw in deserialized["episodes"]:
                episode = NavigationEpisode(**raw)
                episode.episode_id = str(episode.episode_id)
                if scenes_dir is not None:
                    if episode.scene_id.startswith(DEFAULT_SCENE_PATH_PREFIX):
                        episode.scene_id = episode.scene_id[len(DEFAULT_SCENE_PATH_PREFIX):]
                    episode.scene_id = os.path.join(scenes_dir, episode.scene_id)
                episode.goals = [NavigationGoalV2(**g) for g in episode.goals]
                if episode.shortest_paths is not None:
                    for path in episode.shortest_paths:
                        for i, point in enumerate(path):
                            path[i] = ShortestPathPoint(**point)
                self.episodes.append(episode)

    return ImageNavDatasetV1


def _goal_sensor_class():
    """habitat's ImageGoalSensor with the heading from ``goal_yaw(..., "stable")``.

    The python_hash rule is habitat's own ImageGoalSensor, used unchanged (see settings.py).
    """
    import numpy as np
    from habitat.tasks.nav.nav import ImageGoalSensor

    class RFSGImageGoalSensor(ImageGoalSensor):
        def _get_pointnav_episode_image_goal(self, episode):
            rotation = yaw_quaternion(goal_yaw(episode.episode_id, "stable"))
            episode.goals[0].rotation = rotation
            position = np.asarray(episode.goals[0].position, dtype=np.float32).tolist()
            return self._sim.get_observations_at(position=position, rotation=rotation)[self._rgb_sensor_uuid]

    return RFSGImageGoalSensor


def _backward_action_class():
    """MOVE_BACKWARD (the paper's fifth action). habitat-sim's agent has only the four habitat actions,
    so this moves the agent ``forward_step_size`` along +z of its own frame (forward is -z) through the
    navmesh, sliding or stopping as ``allow_sliding`` says, and flags a collision the way habitat's
    velocity action does, so the Collisions measure counts it."""
    import numpy as np
    from habitat.core.embodied_task import SimulatorTaskAction
    from habitat.utils.geometry_utils import quaternion_rotate_vector

    class RFSGMoveBackwardAction(SimulatorTaskAction):
        def _get_uuid(self, *args, **kwargs) -> str:
            return "move_backward"

        def step(self, *args, **kwargs):
            sim = self._sim
            state = sim.get_agent_state()
            start = np.asarray(state.position, dtype=np.float64)
            step = float(sim.habitat_config.forward_step_size)
            target = start + quaternion_rotate_vector(state.rotation, np.array([0.0, 0.0, step]))
            allow_sliding = bool(sim.habitat_config.habitat_sim_v0.allow_sliding)
            move = sim.pathfinder.try_step if allow_sliding else sim.pathfinder.try_step_no_sliding
            end = np.asarray(move(start, target), dtype=np.float64)
            # moved less than asked: blocked (habitat's test, with its tolerance)
            collided = float(np.sum((end - start) ** 2)) + 1e-5 < float(np.sum((target - start) ** 2))
            sim.set_agent_state(end.tolist(), state.rotation, reset_sensors=False)
            obs = sim.get_observations_at()
            sim._prev_sim_obs["collided"] = collided
            return obs

    return RFSGMoveBackwardAction
