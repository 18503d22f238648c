"""``rfsg detector train``, ``rfsg encoder export`` and ``rfsg encoder eval``. Heavy imports stay inside the handlers."""

from __future__ import annotations

import json


def register(sub) -> None:
    det = sub.add_parser("detector", help="object detectors for the scene graph: train a YOLO on the benchmark")
    det_sub = det.add_subparsers(dest="detector_command", metavar="ACTION")
    det.set_defaults(func=lambda args: det.print_help() or 2)
    train = det_sub.add_parser(
        "train",
        help="render a YOLO dataset from the benchmark's ground-truth boxes, train a YOLO from scratch, report test mAP50",
        description="Needs the yolo extra (pip install 'rfsg[yolo]', or `make install-yolo` for .venv-yolo). "
        "Settings are detector.train.* (and env.resolution); the weights land in detector.train.out_dir/best.pt "
        "and the metrics in report.json beside them.",
    )
    train.add_argument("--config", default=None, help="config YAML (default: built-in defaults)")
    train.add_argument("--dataset", default=None, help="an existing data.yaml to train on instead of rendering one")
    train.add_argument("overrides", nargs="*", help="section.key=value, e.g. detector.train.epochs=5")
    train.set_defaults(func=_detector_train)

    enc = sub.add_parser("encoder", help="the frozen node encoder of the scene graph")
    enc_sub = enc.add_subparsers(dest="encoder_command", metavar="ACTION")
    enc.set_defaults(func=lambda args: enc.print_help() or 2)
    export = enc_sub.add_parser(
        "export",
        help="write a trained policy's goal-stream ResNet9 as a node-encoder file (docs/architecture.md)",
        description="The official code loads a faster_resnet9.pth it never ships; this is how to make one: "
        "the goal stream of a trained policy, with its normaliser statistics. Use the file as "
        "model.node_encoder=PATH.",
    )
    export.add_argument("--from-checkpoint", required=True, dest="checkpoint", help="a policy checkpoint (.pt)")
    export.add_argument("--out", required=True, help="where to write the node-encoder file")
    export.add_argument("--center-frames", type=int, default=2000,
                        help="views of --center-split rendered to measure the mean and scale by which the graph "
                        "standardises F_Image (model.node_center); 0 = none, raw features (default 2000)")
    export.add_argument("--center-split", default="train", help="scene split of those views (default train)")
    export.add_argument("--version", default=None, choices=("v0", "v1"),
                        help="benchmark version of those views (default: the checkpoint's env.version)")
    export.set_defaults(func=_encoder_export)
    tr = enc_sub.add_parser(
        "train",
        help="train a node encoder whose cosine says 'same place' (InfoNCE on rendered train views)",
        description="Renders anchor/partner views of the train split (cached under detector.encoder.cache_dir), "
        "trains a ResNet9 with InfoNCE on the cosine of F_Image, the other rooms of the same apartments "
        "being the negatives, and reports the held-out ROC-AUC of rfsg encoder eval's protocol on val pairs "
        "(rfsg.detect.encoder_train). Settings are detector.encoder.*; the report goes to OUT.json.",
    )
    tr.add_argument("--config", default=None, help="config YAML (default: built-in defaults)")
    tr.add_argument("--out", required=True, help="where to write the node-encoder file")
    tr.add_argument("overrides", nargs="*", help="section.key=value, e.g. detector.encoder.steps=500 env.resolution=64")
    tr.set_defaults(func=_encoder_train)
    ev = enc_sub.add_parser(
        "eval",
        help="ROC-AUC of node-encoder cosine similarity: nearby views (< 1 m, < 45 deg) against other rooms",
        description="Renders view pairs of the split's multi-room scenes (half positives: same room, less than "
        "1 m apart, facing within 45 degrees; half negatives: different rooms) and reports, for each encoder "
        "and for the seeded random encoder (model.node_encoder: null), the ROC-AUC of the cosine similarity "
        "of its features and the mean cosine of each class (rfsg.detect.encoder_eval).",
    )
    ev.add_argument("encoders", nargs="*", help="node-encoder files (rfsg encoder export); none = the random one only")
    ev.add_argument("--random-seed", type=int, default=0, help="seed of the random baseline encoder (model.node_encoder_seed)")
    ev.add_argument("--split", default="test", help="scene split to render (default test)")
    ev.add_argument("--pairs", type=int, default=2000, help="number of view pairs, half positives (default 2000)")
    ev.add_argument("--resolution", type=int, default=128, help="image size in pixels (default 128)")
    ev.add_argument("--version", default="v1", choices=("v0", "v1"), help="benchmark version of the scenes (default v1)")
    ev.add_argument("--seed", type=int, default=0, help="seed of the pose sampling")
    ev.add_argument("--json", default=None, help="also write the report as JSON here")
    ev.set_defaults(func=_encoder_eval)


def register_bench(bench_sub) -> None:
    """No detector benchmark: the per-component runtime table times the YOLO (``rfsg bench model``)."""


def _detector_train(args) -> int:
    from rfsg.config import load_config, resolve_device
    from rfsg.detect.train import run

    cfg = load_config(args.config, args.overrides)
    report = run(cfg.env, cfg.detector.train, device=resolve_device(cfg.device), seed=cfg.seed, dataset=args.dataset)
    print(json.dumps(report, indent=2))
    return 0


def _encoder_export(args) -> int:
    from pathlib import Path

    from rfsg.models.scene_graph import export_node_encoder
    from rfsg.rl.checkpoint import load_policy

    if not Path(args.checkpoint).is_file():
        from rfsg.config import ConfigError

        raise ConfigError(f"checkpoint not found: {args.checkpoint} (train one with `rfsg train`)")
    if args.center_frames < 0 or args.center_frames % 2:
        from rfsg.config import ConfigError

        raise ConfigError(f"--center-frames must be an even number >= 0 (views come in pairs), got {args.center_frames}")
    policy, cfg = load_policy(args.checkpoint, device="cpu")
    frames = None
    if args.center_frames:
        import torch

        from rfsg.detect.encoder_eval import render_pairs

        version = args.version or cfg.env.version
        images, _, _ = render_pairs(args.center_split, args.center_frames // 2, cfg.env.resolution, seed=1,
                                    version=version)
        frames = torch.from_numpy(images.reshape(-1, *images.shape[2:]))
        print(f"mean feature over {len(frames)} {version} {args.center_split} views at {cfg.env.resolution} px")
    export_node_encoder(policy, args.out, source=str(Path(args.checkpoint).resolve()), frames=frames)
    print(f"wrote the node encoder of {args.checkpoint} to {args.out}; use it as model.node_encoder={args.out}")
    return 0


def _encoder_train(args) -> int:
    from rfsg.config import load_config
    from rfsg.detect.encoder_train import train_node_encoder

    cfg = load_config(args.config, args.overrides)
    report = train_node_encoder(cfg.detector.encoder, args.out, resolution=cfg.env.resolution, version=cfg.env.version)
    print(f"wrote {args.out} (val ROC-AUC {report['curve'][0]['val_auc']:.3f} -> {report['curve'][-1]['val_auc']:.3f}); "
          f"use it as model.node_encoder={args.out}; rfsg encoder eval {args.out} --resolution "
          f"{cfg.env.resolution} reports it on test")
    return 0


def _encoder_eval(args) -> int:
    from pathlib import Path

    from rfsg.detect.encoder_eval import evaluate, load_encoder

    encoders = {f"random (seed {args.random_seed})": load_encoder(None, args.random_seed)}
    for path in args.encoders:
        encoders[path] = load_encoder(path)
        if encoders[path].feature_mean.abs().sum() > 0:
            encoders[f"{path} (raw, node_center=false)"] = load_encoder(path)
            encoders[f"{path} (raw, node_center=false)"].center = False
    report = evaluate(encoders, args.split, args.pairs, args.resolution, args.seed, args.version)
    print(f"{report['pairs']} pairs ({report['positives']} positives), {report['version']} split {report['split']}, "
          f"{report['resolution']} px, seed {report['seed']}")
    print(f"{'encoder':<40} {'ROC-AUC':>8} {'cos +':>7} {'cos -':>7} {'cos std':>8}")
    for name, r in report["encoders"].items():
        print(f"{name:<40} {r['auc']:>8.3f} {r['cos_positive_mean']:>7.3f} {r['cos_negative_mean']:>7.3f} "
              f"{r['cos_std']:>8.3f}")
    if args.json:
        Path(args.json).parent.mkdir(parents=True, exist_ok=True)
        Path(args.json).write_text(json.dumps(report, indent=2))
    return 0
