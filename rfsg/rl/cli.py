"""``rfsg train`` and ``rfsg bench train``. Heavy imports stay inside the handlers."""

from __future__ import annotations

import argparse

TRAIN_EPILOG = """\
examples:
  rfsg train --config configs/rfsg.yaml train.run_dir=runs/rfsg
  rfsg train --config configs/rfsg.yaml train.run_dir=runs/rfsg --resume
  rfsg train --config configs/rfsg.yaml --init-from runs/film/ckpt/latest.pt train.run_dir=runs/rfsg_ft
  torchrun --nproc_per_node=2 -m rfsg train --config configs/rfsg.yaml train.run_dir=runs/ddppo
"""


def _overrides(args) -> list[str]:
    return [*args.overrides, *([f"train.init_from={args.init_from}"] if args.init_from else [])]


def _train(args) -> int:
    from rfsg.config import load_config
    from rfsg.rl.trainer import train

    path = train(load_config(args.config, _overrides(args)), resume=args.resume)
    if path is not None:
        print(f"final checkpoint: {path}")
    return 0


def _pretrain(args) -> int:
    from rfsg.config import load_config
    from rfsg.rl.pretrain import pretrain

    path = pretrain(load_config(args.config, _overrides(args)), resume=args.resume)
    print(f"final checkpoint: {path}  (continue with: rfsg train --init-from {path} ...)")
    return 0


def register(sub) -> None:
    p = sub.add_parser("train", help="train a policy with PPO / DD-PPO (see docs/training.md)",
                       epilog=TRAIN_EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--config", help="YAML config (e.g. configs/rfsg.yaml); defaults are the paper's settings")
    p.add_argument("overrides", nargs="*", metavar="key=value", help="config overrides, e.g. ppo.lr=1e-4")
    p.add_argument("--resume", action="store_true", help="continue the run in train.run_dir from ckpt/latest.pt")
    p.add_argument("--init-from", metavar="CKPT", help="fine-tune from another run's checkpoint "
                   "(skips action-dependent keys, re-initialises the critic; prints loaded/skipped keys)")
    p.set_defaults(func=_train)
    p = sub.add_parser("pretrain", help="pretrain the visual encoder and goal-relative head on rendered view "
                       "pairs, for rfsg train --init-from (see docs/training.md)")
    p.add_argument("--config", help="YAML config with a pretrain section, e.g. configs/pretrain/film_64.yaml")
    p.add_argument("overrides", nargs="*", metavar="key=value", help="config overrides, e.g. pretrain.steps=2000")
    p.add_argument("--resume", action="store_true", help="continue the run in train.run_dir from ckpt/latest.pt")
    p.add_argument("--init-from", metavar="CKPT", help="start from another run's weights (as rfsg train "
                   "--init-from, with train.init_keep_actions / train.init_reset_critic)")
    p.set_defaults(func=_pretrain)
    p = sub.add_parser("snapshot", help="weights-only copy of a training checkpoint for shipping (loads with "
                       "torch.load(weights_only=True); --init-from and rfsg eval read it)")
    p.add_argument("checkpoint", help="a training checkpoint, e.g. runs/x/ckpt/latest.pt")
    p.add_argument("--out", required=True, help="destination .pt, e.g. rfsg/data/checkpoints/film_64.pt")
    p.add_argument("--command", help="the command that reproduces the run, recorded in the model card")
    p.add_argument("--fp32", action="store_true", help="keep float32 weights (default: fp16)")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help="an evaluation setting chosen after training, written into the shipped config, e.g. "
                   "model.stop_threshold=0.15 (only model.stop_threshold, model.stop_switch, model.stop_gate)")
    p.set_defaults(func=_snapshot)


def _snapshot(args) -> int:
    import os
    import platform

    import torch

    from rfsg.rl.checkpoint import load_checkpoint, save_snapshot

    ckpt = load_checkpoint(args.checkpoint)
    c = ckpt.get("counters", {})
    card = {"source": str(args.checkpoint), "frames": int(c.get("frames", 0)), "updates": int(c.get("update", 0)),
            "wall_clock_s": round(float(c.get("wall_time", 0.0)), 1), "git_revision": ckpt.get("git_revision", ""),
            "machine": ", ".join(x for x in (platform.machine(), platform.processor(), f"{os.cpu_count()} CPUs",
                                             f"torch {torch.__version__}") if x),
            "command": args.command or "", "fp16": not args.fp32, "settings": list(args.set)}
    path = save_snapshot(args.checkpoint, args.out, fp16=not args.fp32, card=card, settings=args.set)
    print(f"wrote {path} ({path.stat().st_size / 1e6:.1f} MB): {card['frames']} frames, {card['wall_clock_s']} s")
    return 0


def _bench_train(args) -> int:
    from rfsg.rl.bench import run_benchmark

    run_benchmark(args)
    return 0


def register_bench(bench_sub) -> None:
    p = bench_sub.add_parser("train", help="training frames/s, learner samples/s and peak memory "
                                           "(film, rfsg; ppo, il; 64, 128 px)")
    p.add_argument("--json", metavar="PATH", help="also write the results as JSON")
    p.add_argument("--configs", default="configs/film.yaml,configs/rfsg.yaml",
                   help="comma-separated model configs (the FGPrompt baseline and the full method by default)")
    p.add_argument("--resolutions", default="64,128", help="comma-separated env.resolution values")
    p.add_argument("--num-envs", type=int, default=4)
    p.add_argument("--num-steps", type=int, default=32, help="rollout length per update")
    p.add_argument("--updates", type=int, default=2, help="timed updates after one warm-up update")
    p.add_argument("--threads", type=int, default=2, help="torch threads of the update (train.num_threads)")
    p.add_argument("--rollout-threads", type=int, default=1,
                   help="torch threads while collecting rollouts (train.rollout_threads)")
    p.add_argument("--bf16", choices=["off", "on", "both"], default="both")
    p.add_argument("--device", default="auto")
    p.add_argument("--kinds", default="end_to_end,learner", help="end_to_end and/or learner")
    p.add_argument("--algos", default="ppo,il,il_buffer",
                   help="any of ppo, il (train.algo=il with model.supervision=true) and il_buffer (il with the "
                   "aggregation buffer: il.buffer_episodes=64 il.buffer_passes=4), timed side by side")
    p.set_defaults(func=_bench_train)
