"""Deployment API for a robot: a trained RFSG policy that takes camera frames and returns actions.

    nav = Navigator.from_checkpoint(device="cpu")   # the shipped RFSG agent; or a path to your own
    nav.reset(goal_image)                 # H x W x 3 uint8 picture of where to go
    while (action := nav.act(rgb)) != Navigator.STOP:
        robot.execute(Navigator.ACTIONS[action])

Inputs are checked (shape, dtype, value range) with errors that say how to fix them. Images of
another size are resized (short side to the training resolution, then a centre crop, as the
official ``ResizeCenterCropper``) or rejected, as ``on_size_mismatch`` says. The Navigator keeps
the GRU state, the scene-graph memory and the previous action between calls; ``reset`` clears them.
It steps the policy exactly as ``rfsg eval`` and the training rollouts do, through the fast step
``rfsg.models.fast.FastPolicy`` (the goal image is encoded once per ``reset``; greedy unless
``deterministic=False``).
"""

from __future__ import annotations

from pathlib import Path
from typing import Literal

import numpy as np

ACTIONS = ("STOP", "MOVE_FORWARD", "TURN_LEFT", "TURN_RIGHT", "MOVE_BACKWARD")


class Navigator:
    ACTIONS = ACTIONS
    STOP = 0

    def __init__(self, policy, cfg, device="auto", on_size_mismatch: Literal["resize", "error"] = "resize",
                 deterministic: bool = True, seed: int | None = None):
        from rfsg.config import resolve_device
        from rfsg.eval.agents import PolicyAgent

        if on_size_mismatch not in ("resize", "error"):
            raise ValueError(f"on_size_mismatch must be 'resize' or 'error', got {on_size_mismatch!r}")
        self.cfg = cfg
        self.device = resolve_device(device) if isinstance(device, str) else device
        self.resolution = cfg.env.resolution
        self.max_detections = cfg.env.max_detections
        self.num_actions = cfg.env.num_actions
        self.on_size_mismatch = on_size_mismatch
        self._agent = PolicyAgent(policy.to(self.device), self.device, deterministic,
                                  cfg.seed if seed is None else seed)
        self._goal = None

    @classmethod
    def from_checkpoint(cls, path: str | Path | None = None, device="auto", **kwargs) -> "Navigator":
        """Load a checkpoint written by ``rfsg train`` or ``rfsg snapshot`` (docs/architecture.md,
        Checkpoints); None = the agent shipped in the package (``rfsg demo``'s)."""
        from rfsg.config import resolve_device
        from rfsg.eval.agents import load_policy

        if path is None:
            from rfsg.eval.demo import shipped_checkpoint

            path = shipped_checkpoint()
        dev = resolve_device(device) if isinstance(device, str) else device
        policy, cfg = load_policy(path, dev)
        return cls(policy, cfg, dev, **kwargs)

    @property
    def state(self) -> dict:
        """The recurrent state (GRU hidden state, scene-graph memory and the goal cache), batch of one."""
        return self._agent.state

    def reset(self, goal_image, goal_detections=None) -> None:
        """Start a new episode towards ``goal_image``; clears the recurrent and graph state.

        ``goal_detections``: optional (n, 6) rows for the goal image, in the format of ``act``'s
        ``detections`` (the scene graph's goal node uses them); None means nothing was detected."""
        self._goal = self._image(goal_image, "goal_image")
        self._goal_detections = self._detections(goal_detections)
        self._agent.reset(1)
        self._started = False

    def act(self, rgb, detections=None) -> int:
        """The next action (an index into ``Navigator.ACTIONS``) for the current frame ``rgb``.

        ``detections``: optional (n, 6) array of ``(x1, y1, x2, y2, confidence, class_id)`` with
        box coordinates normalised to [0, 1] (as ``rfsg.detect`` detectors produce); None means
        nothing was detected. More than ``env.max_detections`` rows keeps the most confident.
        """
        if self._goal is None:
            raise RuntimeError("call Navigator.reset(goal_image) before act()")
        obs = {"rgb": self._image(rgb, "rgb")[None], "imagegoal": self._goal[None]}
        obs["detections"], obs["num_detections"] = self._detections(detections)
        obs["imagegoal_detections"], obs["imagegoal_num_detections"] = self._goal_detections
        action = self._agent.act(obs, np.array([not self._started]))
        self._started = True
        return int(action[0])

    def _image(self, image, name: str) -> np.ndarray:
        try:
            import torch

            if isinstance(image, torch.Tensor):
                image = image.detach().cpu().numpy()
        except ImportError:
            pass
        if not isinstance(image, np.ndarray):
            raise TypeError(f"{name} must be a numpy array (H, W, 3), got {type(image).__name__}")
        if image.ndim == 3 and image.shape[0] == 3 and image.shape[-1] != 3:
            raise ValueError(f"{name} has shape {image.shape}, which looks channel-first; "
                             f"pass (H, W, 3), e.g. {name}.transpose(1, 2, 0)")
        if image.ndim == 3 and image.shape[-1] == 4:
            raise ValueError(f"{name} has 4 channels (RGBA?); pass RGB, e.g. {name}[..., :3]")
        if image.ndim != 3 or image.shape[-1] != 3:
            raise ValueError(f"{name} must have shape (H, W, 3), got {image.shape}")
        if image.dtype == np.uint8:
            pass
        elif np.issubdtype(image.dtype, np.floating):
            if not np.isfinite(image).all():
                raise ValueError(f"{name} contains NaN or infinite values")
            lo, hi = float(image.min()), float(image.max())
            if lo < 0.0 or hi > 1.0:
                raise ValueError(f"{name} is {image.dtype} with values in [{lo:g}, {hi:g}]; float images must be "
                                 f"in [0, 1] (or pass uint8 in [0, 255])")
            image = np.round(image * 255.0).astype(np.uint8)
        else:
            raise TypeError(f"{name} must be uint8 in [0, 255] or float in [0, 1], got {image.dtype}")
        h, w = image.shape[:2]
        r = self.resolution
        if (h, w) != (r, r):
            if self.on_size_mismatch == "error":
                raise ValueError(f"{name} is {h}x{w} but the policy was trained on {r}x{r}; resize it, or "
                                 f"create the Navigator with on_size_mismatch='resize'")
            image = resize_center_crop(image, r)
        return image

    def _detections(self, detections):
        K = self.max_detections
        out = np.zeros((1, K, 6), np.float32)
        if detections is None:
            return out, np.zeros((1, 1), np.int64)
        d = np.asarray(detections, dtype=np.float32)
        if d.ndim != 2 or d.shape[1] != 6:
            raise ValueError(f"detections must have shape (n, 6) rows (x1, y1, x2, y2, confidence, class_id), "
                             f"got {d.shape}")
        if not np.isfinite(d).all():
            raise ValueError("detections contain NaN or infinite values")
        if len(d):
            if d[:, :5].min() < 0.0 or d[:, :5].max() > 1.0:
                raise ValueError("detection boxes and confidences must be in [0, 1] (box coordinates normalised "
                                 "by the image width and height)")
            if (d[:, 2] < d[:, 0]).any() or (d[:, 3] < d[:, 1]).any():
                raise ValueError("detection boxes must have x2 >= x1 and y2 >= y1")
            if (d[:, 5] < 0).any() or (d[:, 5] != np.round(d[:, 5])).any():
                raise ValueError("detection class ids (column 5) must be non-negative integers")
        d = d[np.argsort(-d[:, 4], kind="stable")[:K]]
        out[0, :len(d)] = d
        return out, np.array([[len(d)]], np.int64)


def resize_center_crop(image: np.ndarray, size: int) -> np.ndarray:
    """Resize the short side to ``size`` (bilinear) and crop the centre ``size`` x ``size``."""
    from PIL import Image

    h, w = image.shape[:2]
    s = size / min(h, w)
    nh, nw = max(size, round(h * s)), max(size, round(w * s))
    img = np.asarray(Image.fromarray(image).resize((nw, nh), Image.BILINEAR))
    top, left = (nh - size) // 2, (nw - size) // 2
    return np.ascontiguousarray(img[top:top + size, left:left + size])
