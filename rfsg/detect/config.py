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
class EncoderTrainConfig:
    """``rfsg encoder train``: the scene graph's frozen node encoder, trained to tell places apart
    (rfsg.detect.encoder_train). It lives beside the detector's settings because its CLI does."""

    scenes: int = 400
    """Multi-room scenes of the train split to render."""
    pairs_per_scene: int = 32
    """Anchor/partner view pairs per scene (same room, < 1 m, < 45 degrees, as rfsg encoder eval's positives)."""
    seed: int = 0
    """Seed of the poses (the render cache is keyed by it), the init and the batches."""
    init_from: str = ""
    """Start from a node-encoder file or a policy checkpoint's goal stream; empty = seeded random weights."""
    steps: int = 1500
    batch_scenes: int = 8
    """Scenes per batch: the other rooms of the same apartment are the hard negatives."""
    pairs_per_batch_scene: int = 16
    temperature: float = 0.1
    """InfoNCE temperature on the cosine of F_Image."""
    lr: float = 1.0e-3
    """Adam learning rate, cosine-decayed to 0 over the steps."""
    augment_shift: int = 4
    """Random translations of up to this many pixels on both views."""
    val_pairs: int = 400
    """val pairs of rfsg encoder eval's protocol for the held-out ROC-AUC."""
    eval_interval: int = 250
    center_pairs: int = 1000
    """Training pairs whose mean feature and scale go into the file (model.node_center)."""
    threads: int = 0
    """torch threads; 0 = torch's default."""
    cache_dir: str = "runs/encoder_views"
    """Where the rendered views are kept (keyed by their recipe); empty = render every run."""

    def validate(self) -> None:
        if min(self.scenes, self.pairs_per_scene, self.steps, self.batch_scenes, self.pairs_per_batch_scene,
               self.val_pairs, self.eval_interval, self.center_pairs) < 1:
            raise ConfigError("'detector.encoder.*' counts (scenes, pairs_per_scene, steps, batch_scenes, "
                              "pairs_per_batch_scene, val_pairs, eval_interval, center_pairs) must be >= 1")
        if self.batch_scenes < 2:
            raise ConfigError("'detector.encoder.batch_scenes' must be >= 2: the loss needs negatives")
        if self.temperature <= 0 or self.lr <= 0 or self.augment_shift < 0 or self.threads < 0:
            raise ConfigError("'detector.encoder.temperature' and 'lr' must be > 0, 'augment_shift' and "
                              "'threads' >= 0")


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
    encoder: EncoderTrainConfig = field(default_factory=EncoderTrainConfig)
    """``rfsg encoder train`` settings."""

    def validate(self) -> None:
        if not 0.0 <= self.conf_threshold <= 1.0 or not 0.0 <= self.iou_threshold <= 1.0:
            raise ConfigError("'detector.conf_threshold' and 'detector.iou_threshold' must lie in [0, 1]")
        if self.imgsz is not None and (self.imgsz <= 0 or self.imgsz % 32):
            raise ConfigError(f"'detector.imgsz' must be a positive multiple of 32, got {self.imgsz}")
        self.encoder.validate()
