"""The scene graph runs on a real env with both detectors, and the detections it gets matter."""

import numpy as np
import pytest
import torch

from rfsg.config import load_config
from rfsg.detect import wrap_env
from rfsg.models import build_policy

K = 16


def run_policy(env, steps=6):
    """Step ``env`` with the policy's actions; return the values and those with detections zeroed."""
    cfg = load_config(None, ["env.resolution=64", "env.num_actions=5", "device=cpu", "model.scene_graph=true",
                             f"env.max_detections={K}"])
    torch.manual_seed(0)
    policy = build_policy(cfg, device="cpu").eval()
    state = policy.initial_state(1, "cpu")
    blind_state = policy.initial_state(1, "cpu")
    prev, masks = torch.zeros(1, 1, dtype=torch.long), torch.zeros(1, 1)
    obs, _ = env.reset(seed=3)
    values, blind, seen = [], [], 0
    for _ in range(steps):
        batch = {k: torch.from_numpy(np.asarray(v))[None] for k, v in obs.items()}
        seen += int(batch["num_detections"].sum())
        no_det = {**batch, "detections": torch.zeros_like(batch["detections"]),
                  "num_detections": torch.zeros_like(batch["num_detections"])}
        with torch.no_grad():
            value, action, _, state = policy.act(batch, state, prev, masks, deterministic=True)
            blind_value, _, _, blind_state = policy.act(no_det, blind_state, prev, masks, deterministic=True)
        values.append(float(value))
        blind.append(float(blind_value))
        prev, masks = action, torch.ones(1, 1)
        obs, *_ = env.step(int(action) if int(action) != 0 else 2)  # keep walking
    return np.array(values), np.array(blind), seen


def imagenav(**kw):
    from rfsg.envs.imagenav import ImageNavEnv

    return ImageNavEnv(split="train", resolution=64, max_detections=K, **kw)


def test_scene_graph_with_the_simulator_detector():
    cfg = load_config(None, ["detector.kind=simulator"]).detector
    env = wrap_env(imagenav(), cfg)
    try:
        values, blind, seen = run_policy(env)
    finally:
        env.close()
    assert seen > 0 and np.isfinite(values).all()
    assert np.abs(values - blind).max() > 0, "the detections should reach the value through the scene graph"


@pytest.mark.yolo
def test_scene_graph_with_the_yolo_detector(tmp_path):
    pytest.importorskip("ultralytics", reason="needs the yolo extra (make install-yolo builds .venv-yolo)")
    from tests.detect.test_yolo import random_yolo

    weights = random_yolo(tmp_path / "m.pt", nc=11, imgsz=64)
    cfg = load_config(None, ["detector.kind=yolo", f"detector.weights={weights}", "detector.conf_threshold=0.05"])
    env = wrap_env(imagenav(detections=False), cfg.detector)
    try:
        obs, _ = env.reset(seed=3)
        boxes, counts = env.detector(obs["rgb"][None])
        np.testing.assert_array_equal(obs["detections"], boxes[0])
        assert obs["num_detections"].tolist() == [counts[0]] and obs["detections"].shape == (K, 6)
        values, blind, seen = run_policy(env)
    finally:
        env.close()
    assert seen > 0 and np.isfinite(values).all()
    assert np.abs(values - blind).max() > 0


@pytest.mark.yolo
def test_vector_env_workers_run_the_yolo_detector(tmp_path):
    pytest.importorskip("ultralytics", reason="needs the yolo extra (make install-yolo builds .venv-yolo)")
    from rfsg.detect.yolo import YoloDetector
    from rfsg.envs.vector import make_vector_env
    from tests.detect.test_yolo import random_yolo

    weights = random_yolo(tmp_path / "m.pt", nc=11, imgsz=64)
    cfg = load_config(None, ["env.resolution=64", f"env.max_detections={K}", "detector.kind=yolo",
                             f"detector.weights={weights}", "detector.conf_threshold=0.05"])
    envs = make_vector_env(cfg.env, 1, seed=7, detector_cfg=cfg.detector)
    try:
        obs, _ = envs.reset(seed=7)
        obs, *_ = envs.step(np.array([2]))
    finally:
        envs.close()
    boxes, counts = YoloDetector(weights, max_detections=K, conf_threshold=0.05)(obs["rgb"])
    assert counts[0] > 0
    np.testing.assert_allclose(obs["detections"], boxes, atol=1e-5)
    assert obs["num_detections"].tolist() == [[counts[0]]]


class BrightQuadrants:
    """A small image detector: one box per image quadrant whose mean brightness exceeds 100, with that
    mean / 255 as confidence and the quadrant index as class. Counts the images it sees."""

    max_detections = K

    def __init__(self):
        self.images = 0

    def __call__(self, images):
        from rfsg.detect.base import check_images, pack_detections

        images = check_images(images)
        self.images += len(images)
        per_image = []
        for img in images:
            h, w = img.shape[:2]
            rows = []
            for q, (y, x) in enumerate(((0, 0), (0, 1), (1, 0), (1, 1))):
                mean = img[y * h // 2:(y + 1) * h // 2, x * w // 2:(x + 1) * w // 2].mean()
                if mean > 100:
                    rows.append([x / 2, y / 2, (x + 1) / 2, (y + 1) / 2, mean / 255, q])
            per_image.append(np.asarray(rows, np.float32).reshape(-1, 6))
        return pack_detections(per_image, K)


def test_detector_wrapper_fills_the_goal_detections_once_per_goal():
    from rfsg.detect.wrapper import DetectorObservation

    detector = BrightQuadrants()
    env = DetectorObservation(imagenav(detections=False), detector)
    try:
        seen = 0
        for seed in range(3):
            obs, _ = env.reset(seed=seed)
            boxes, counts = BrightQuadrants()(obs["imagegoal"][None])
            for _ in range(4):
                np.testing.assert_array_equal(obs["imagegoal_detections"], boxes[0])
                assert obs["imagegoal_num_detections"].tolist() == [counts[0]]
                assert env.observation_space.contains(obs)
                obs, *_ = env.step(2)
            seen += counts[0]
        assert seen > 0
        assert detector.images == 3 * 5 + 3  # every frame (reset + 4 steps) and each episode's goal once
    finally:
        env.close()
