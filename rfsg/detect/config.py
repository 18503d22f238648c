"""Detector settings (owned by ``rfsg.detect``)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal

from rfsg.errors import ConfigError


@dataclass
class DetectorTrainConfig:
    """``rfsg detector train``: render a YOLO dataset from the benchmark's scenes, train from scratch."""

    model: str = "yolov8p.yaml"
    """Model YAML to build with random weights: one in rfsg/data/detectors (yolov8p.yaml: YOLOv8 at half
    YOLOv8n's width) or any ultralytics name (yolov5nu.yaml, yolov8n.yaml, yolo11n.yaml, ...)."""
    train_scenes: int = 200
    """Scenes of the train split to render; the ultralytics "val" set is a further 10% of train scenes."""
    test_scenes: int = 40
    """Scenes of the test split on which mAP50 is reported."""
    views_per_scene: int = 12
    """Random agent poses rendered per scene."""
    epochs: int = 40
    hours: float | None = None
    """Wall-clock budget; when set, ultralytics fits the epoch count (and its LR schedule) to it."""
    batch: int = 64
    imgsz: int = 128
    """Training image size; a multiple of 32. The dataset is rendered at env.resolution."""
    workers: int = 2
    """Dataloader worker processes."""
    out_dir: str = "runs/detector"
    """Dataset, ultralytics run folder and the final weights (``best.pt``) go here."""


@dataclass
class DetectorConfig:
    kind: Literal["simulator", "yolo"] = "simulator"
    """simulator: renderer ground truth with a noise model; yolo: an ultralytics model on the RGB frame."""
    weights: str | None = None
    """Local YOLO .pt (kind=yolo); None takes the shipped weights of env.version:
    rfsg/data/detectors/yolo_miniworld_v1.pt (v1) or yolo_miniworld.pt (v0)."""
    conf_threshold: float = 0.25
    """YOLO confidence threshold (the paper's 0.25)."""
    iou_threshold: float = 0.45
    """YOLO NMS IoU threshold (the paper's 0.45)."""
    imgsz: int | None = None
    """YOLO inference size (multiple of 32); None: the size the weights were trained at."""
    device: str = "cpu"
    """Torch device of the YOLO detector in the env worker processes: "cpu", "cuda", "cuda:1", ..."""
    train: DetectorTrainConfig = field(default_factory=DetectorTrainConfig)
    """``rfsg detector train`` settings."""

    def validate(self) -> None:
        if not 0.0 <= self.conf_threshold <= 1.0 or not 0.0 <= self.iou_threshold <= 1.0:
            raise ConfigError("'detector.conf_threshold' and 'detector.iou_threshold' must lie in [0, 1]")
        if self.imgsz is not None and (self.imgsz <= 0 or self.imgsz % 32):
            raise ConfigError(f"'detector.imgsz' must be a positive multiple of 32, got {self.imgsz}")
