"""Fill an env's ``detections`` observation from a Detector run on its ``rgb`` frame."""

from __future__ import annotations

import gymnasium as gym
import numpy as np


class DetectorObservation(gym.ObservationWrapper):
    """Replaces ``detections`` (K, 6) and ``num_detections`` (1,) by ``detector(rgb)``; K is the env's."""

    def __init__(self, env: gym.Env, detector):
        super().__init__(env)
        self.detector = detector
        self.k = env.observation_space["detections"].shape[0]
        if detector.max_detections != self.k:
            raise ValueError(f"detector keeps {detector.max_detections} detections but the env's observation "
                             f"has K={self.k} rows (env.max_detections)")

    def observation(self, obs: dict) -> dict:
        boxes, counts = self.detector(obs["rgb"][None])
        return {**obs, "detections": boxes[0], "num_detections": np.asarray(counts[:1], np.int64)}
