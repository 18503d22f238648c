"""The simulator detector: its noise statistics match the configuration; noise-free it is the env's ground truth."""

import dataclasses
import math

import numpy as np
import pytest

from rfsg.detect.simulator import SimulatorDetector
from rfsg.envs.config import EnvConfig

FRAMES = 4000
TRUTH = np.array([[0.20, 0.30, 0.50, 0.70, 1.0, 2.0],
                  [0.55, 0.10, 0.80, 0.40, 1.0, 7.0],
                  [0.30, 0.45, 0.45, 0.90, 1.0, 10.0]], np.float32)
IMAGE = np.zeros((1, 8, 8, 3), np.uint8)


def detector(**noise):
    cfg = dataclasses.replace(EnvConfig(), max_detections=32, **noise)
    return SimulatorDetector(lambda: TRUTH.copy(), cfg, seed=1)


def frames(det):
    return [det(IMAGE) for _ in range(FRAMES)]


def test_noise_free_is_the_truth():
    boxes, counts = detector()(IMAGE)
    assert counts.tolist() == [3] and boxes.shape == (1, 32, 6)
    np.testing.assert_array_equal(boxes[0, :3], TRUTH)


def test_miss_rate():
    kept = sum(int(c[0]) for _, c in frames(detector(det_miss_rate=0.3)))
    p, n = 0.7, FRAMES * len(TRUTH)
    assert abs(kept / n - p) < 4 * math.sqrt(p * (1 - p) / n)


def test_box_jitter_is_a_fraction_of_the_box_size():
    errors = []
    for boxes, counts in frames(detector(det_box_jitter=0.05)):
        assert counts[0] == 3
        got = boxes[0, :3]
        truth = TRUTH[np.argsort(-TRUTH[:, 4], kind="stable")]  # all confidences are 1: order kept
        wh = np.concatenate([truth[:, 2:4] - truth[:, :2]] * 2, axis=1)
        errors.append((got[:, :4] - truth[:, :4]) / wh)
        np.testing.assert_array_equal(got[:, 5], truth[:, 5])
    errors = np.concatenate(errors)  # (3 * FRAMES, 4) standardised edge offsets
    n = errors.size
    assert abs(errors.mean()) < 4 * 0.05 / math.sqrt(n)
    assert abs(errors.std() / 0.05 - 1) < 4 / math.sqrt(2 * n)


def test_confidence_noise_is_half_normal():
    sigma = 0.2
    conf = np.concatenate([b[0, : c[0], 4] for b, c in frames(detector(det_confidence_noise=sigma))])
    assert (conf >= 0.01).all() and (conf <= 1).all()
    mean_gap = sigma * math.sqrt(2 / math.pi)  # E|N(0, sigma)|
    sd_gap = sigma * math.sqrt(1 - 2 / math.pi)
    assert abs((1 - conf).mean() - mean_gap) < 4 * sd_gap / math.sqrt(len(conf))


def test_false_positives_are_poisson_and_uniform():
    rate = 0.7
    extra, fps = [], []
    for boxes, counts in frames(detector(det_false_positives=rate)):
        rows = boxes[0, : counts[0]]
        is_truth = (rows[:, None, :] == TRUTH[None]).all(-1).any(1)
        assert is_truth.sum() == 3
        extra.append(int((~is_truth).sum()))
        fps.append(rows[~is_truth])
    extra, fps = np.array(extra), np.concatenate(fps)
    assert abs(extra.mean() - rate) < 4 * math.sqrt(rate / FRAMES)
    assert abs(extra.var() / rate - 1) < 0.1  # Poisson: variance = mean
    assert ((fps[:, 4] >= 0.25) & (fps[:, 4] <= 1)).all() and abs(fps[:, 4].mean() - 0.625) < 0.02
    assert np.isin(fps[:, 5], np.arange(12)).all() and len(np.unique(fps[:, 5])) == 12  # v1: paintings too
    assert (fps[:, 2:4] > fps[:, :2]).all() and ((fps[:, 2:4] - fps[:, :2]) <= 0.4 + 1e-6).all()


def test_takes_one_view():
    with pytest.raises(ValueError, match="one env's current view"):
        detector()(np.zeros((2, 8, 8, 3), np.uint8))


def test_on_a_live_env_is_the_env_observation():
    from rfsg.envs.imagenav import ImageNavEnv

    env = ImageNavEnv(split="train", resolution=64, seed=5, max_detections=8)
    try:
        det = SimulatorDetector.for_env(env)
        obs, _ = env.reset()
        seen = 0
        for step in range(12):
            boxes, counts = det(obs["rgb"][None])
            assert counts[0] == obs["num_detections"][0]
            np.testing.assert_array_equal(boxes[0], obs["detections"])
            seen += int(counts[0])
            obs, *_ = env.step(2)
        assert seen > 0, "the walk should see some object"
    finally:
        env.close()
