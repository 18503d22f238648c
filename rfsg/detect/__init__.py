"""Object detectors for the scene graph: the Detector interface, the renderer's ground truth
(``simulator``), an ultralytics YOLO (``yolo``), detector training and node-encoder export.

Import-light: ``rfsg.config`` imports this package, so torch and ultralytics load only on use.
"""

from __future__ import annotations


def build_detector(detector_cfg, max_detections: int, version: str = "v1"):
    """The image-based detector of ``detector_cfg`` (kind=yolo), with the shipped weights of benchmark
    ``version`` when ``detector.weights`` is null; the simulator needs a live env instead
    (``rfsg.detect.simulator.SimulatorDetector.for_env``)."""
    if detector_cfg.kind == "yolo":
        from rfsg.detect.yolo import YoloDetector

        return YoloDetector(detector_cfg.weights, device=detector_cfg.device,
                            conf_threshold=detector_cfg.conf_threshold, iou_threshold=detector_cfg.iou_threshold,
                            max_detections=max_detections, imgsz=detector_cfg.imgsz, version=version)
    raise ValueError(f"detector.kind={detector_cfg.kind!r} is not an image detector: with 'simulator' the env "
                     "fills its detections observation from the renderer itself")


def wrap_env(env, detector_cfg):
    """``env`` with its ``detections``/``num_detections`` observation computed by the detector of
    ``detector_cfg`` on ``obs["rgb"]``; unchanged for kind=simulator (the env's own ground truth)."""
    if detector_cfg.kind == "simulator":
        return env
    import dataclasses

    from rfsg.detect.wrapper import DetectorObservation

    base = env.unwrapped
    if dataclasses.is_dataclass(getattr(base, "cfg", None)) and hasattr(base.cfg, "detections"):
        base.cfg = dataclasses.replace(base.cfg, detections=False)  # its id pass would be thrown away
    k = env.observation_space["detections"].shape[0]
    return DetectorObservation(env, build_detector(detector_cfg, k, getattr(base.cfg, "version", "v1")))
