"""A tiny `rfsg detector train`: real rendering, real ultralytics training, no network."""

import json
import socket

import numpy as np
import pytest

pytest.importorskip("ultralytics", reason="needs the yolo extra (make install-yolo builds .venv-yolo)")

from rfsg.cli import main  # noqa: E402
from rfsg.detect.yolo import YoloDetector  # noqa: E402
from rfsg.envs.scenes import CLASSES_V1  # noqa: E402

pytestmark = pytest.mark.yolo


@pytest.fixture
def no_network(monkeypatch):
    """Fail any attempt to resolve or connect, and record it."""
    attempts = []

    def refuse(*args, **kwargs):
        attempts.append(args)
        raise OSError("network disabled by the test")

    monkeypatch.setattr(socket, "getaddrinfo", refuse)
    monkeypatch.setattr(socket.socket, "connect", refuse)
    monkeypatch.setattr(socket, "create_connection", refuse)
    return attempts


def test_tiny_training_writes_weights_that_load(tmp_path, no_network, capsys):
    out = tmp_path / "det"
    rc = main(["detector", "train", "env.resolution=64", "detector.train.train_scenes=2",
               "detector.train.test_scenes=1", "detector.train.views_per_scene=4", "detector.train.epochs=1",
               "detector.train.batch=4", "detector.train.imgsz=64", "detector.train.workers=0",
               f"detector.train.out_dir={out}", "device=cpu"])
    assert rc == 0
    report = json.loads((out / "report.json").read_text())
    assert report["epochs"] == 1 and 0.0 <= report["test"]["map50"] <= 1.0
    assert report["weights_mb"] < 10
    labels = sorted((out / "dataset" / "labels" / "train").glob("*.txt"))
    assert len(labels) == 8 and len(list((out / "dataset" / "images" / "test").glob("*.png"))) == 4

    by_class = report["test"]["map50_by_class"]
    assert by_class and set(by_class) <= set(CLASSES_V1) and all(0.0 <= v <= 1.0 for v in by_class.values())

    det = YoloDetector(out / "best.pt", max_detections=16)  # the default benchmark, v1: paintings are class 11
    assert det.imgsz == 64 and tuple(det.names[i] for i in range(len(det.names))) == CLASSES_V1
    boxes, counts = det(np.zeros((2, 64, 64, 3), np.uint8))
    assert boxes.shape == (2, 16, 6) and counts.shape == (2,)
    assert no_network == [], f"ultralytics tried to reach the network: {no_network}"
