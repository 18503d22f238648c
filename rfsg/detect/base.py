"""The Detector interface: images in, a fixed-size array of detections out.

Whatever fills the env's ``detections`` observation (the renderer's ground truth, a YOLO) speaks this
format, so the scene graph (paper Eqs. 11-12: O_loc, O_class, O_conf) never knows which one ran.
"""

from __future__ import annotations

from typing import Protocol, Sequence

import numpy as np

ROW = 6
"""Columns of a detection row: x1, y1, x2, y2 (normalised to [0, 1]), confidence, class id."""


class Detector(Protocol):
    max_detections: int
    """K: the width of the returned array; only the K most confident detections are kept."""

    def __call__(self, images: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``images`` uint8 (B, H, W, 3) RGB -> ``detections`` float32 (B, K, 6), ``counts`` int64 (B,).

        Rows past ``counts[b]`` are zero; rows are sorted by confidence, highest first.
        """
        ...


def pack_detections(per_image: Sequence[np.ndarray], max_detections: int) -> tuple[np.ndarray, np.ndarray]:
    """Stack variable-length (n_b, 6) arrays into the (B, K, 6) + counts format.

    Each image keeps its ``max_detections`` most confident rows; a stable sort keeps the input order
    of equally confident rows, so the result is deterministic.
    """
    out = np.zeros((len(per_image), max_detections, ROW), dtype=np.float32)
    counts = np.zeros(len(per_image), dtype=np.int64)
    for b, rows in enumerate(per_image):
        rows = np.asarray(rows, dtype=np.float32).reshape(-1, ROW)
        order = np.argsort(-rows[:, 4], kind="stable")[:max_detections]
        out[b, : len(order)] = rows[order]
        counts[b] = len(order)
    return out, counts


def check_images(images: np.ndarray) -> np.ndarray:
    """Raise a clear error unless ``images`` is uint8 (B, H, W, 3)."""
    images = np.asarray(images)
    if images.dtype != np.uint8 or images.ndim != 4 or images.shape[-1] != 3:
        raise ValueError(
            f"a detector takes uint8 RGB images of shape (B, H, W, 3); got {images.dtype} {images.shape}"
        )
    return images
