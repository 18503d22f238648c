"""Fill an env's ``detections`` observation from a Detector run on its ``rgb`` frame, and its
``imagegoal_detections`` from the same Detector run on its ``imagegoal`` (once per goal image)."""

from __future__ import annotations

import gymnasium as gym
import numpy as np


class DetectorObservation(gym.ObservationWrapper):
    """Replaces ``detections`` (K, 6) and ``num_detections`` (1,) by ``detector(rgb)``, and
    ``imagegoal_detections`` / ``imagegoal_num_detections`` by ``detector(imagegoal)``; K is the env's.
    The goal is detected again only when its image changes (a new episode's goal)."""

    def __init__(self, env: gym.Env, detector):
        super().__init__(env)
        self.detector = detector
        self.k = env.observation_space["detections"].shape[0]
        if detector.max_detections != self.k:
            raise ValueError(f"detector keeps {detector.max_detections} detections but the env's observation "
                             f"has K={self.k} rows (env.max_detections)")
        self._goal = None  # (goal image, its detections, count) of the last goal seen

    def observation(self, obs: dict) -> dict:
        boxes, counts = self.detector(obs["rgb"][None])
        out = {**obs, "detections": boxes[0], "num_detections": np.asarray(counts[:1], np.int64)}
        if "imagegoal_detections" in obs:
            goal = obs["imagegoal"]
            if self._goal is None or not np.array_equal(self._goal[0], goal):
                g_boxes, g_counts = self.detector(goal[None])
                self._goal = (goal.copy(), g_boxes[0], np.asarray(g_counts[:1], np.int64))
            out["imagegoal_detections"], out["imagegoal_num_detections"] = self._goal[1].copy(), self._goal[2].copy()
        return out
