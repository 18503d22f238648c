"""Render a YOLO-format detection dataset from the embedded benchmark's scenes.

Labels are the renderer's ground-truth boxes (the env's ``detections`` observation with the noise
model off): the visible extent of each object from the instance-id pass, so occluded objects get no
box. Views are the start poses of sampled episodes and a few random actions after each, the frames an
agent actually sees. Layout (ultralytics' own):

    root/images/{train,val,test}/*.png   root/labels/{train,val,test}/*.txt   root/data.yaml

with one ``class x_centre y_centre width height`` line (normalised) per box. Train, val and test come
from the benchmark's train, val and test scene splits, so the test mAP is measured on unseen scenes.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import yaml

from rfsg.envs.config import EnvConfig

STEPS_PER_START = 2
"""Random actions taken after each episode start; each gives one more view."""


def label_lines(detections: np.ndarray, count: int) -> list[str]:
    """YOLO label lines for the first ``count`` rows (x1, y1, x2, y2, conf, class) of ``detections``."""
    lines = []
    for x1, y1, x2, y2, _, cls in detections[:count]:
        lines.append(f"{int(cls)} {(x1 + x2) / 2:.6f} {(y1 + y2) / 2:.6f} {x2 - x1:.6f} {y2 - y1:.6f}")
    return lines


def ground_truth_config(env_cfg: EnvConfig, split: str, num_scenes: int, views_per_scene: int) -> EnvConfig:
    """``env_cfg`` with detections on and noise off, drawing from the first ``num_scenes`` of ``split``."""
    return dataclasses.replace(
        env_cfg, split=split, num_scenes=num_scenes, detections=True, det_box_jitter=0.0, det_miss_rate=0.0,
        det_false_positives=0.0, det_confidence_noise=0.0, max_detections=max(env_cfg.max_detections, 64),
        scene_repeat=max(1, views_per_scene // (STEPS_PER_START + 1)),
    )


def render_split(env_cfg: EnvConfig, split: str, num_scenes: int, views_per_scene: int, root: Path, subset: str,
                 seed: int) -> int:
    """Write ``num_scenes * views_per_scene`` labelled views of ``split`` under ``root``; return the count."""
    from rfsg.envs.imagenav import ImageNavEnv
    from PIL import Image

    cfg = ground_truth_config(env_cfg, split, num_scenes, views_per_scene)
    images, labels = root / "images" / subset, root / "labels" / subset
    images.mkdir(parents=True, exist_ok=True)
    labels.mkdir(parents=True, exist_ok=True)
    env = ImageNavEnv(config=cfg)
    rng = np.random.default_rng(seed)
    moves = np.arange(1, cfg.num_actions)  # anything but STOP, so the episode goes on
    total, want = 0, num_scenes * views_per_scene
    try:
        obs, _ = env.reset(seed=seed)
        while total < want:
            for step in range(STEPS_PER_START + 1):
                name = f"{split}_{total:06d}"
                Image.fromarray(obs["rgb"]).save(images / f"{name}.png")
                lines = label_lines(obs["detections"], int(obs["num_detections"][0]))
                (labels / f"{name}.txt").write_text("".join(line + "\n" for line in lines))
                total += 1
                if total == want:
                    break
                if step < STEPS_PER_START:
                    obs, _, terminated, truncated, _ = env.step(int(rng.choice(moves)))
                    if terminated or truncated:
                        break
            obs, _ = env.reset()
    finally:
        env.close()
    return total


def render_dataset(env_cfg: EnvConfig, root: str | Path, *, train_scenes: int, test_scenes: int,
                   views_per_scene: int, seed: int = 0) -> Path:
    """Render train (train split), val (val split, a tenth the size) and test (test split); return data.yaml.
    The class names are ``env_cfg.version``'s: v1 adds ``painting``."""
    from rfsg.envs.scenes import classes_of

    root = Path(root)
    counts = {
        "train": render_split(env_cfg, "train", train_scenes, views_per_scene, root, "train", seed),
        "val": render_split(env_cfg, "val", max(1, train_scenes // 10), views_per_scene, root, "val", seed + 1),
        "test": render_split(env_cfg, "test", test_scenes, views_per_scene, root, "test", seed + 2),
    }
    data = {
        "path": str(root.resolve()),
        "train": "images/train",
        "val": "images/val",
        "test": "images/test",
        "names": dict(enumerate(classes_of(env_cfg.version))),
        "rfsg_counts": counts,
    }
    path = root / "data.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path
