"""The ``simulator`` detector: the renderer's ground-truth boxes through a detector-like noise model.

The boxes come from the instance ids the env's RGB pass writes to the stencil buffer
(``rfsg.envs.detections.boxes_from_ids``: occlusion-aware, visible extent) and the corruption from
``rfsg.envs.detections.apply_noise``, configured by the env section: ``env.det_miss_rate`` (each
true box dropped with this probability), ``env.det_box_jitter``
(each edge moves by N(0, jitter) times the box width/height), ``env.det_confidence_noise`` (true
boxes score 1 - |N(0, sigma)|, clipped to [0.01, 1]) and ``env.det_false_positives`` (a Poisson
number of boxes per frame, uniform centre, sides U(0.05, 0.4), confidence U(0.25, 1), random class).

With ``detector.kind=simulator`` the env fills its ``detections`` observation this way itself; this
class exposes the same path as a ``Detector`` for code that holds a live env (or any other source of
ground truth) rather than its observations.
"""

from __future__ import annotations

from typing import Callable

import numpy as np

from rfsg.detect.base import check_images, pack_detections
from rfsg.envs.config import EnvConfig
from rfsg.envs.scenes import classes_of


class SimulatorDetector:
    """Ground truth from ``ground_truth()`` (rows x1, y1, x2, y2, conf, class) with the env's noise model."""

    def __init__(self, ground_truth: Callable[[], np.ndarray], env_cfg: EnvConfig, seed: int = 0,
                 max_detections: int | None = None):
        self.ground_truth = ground_truth
        self.noise = dict(jitter=env_cfg.det_box_jitter, miss_rate=env_cfg.det_miss_rate,
                          false_positives=env_cfg.det_false_positives,
                          confidence_noise=env_cfg.det_confidence_noise,
                          num_classes=len(classes_of(env_cfg.version)))
        self.max_detections = max_detections or env_cfg.max_detections
        self.rng = np.random.default_rng(seed)

    @classmethod
    def for_env(cls, env, seed: int = 0) -> "SimulatorDetector":
        """The detector of a live ``ImageNavEnv``: the id-pass boxes of its current view."""
        base = env.unwrapped
        return cls(base.ground_truth_boxes, base.cfg, seed)

    def corrupt(self, rows: np.ndarray) -> np.ndarray:
        """One frame's ground-truth rows through the noise model (rows sorted by confidence)."""
        from rfsg.envs.detections import apply_noise

        return apply_noise(np.asarray(rows, np.float32), self.rng, **self.noise)

    def __call__(self, images: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Detections of the current view; ``images`` must be that one view, (1, H, W, 3)."""
        images = check_images(images)
        if len(images) != 1:
            raise ValueError(f"the simulator detector sees one env's current view; got a batch of {len(images)}")
        return pack_detections([self.corrupt(self.ground_truth())[:, :6]], self.max_detections)
