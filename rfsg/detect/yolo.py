"""The ``yolo`` detector: an ultralytics YOLO (v5u, v8, v11 families) on the RGB frame.

The paper extracts its instances with YOLOv5 (Fig. 4, Eq. 11) and filters them with confidence 0.25
and NMS IoU 0.45, as does the official code. Unlike the official code, which feeds YOLO the
RunningMeanAndVar-normalised tensor, this runs on the raw RGB frame in [0, 1], the input YOLO was
trained on, and it runs the whole batch in one forward pass on any device.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from rfsg.detect.base import check_images, pack_detections

_DETECTORS = Path(__file__).resolve().parent.parent / "data" / "detectors"
SHIPPED_WEIGHTS = {"v0": _DETECTORS / "yolo_miniworld.pt", "v1": _DETECTORS / "yolo_miniworld_v1.pt"}
"""Per benchmark version, the weights ``rfsg detector train`` made on its scenes (docs/detection.md):
v1's add the ``painting`` class."""


def missing_weights_error(path: Path) -> FileNotFoundError:
    return FileNotFoundError(
        f"YOLO weights not found: {path}. Make them with `rfsg detector train` (renders a dataset from "
        "the embedded benchmark and trains a YOLO from scratch, writing runs/detector/best.pt), then pass "
        "detector.weights=PATH; or point detector.weights at any local YOLOv5u/v8/v11 detection .pt."
    )


class YoloDetector:
    """Batched YOLO inference with the paper's thresholds; class ids are the model's own."""

    def __init__(
        self,
        weights: str | Path | None = None,
        device="cpu",
        conf_threshold: float = 0.25,
        iou_threshold: float = 0.45,
        max_detections: int = 16,
        imgsz: int | None = None,
        version: str = "v1",
    ):
        """``weights=None`` takes the shipped weights of benchmark ``version``."""
        import torch

        from rfsg.detect.ultralytics_offline import import_ultralytics

        import_ultralytics()
        from ultralytics.nn.tasks import load_checkpoint

        path = Path(weights) if weights is not None else SHIPPED_WEIGHTS[version]
        if not path.is_file():
            raise missing_weights_error(path)
        self.device = torch.device(device)
        model, ckpt = load_checkpoint(path, device=self.device, fuse=True)
        if getattr(model, "task", "detect") != "detect":
            raise ValueError(f"{path} is a YOLO '{model.task}' model; the detector needs a detection model")
        self.model = model.float().eval()
        self.names: dict[int, str] = dict(model.names)
        self.end2end = bool(getattr(model.model[-1], "end2end", False))
        self.imgsz = int(imgsz or model.args.get("imgsz") or 0) or None
        self.conf_threshold = conf_threshold
        self.iou_threshold = iou_threshold
        self.max_detections = max_detections

    def raw(self, images: np.ndarray):
        """The network's output before NMS, (B, 4 + num_classes, anchors) boxes in xywh pixels."""
        import torch
        import torch.nn.functional as F

        x = torch.from_numpy(np.ascontiguousarray(check_images(images))).to(self.device)
        x = x.permute(0, 3, 1, 2).float().div_(255.0)
        size = self.imgsz or max(32, round(x.shape[-1] / 32) * 32)
        if x.shape[-2:] != (size, size):
            # Boxes come out normalised, so a plain (not letterboxed) resize maps them back exactly.
            x = F.interpolate(x, size=(size, size), mode="bilinear", align_corners=False)
        with torch.inference_mode():
            out = self.model(x)
        return (out[0] if isinstance(out, (list, tuple)) else out), size

    def __call__(self, images: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        from ultralytics.utils.nms import non_max_suppression

        pred, size = self.raw(images)
        kept = non_max_suppression(
            pred,
            conf_thres=self.conf_threshold,
            iou_thres=self.iou_threshold,
            max_det=self.max_detections,
            nc=len(self.names),
            end2end=self.end2end,
        )
        rows = []
        for det in kept:
            det = det[:, :6].float().cpu().numpy()
            det[:, :4] = np.clip(det[:, :4] / size, 0.0, 1.0)
            rows.append(det)
        return pack_detections(rows, self.max_detections)
