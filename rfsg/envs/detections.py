"""Ground-truth object detections from the renderer, and a detector-like noise model.

The RGB pass itself writes an instance id per pixel into the stencil buffer: each object is drawn
with ``glStencilFunc(GL_ALWAYS, id)`` and ``GL_REPLACE`` on depth pass, walls with id 0, so the
stencil holds the id of the front-most surface and occlusion by walls and other objects comes free
with the depth test. Reading it back is one small transfer per frame instead of a second render.

A box is the pixel extent of an object's visible pixels. Rows are ``(x1, y1, x2, y2, confidence,
class_id)`` with coordinates normalised to [0, 1] (x2, y2 exclusive), ordered by confidence and then
by visible area; class ids index ``rfsg.envs.scenes.CLASSES``.
"""

from __future__ import annotations

import numpy as np

from rfsg.envs.scenes import CLASSES


def boxes_from_ids(ids: np.ndarray, class_ids: np.ndarray, min_pixels: int) -> np.ndarray:
    """(N, 7) rows (x1, y1, x2, y2, 1.0, class_id, pixels), largest first, from an id image.

    ``ids`` (H, W) holds 0 for background and k + 1 for object k; ``class_ids[k]`` is its class."""
    h, w = ids.shape
    flat = ids.ravel()
    nz = np.flatnonzero(flat)
    if len(nz) == 0:
        return np.zeros((0, 7), np.float32)
    lab = flat[nz].astype(np.int64)
    order = np.argsort(lab, kind="stable")
    lab, nz = lab[order], nz[order]
    ys, xs = nz // w, nz % w
    starts = np.flatnonzero(np.r_[True, lab[1:] != lab[:-1]])
    counts = np.diff(np.r_[starts, len(lab)])
    rows = np.stack([
        np.minimum.reduceat(xs, starts) / w, np.minimum.reduceat(ys, starts) / h,
        (np.maximum.reduceat(xs, starts) + 1) / w, (np.maximum.reduceat(ys, starts) + 1) / h,
        np.ones(len(starts)), class_ids[lab[starts] - 1], counts,
    ], axis=1)
    rows = rows[counts >= min_pixels]
    return rows[np.argsort(-rows[:, 6], kind="stable")].astype(np.float32)


def apply_noise(boxes: np.ndarray, rng: np.random.Generator, *, jitter: float, miss_rate: float,
                false_positives: float, confidence_noise: float, num_classes: int = len(CLASSES)) -> np.ndarray:
    """Detector-like corruption of ground-truth rows (x1, y1, x2, y2, conf, class_id): misses, box jitter,
    confidence noise and Poisson false positives of a uniform class among ``num_classes`` (v0's 11 by
    default; v1's env passes 12); returns rows sorted by confidence."""
    out = boxes[:, :6].astype(np.float64)
    if miss_rate > 0:
        out = out[rng.random(len(out)) >= miss_rate]
    if jitter > 0 and len(out):
        wh = np.concatenate([out[:, 2:4] - out[:, 0:2]] * 2, axis=1)
        out[:, :4] += rng.normal(0.0, jitter, size=(len(out), 4)) * wh
        out[:, :4] = np.clip(out[:, :4], 0.0, 1.0)
        out[:, 2:4] = np.maximum(out[:, 2:4], out[:, 0:2] + 1e-3)
        out[:, :4] = np.clip(out[:, :4], 0.0, 1.0)
    if confidence_noise > 0 and len(out):
        out[:, 4] = np.clip(1.0 - np.abs(rng.normal(0.0, confidence_noise, len(out))), 0.01, 1.0)
    n_fp = int(rng.poisson(false_positives)) if false_positives > 0 else 0
    if n_fp:
        size = rng.uniform(0.05, 0.4, size=(n_fp, 2))
        centre = rng.uniform(0.0, 1.0, size=(n_fp, 2))
        fp = np.concatenate([np.clip(centre - size / 2, 0, 1), np.clip(centre + size / 2, 0, 1),
                             rng.uniform(0.25, 1.0, size=(n_fp, 1)), rng.integers(num_classes, size=(n_fp, 1))], axis=1)
        out = np.concatenate([out, fp])
    order = np.argsort(-out[:, 4], kind="stable")
    return out[order].astype(np.float32)


def pack(rows: np.ndarray, k: int) -> tuple[np.ndarray, np.ndarray]:
    """Fixed-size (K, 6) observation and (1,) count from a variable number of rows."""
    det = np.zeros((k, 6), np.float32)
    n = min(len(rows), k)
    det[:n] = rows[:n, :6]
    return det, np.array([n], np.int64)
