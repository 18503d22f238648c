"""Observation/info adapter: pure functions on habitat-style observation and metric dicts."""

import math

import numpy as np
import pytest

from rfsg.envs.config import EnvConfig
from rfsg.envs.habitat.adapter import (
    adapt_observation,
    angle_between_quaternions,
    coco_class_of,
    difficulty_of,
    final_info,
    goal_yaw,
    pad_detections,
    path_step,
    semantic_detections,
    step_reward,
    unpack_reset,
    unpack_step,
    yaw_quaternion,
)


def test_adapt_observation_contract():
    rng = np.random.default_rng(0)
    hab = {
        "rgb": rng.integers(0, 256, (8, 8, 4), dtype=np.uint8),  # habitat-sim RGBA before the sensor strips it
        "imagegoal": rng.integers(0, 256, (8, 8, 3), dtype=np.uint8),
        "semantic": np.zeros((8, 8, 1), np.int32),
    }
    rows = np.array([[0.1, 0.2, 0.3, 0.4, 0.9, 56], [0.5, 0.5, 1.0, 1.0, 0.5, 62]], np.float32)
    obs = adapt_observation(hab, rows, max_detections=3)
    assert set(obs) == {"rgb", "imagegoal", "detections", "num_detections", "imagegoal_detections",
                        "imagegoal_num_detections"}
    assert obs["imagegoal_num_detections"].tolist() == [0] and not obs["imagegoal_detections"].any()
    assert obs["rgb"].shape == (8, 8, 3) and obs["rgb"].dtype == np.uint8
    np.testing.assert_array_equal(obs["rgb"], hab["rgb"][..., :3])
    np.testing.assert_array_equal(obs["imagegoal"], hab["imagegoal"])
    assert obs["detections"].shape == (3, 6) and obs["detections"].dtype == np.float32
    np.testing.assert_array_equal(obs["detections"][:2], rows)
    assert not obs["detections"][2].any()
    assert obs["num_detections"].dtype == np.int64 and obs["num_detections"].tolist() == [2]
    goal = adapt_observation(hab, rows, max_detections=3, goal_detections=rows[1:])
    np.testing.assert_array_equal(goal["imagegoal_detections"], np.concatenate([rows[1:], np.zeros((2, 6))]))
    assert goal["imagegoal_num_detections"].dtype == np.int64 and goal["imagegoal_num_detections"].tolist() == [1]
    np.testing.assert_array_equal(goal["detections"], obs["detections"])
    with pytest.raises(KeyError, match=r"lacks \['imagegoal'\]"):
        adapt_observation({"rgb": hab["rgb"]}, rows, 3)


def test_pad_detections_truncates_to_k():
    rows = np.arange(30, dtype=np.float32).reshape(5, 6)
    dets, n = pad_detections(rows, 2)
    np.testing.assert_array_equal(dets, rows[:2])
    assert n.tolist() == [2]
    dets, n = pad_detections(np.zeros((0, 6)), 4)
    assert dets.shape == (4, 6) and n.tolist() == [0]


def test_semantic_detections_boxes_by_hand():
    sem = np.zeros((4, 8, 1), np.int32)  # H=4, W=8
    sem[1:3, 2:5] = 7      # 6 px chair
    sem[0, 7] = 9          # 1 px tv
    sem[3, 0:8] = 3        # 8 px wall (no COCO class)
    sem[0, 0:2] = 11       # 2 px couch
    table = {7: 56, 9: 62, 11: 57}
    rows = semantic_detections(sem, table, max_detections=10, min_pixels=1)
    expected = np.array([
        [2 / 8, 1 / 4, 5 / 8, 3 / 4, 1.0, 56],   # largest first
        [0 / 8, 0 / 4, 2 / 8, 1 / 4, 1.0, 57],
        [7 / 8, 0 / 4, 8 / 8, 1 / 4, 1.0, 62],
    ], np.float32)
    np.testing.assert_allclose(rows, expected)
    assert semantic_detections(sem, table, max_detections=1).shape == (1, 6)
    only_big = semantic_detections(sem, table, max_detections=10, min_pixels=2)
    assert only_big[:, 5].tolist() == [56, 57]
    assert semantic_detections(np.zeros((2, 2, 1), np.int32), table, 5).shape == (0, 6)


def test_coco_names_and_synonyms():
    assert coco_class_of("chair") == 56 and coco_class_of("Sofa") == 57 and coco_class_of("tv_monitor") == 62
    assert coco_class_of("dining table") == 60 and coco_class_of("table") == 60
    assert coco_class_of("wall") is None and coco_class_of("ceiling") is None


def test_goal_yaw_rules():
    a = goal_yaw("42", "stable")
    assert a == goal_yaw("42", "stable") and 0 <= a < 2 * math.pi
    # habitat's rule, written out: RandomState(abs(hash(id)) % 2**32).uniform(0, 2 pi)
    expected = np.random.RandomState(abs(hash("42")) % (2**32)).uniform(0, 2 * np.pi)
    assert goal_yaw("42", "python_hash") == expected
    # ints hash to themselves, so integer ids were reproducible in the official code
    assert goal_yaw(7, "python_hash") == np.random.RandomState(7).uniform(0, 2 * np.pi)
    with pytest.raises(ValueError, match="stable or python_hash"):
        goal_yaw("1", "crc")


def test_quaternion_angle():
    q0 = yaw_quaternion(0.0)
    assert q0 == [0.0, 0.0, 0.0, 1.0]
    for yaw in (0.3, 1.0, 2.5, 3.0):
        assert angle_between_quaternions(q0, yaw_quaternion(yaw)) == pytest.approx(yaw)
        assert angle_between_quaternions(yaw_quaternion(yaw), yaw_quaternion(yaw + 0.4)) == pytest.approx(0.4)
    # q and -q are the same rotation
    assert angle_between_quaternions(yaw_quaternion(1.0), [-v for v in yaw_quaternion(1.0)]) == pytest.approx(0.0, abs=1e-7)
    # beyond pi the short way round is taken
    assert angle_between_quaternions(q0, yaw_quaternion(2 * math.pi - 0.5)) == pytest.approx(0.5)


def test_reward_path_and_info():
    cfg = EnvConfig(reward="habitat")
    assert step_reward(cfg, prev_potential=3.0, potential=2.75, distance=2.75, success=False, angle=0.0) == pytest.approx(0.24)
    assert step_reward(cfg, prev_potential=3.0, potential=2.75, distance=0.5, success=True, angle=3.0) == pytest.approx(2.74)
    cfg = EnvConfig(reward="distance_to_view")  # w = 0.5, 25 degrees
    far, near = 1.2 + math.pi, 0.9 + 0.2
    assert step_reward(cfg, prev_potential=far, potential=near, distance=0.9, success=True, angle=0.2) == pytest.approx(
        -0.01 + far - near + 2.5)
    assert step_reward(cfg, prev_potential=far, potential=near, distance=0.9, success=True, angle=math.radians(40)) == pytest.approx(
        -0.01 + far - near + 2.5 * 0.5)
    assert step_reward(cfg, prev_potential=far, potential=near, distance=0.9, success=False, angle=0.2) == pytest.approx(-0.01 + far - near)
    cfg.official_view_match_bug = True
    assert step_reward(cfg, prev_potential=far, potential=near, distance=0.9, success=True, angle=0.2) == pytest.approx(-0.01 + far - near)
    assert path_step([0, 0, 0], [0.3, 0.0, 0.4]) == pytest.approx(0.5)
    metrics = {"distance_to_goal": 0.7, "success": 1.0, "spl": 0.8, "soft_spl": 0.75,
               "collisions": {"count": 3, "is_collision": False}, "distance_to_goal_reward": 0.1}
    info = final_info(metrics, episode_id="5", scene_id="gibson/Cantwell.glb", difficulty="easy",
                      geodesic_distance=4.0, path_length=5.0, steps=20)
    assert info == {"distance_to_goal": 0.7, "success": 1.0, "spl": 0.8, "soft_spl": 0.75, "path_length": 5.0,
                    "collisions": 3, "steps": 20, "episode_id": "5", "scene_id": "gibson/Cantwell.glb",
                    "difficulty": "easy", "geodesic_distance": 4.0}
    assert difficulty_of({}, "val_hard") == "hard" and difficulty_of({"difficulty": "medium"}, "val_hard") == "medium"
    assert difficulty_of({}, "val") == ""


def test_gym_api_variants():
    assert unpack_step(({"o": 1}, 0.5, True, {"m": 1})) == ({"o": 1}, 0.5, True, {"m": 1})
    assert unpack_step(({"o": 1}, 0.5, False, True, {"m": 1})) == ({"o": 1}, 0.5, True, {"m": 1})
    assert unpack_reset(({"o": 1}, {})) == {"o": 1} and unpack_reset({"o": 1}) == {"o": 1}


def test_habitat_env_runs_the_detector_on_each_new_goal_image():
    """``HabitatImageNavEnv._goal_detections`` without a simulator (the method reads only its detector)."""
    from rfsg.envs.habitat.env import HabitatImageNavEnv
    from tests.detect.test_scene_graph_detectors import BrightQuadrants

    env = object.__new__(HabitatImageNavEnv)
    env.detector, env.semantic, env._goal_seen = BrightQuadrants(), False, None
    goal = np.zeros((8, 8, 3), np.uint8)
    goal[:4, 4:] = 200  # the top-right quadrant is bright
    for _ in range(3):
        rows = env._goal_detections({"imagegoal": goal, "rgb": goal})
        np.testing.assert_allclose(rows, [[0.5, 0.0, 1.0, 0.5, 200 / 255, 1]], rtol=1e-6)
    assert env.detector.images == 1
    goal2 = np.full((8, 8, 3), 150, np.uint8)
    assert len(env._goal_detections({"imagegoal": goal2})) == 4 and env.detector.images == 2
    env.semantic = True  # semantic boxes come from the agent's view only: none for the goal
    assert env._goal_detections({"imagegoal": goal}).shape == (0, 6)
