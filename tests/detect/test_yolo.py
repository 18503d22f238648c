"""The yolo detector on YOLO models built from ultralytics YAMLs with random weights."""

import numpy as np
import pytest

pytest.importorskip("ultralytics", reason="needs the yolo extra (make install-yolo builds .venv-yolo)")
torch = pytest.importorskip("torch")

from rfsg.detect.yolo import YoloDetector  # noqa: E402

pytestmark = pytest.mark.yolo


def random_yolo(path, yaml="yolov8n.yaml", nc=5, imgsz=64, seed=0):
    """A random-weight YOLO saved in ultralytics' checkpoint format (what training writes)."""
    from rfsg.detect.ultralytics_offline import import_ultralytics

    import_ultralytics()
    from ultralytics.nn.tasks import DetectionModel

    torch.manual_seed(seed)
    model = DetectionModel(yaml, nc=nc, verbose=False)
    # The head's init gives every anchor the same large box and a class score near 0.01; spread both
    # so that boxes differ, scores straddle the 0.25 threshold and NMS has plenty to suppress.
    for m in model.modules():  # keep the signal's spatial variation alive through the random backbone
        if isinstance(m, torch.nn.Conv2d) and m.weight.requires_grad:  # not the fixed DFL conv
            torch.nn.init.kaiming_normal_(m.weight, nonlinearity="relu")
    head = model.model[-1]
    for seq in head.cv2:  # box side distributions (DFL bins): varying with the input, short sides likelier
        torch.nn.init.normal_(seq[-1].weight, std=0.5)
        with torch.no_grad():
            seq[-1].bias.copy_(-0.6 * torch.arange(head.reg_max).repeat(4))
    for seq in head.cv3:
        torch.nn.init.normal_(seq[-1].weight, std=0.5)
        torch.nn.init.normal_(seq[-1].bias, mean=-1.0, std=1.0)
    model.names = {i: f"class{i}" for i in range(nc)}
    torch.save({"model": model.half(), "train_args": {"imgsz": imgsz}}, path)
    return path


def iou(a, b):
    w = max(0.0, min(a[2], b[2]) - max(a[0], b[0]))
    h = max(0.0, min(a[3], b[3]) - max(a[1], b[1]))
    inter = w * h
    return inter / ((a[2] - a[0]) * (a[3] - a[1]) + (b[2] - b[0]) * (b[3] - b[1]) - inter)


def reference_detections(pred, conf, iou_thr, k, size):
    """Naive per-image loop: best class per anchor, confidence filter, greedy class-wise NMS, top k."""
    out = []
    for p in pred.float().cpu().numpy():  # (4 + nc, anchors)
        xywh, scores = p[:4].T, p[4:].T
        cls, score = scores.argmax(1), scores.max(1)
        boxes = np.concatenate([xywh[:, :2] - xywh[:, 2:] / 2, xywh[:, :2] + xywh[:, 2:] / 2], 1)
        keep = []
        for i in sorted(np.flatnonzero(score > conf), key=lambda i: -score[i]):
            if all(cls[j] != cls[i] or iou(boxes[i], boxes[j]) <= iou_thr for j in keep):
                keep.append(i)
        rows = [[*np.clip(boxes[i] / size, 0, 1), score[i], cls[i]] for i in keep[:k]]
        out.append(np.array(rows, dtype=np.float32).reshape(-1, 6))
    return out


@pytest.mark.parametrize("yaml", ["yolov8n.yaml", "yolo11n.yaml", "yolov5nu.yaml"])
def test_matches_a_naive_nms_reference(tmp_path, yaml):
    weights = random_yolo(tmp_path / "m.pt", yaml=yaml, nc=5, imgsz=64)
    det = YoloDetector(weights, device="cpu", max_detections=16)
    assert (det.conf_threshold, det.iou_threshold, det.imgsz) == (0.25, 0.45, 64)
    images = np.random.default_rng(0).integers(0, 256, (3, 64, 64, 3), dtype=np.uint8)
    boxes, counts = det(images)
    assert boxes.shape == (3, 16, 6) and boxes.dtype == np.float32
    assert counts.shape == (3,) and counts.dtype == np.int64

    pred, size = det.raw(images)
    ref = reference_detections(pred, 0.25, 0.45, 16, size)
    assert [len(r) for r in ref] == counts.tolist()
    assert counts.sum() > 3, "the test model should produce detections"
    for b, r in enumerate(ref):
        np.testing.assert_allclose(boxes[b, : counts[b]], r, atol=1e-5)
        assert not boxes[b, counts[b]:].any()
        assert (boxes[b, : counts[b], 4] > 0.25).all()
        assert np.isin(boxes[b, : counts[b], 5], np.arange(5)).all()


def test_keeps_the_k_most_confident_and_resizes(tmp_path):
    weights = random_yolo(tmp_path / "m.pt", nc=3, imgsz=64)
    images = np.random.default_rng(1).integers(0, 256, (2, 96, 96, 3), dtype=np.uint8)
    full, n_full = YoloDetector(weights, max_detections=300, conf_threshold=0.05)(images)
    top, n_top = YoloDetector(weights, max_detections=4, conf_threshold=0.05)(images)
    assert (n_full > 4).all() and (n_top == 4).all()
    np.testing.assert_allclose(top, full[:, :4], atol=1e-6)  # sorted by confidence, same boxes
    assert ((full[..., :4] >= 0) & (full[..., :4] <= 1)).all()


def test_missing_weights_says_how_to_make_them(tmp_path):
    with pytest.raises(FileNotFoundError, match="rfsg detector train"):
        YoloDetector(tmp_path / "nope.pt")


def test_rejects_non_uint8_images(tmp_path):
    det = YoloDetector(random_yolo(tmp_path / "m.pt"))
    with pytest.raises(ValueError, match=r"uint8 RGB images of shape \(B, H, W, 3\)"):
        det(np.zeros((1, 64, 64, 3), np.float32))


@pytest.mark.parametrize("version", ["v0", "v1"])
def test_shipped_weights_find_the_benchmark_objects(version):
    from rfsg.detect.yolo import SHIPPED_WEIGHTS
    from rfsg.envs.imagenav import ImageNavEnv
    from rfsg.envs.scenes import CLASSES, CLASSES_V1

    if not SHIPPED_WEIGHTS[version].is_file():
        pytest.skip(f"no shipped weights at {SHIPPED_WEIGHTS[version]}")
    det = YoloDetector(version=version)  # detector.weights=null: the version's shipped file
    classes = CLASSES_V1 if version == "v1" else CLASSES
    assert tuple(det.names[i] for i in range(len(det.names))) == classes
    env = ImageNavEnv(split="test", resolution=128, seed=11, max_detections=16, version=version)
    hits = total = 0
    try:
        obs, _ = env.reset()
        for step in range(40):
            truth = obs["detections"][: obs["num_detections"][0]]
            boxes, counts = det(obs["rgb"][None])
            found = boxes[0, : counts[0]]
            for t in truth[(truth[:, 2] - truth[:, 0] >= 0.1) & (truth[:, 3] - truth[:, 1] >= 0.1)]:  # >= 13 px
                total += 1
                hits += any(f[5] == t[5] and iou(f[:4], t[:4]) >= 0.5 for f in found)
            obs, _, terminated, truncated, _ = env.step(3 if step % 4 else 1)
            if terminated or truncated:
                obs, _ = env.reset()
    finally:
        env.close()
    assert total >= 10, "the walk should pass some objects"
    assert hits / total >= 0.3, f"found {hits} of {total} ground-truth objects (IoU 0.5, right class)"
