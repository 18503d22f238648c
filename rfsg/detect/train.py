"""``rfsg detector train``: a YOLO trained from scratch on the embedded benchmark, offline.

The official code needs a ``yolov5s-seg.pt`` it never ships, and COCO classes barely overlap
MiniWorld's objects anyway. Here the detector is reproducible from the repository: the dataset is
rendered from the benchmark (``rfsg.detect.dataset``), the network is built from an ultralytics YAML
with random weights (no pretrained download), and mAP50 is measured on the test split's scenes.
"""

from __future__ import annotations

import json
import shutil
import time
from pathlib import Path

from rfsg.detect.config import DetectorTrainConfig
from rfsg.envs.config import EnvConfig


def ultralytics_device(device) -> str:
    """torch device -> ultralytics' device string ("cpu", "0", "1", ...)."""
    import torch

    device = torch.device(device)
    if device.type == "cuda":
        return str(device.index or 0)
    return device.type


def model_yaml(name: str) -> str | Path:
    """A model YAML shipped in rfsg/data/detectors, else the name as given (an ultralytics YAML or a path)."""
    shipped = Path(__file__).resolve().parent.parent / "data" / "detectors" / name
    return shipped if shipped.is_file() else name


def train_yolo(data_yaml: str | Path, cfg: DetectorTrainConfig, out_dir: str | Path, *, device="cpu",
               seed: int = 0) -> Path:
    """Train ``cfg.model`` from random weights on ``data_yaml``; return the path of the best weights."""
    from rfsg.detect.ultralytics_offline import import_ultralytics

    import_ultralytics()
    from ultralytics import YOLO

    out_dir = Path(out_dir).resolve()
    model = YOLO(str(model_yaml(cfg.model)), task="detect")
    model.train(
        data=str(data_yaml), epochs=cfg.epochs, batch=cfg.batch, imgsz=cfg.imgsz, device=ultralytics_device(device),
        workers=cfg.workers, seed=seed, time=cfg.hours, deterministic=True, pretrained=False,
        # amp=True would first download yolo26n.pt to check AMP; plots would want a font download.
        amp=False, plots=False, project=str(out_dir), name="yolo", exist_ok=True, verbose=False,
    )
    best = out_dir / "yolo" / "weights" / "best.pt"
    if not best.is_file():
        raise RuntimeError(f"ultralytics finished without writing {best}")
    return best


def evaluate_yolo(weights: str | Path, data_yaml: str | Path, *, split: str = "test", imgsz: int = 128,
                  batch: int = 32, device="cpu", conf: float = 0.001, iou: float = 0.45) -> dict:
    """COCO-style box metrics of ``weights`` on ``split``: mAP50, mAP50-95, precision, recall, and
    AP50 of each class present in the split."""
    from rfsg.detect.ultralytics_offline import import_ultralytics

    import_ultralytics()
    from ultralytics import YOLO

    metrics = YOLO(str(weights), task="detect").val(
        data=str(data_yaml), split=split, imgsz=imgsz, batch=batch, device=ultralytics_device(device), conf=conf,
        iou=iou, plots=False, verbose=False, project=str(Path(weights).resolve().parent), name=f"val_{split}",
        exist_ok=True,
    )
    box = metrics.box
    names = metrics.names
    return {"map50": float(box.map50), "map50_95": float(box.map), "precision": float(box.mp),
            "recall": float(box.mr),
            "map50_by_class": {names[int(c)]: float(ap) for c, ap in zip(box.ap_class_index, box.ap50)}}


def render_in_subprocess(env_cfg: EnvConfig, cfg: DetectorTrainConfig, root: Path, seed: int) -> Path:
    """Render the dataset in a fresh process: once Mesa's llvmpipe is loaded, the import of
    torch._inductor that ultralytics triggers (deterministic training) segfaults on a second LLVM."""
    import multiprocessing as mp

    from rfsg.detect.dataset import render_dataset

    kwargs = dict(train_scenes=cfg.train_scenes, test_scenes=cfg.test_scenes, views_per_scene=cfg.views_per_scene,
                  seed=seed)
    with mp.get_context("spawn").Pool(1) as pool:
        return pool.apply(render_dataset, (env_cfg, root), kwargs)


def run(env_cfg: EnvConfig, cfg: DetectorTrainConfig, *, device="cpu", seed: int = 0,
        dataset: str | Path | None = None) -> dict:
    """Render (unless ``dataset`` names a data.yaml), train, evaluate on test scenes; write report.json."""
    out = Path(cfg.out_dir)
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.time()
    if dataset is None:
        data_yaml = render_in_subprocess(env_cfg, cfg, out / "dataset", seed)
    else:
        data_yaml = Path(dataset)
    t1 = time.time()
    best = train_yolo(data_yaml, cfg, out, device=device, seed=seed)
    t2 = time.time()
    final = out / "best.pt"
    shutil.copyfile(best, final)
    report = {
        "weights": str(final),
        "weights_mb": final.stat().st_size / 2**20,
        "model": cfg.model,
        "epochs": cfg.epochs,
        "hours": cfg.hours,
        "epochs_run": sum(1 for _ in open(best.parent.parent / "results.csv")) - 1,
        "imgsz": cfg.imgsz,
        "resolution": env_cfg.resolution,
        "dataset": str(data_yaml),
        "render_s": t1 - t0,
        "train_s": t2 - t1,
        "test": evaluate_yolo(final, data_yaml, split="test", imgsz=cfg.imgsz, device=device),
    }
    (out / "report.json").write_text(json.dumps(report, indent=2))
    return report
