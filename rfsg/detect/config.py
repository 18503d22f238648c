"""Detector settings (owned by ``rfsg.detect``)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal


@dataclass
class DetectorConfig:
    kind: Literal["simulator", "yolo"] = "simulator"
    """simulator: renderer ground truth with a noise model; yolo: an ultralytics model on the RGB frame."""
    weights: str | None = None
    """Path of a local YOLO .pt file (kind=yolo)."""
    conf_threshold: float = 0.25
    iou_threshold: float = 0.45
