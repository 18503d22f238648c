"""``rfsg eval`` and ``rfsg demo``. Heavy modules are imported inside the handlers."""

from __future__ import annotations

import argparse

from rfsg.eval.demo import DEMO_CHECKPOINTS


def register(sub) -> None:
    p = sub.add_parser(
        "eval", help="evaluate an agent on a fixed episode set: SR/SPL with 95%% CIs, CSV, JSON, videos, maps",
        description="Run the fixed episodes of a split and report SR and SPL with 95% confidence intervals "
                    "(Wilson for SR, Student-t for SPL) per difficulty and overall, with the settings that "
                    "change them. Greedy actions unless --sample.",
        formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    p.add_argument("--checkpoint", help="policy checkpoint (needed for --agent policy); its config sets the env")
    p.add_argument("--config", help="YAML config for the env when there is no checkpoint (oracle/random)")
    p.add_argument("--split", choices=["val", "test", "test_unseen"], default=None,
                   help="episode split (default: eval.split)")
    p.add_argument("--difficulty", choices=["easy", "medium", "hard", "all"], default=None)
    p.add_argument("--episodes", type=int, default=None, help="first N episodes of each difficulty (default all)")
    p.add_argument("--episodes-file", default=None, metavar="PATH",
                   help="evaluate this episode file instead of the shipped split: an rfsg .json.gz (MiniWorld) "
                        "or, with env.backend=habitat, a habitat split file such as val/val.json.gz")
    p.add_argument("--num-envs", type=int, default=None, help="parallel environments (one process each)")
    p.add_argument("--agent", choices=["policy", "random", "oracle"], default=None,
                   help="policy (needs --checkpoint), random (lower bound) or oracle (shortest path, upper bound)")
    p.add_argument("--out", help="output directory (default eval.out_dir/<agent>-<split>-<difficulty>)")
    p.add_argument("--json", help="summary JSON path (default OUT/summary.json)")
    p.add_argument("--csv", help="per-episode CSV path (default OUT/episodes.csv)")
    p.add_argument("--video", action="store_true", help="write one video per episode to OUT/videos")
    p.add_argument("--video-format", choices=["mp4", "gif"], default=None)
    p.add_argument("--maps", action="store_true", help="write a PNG grid of the paths on top-down maps to OUT/maps.png")
    p.add_argument("--sample", action="store_true", help="sample actions (as the official code) instead of greedy")
    p.add_argument("--sample-moves", action="store_true",
                   help="greedy STOP, the moves drawn from the policy's move probabilities (eval.sample_moves)")
    p.add_argument("--seed", type=int, default=None, help="seed of the envs and of --sample / --agent random")
    p.add_argument("--device", default=None, help="torch device (default: the config's, auto)")
    p.add_argument("overrides", nargs="*", help="config overrides, e.g. env.success_distance=0.2 eval.max_steps=1000")
    p.set_defaults(func=_eval)

    d = sub.add_parser(
        "demo", help="evaluate the shipped agent on a few test episodes; write a video and a map to outputs/demo",
        description="Downloads nothing. Plays the agents shipped in the repository next to the oracle, the "
                    "searching expert and the random agent on the same test episodes; if none is shipped it runs "
                    "the reference agents only and says so.",
        formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    d.add_argument("--episodes", type=int, default=2, help="episodes per difficulty")
    d.add_argument("--num-envs", type=int, default=2)
    d.add_argument("--out", default="outputs/demo")
    d.add_argument("--checkpoint", action="append", default=None,
                   help="a trained agent (repeat for several; the first gets the video). Default: the shipped "
                        f"agents there are of {', '.join(DEMO_CHECKPOINTS)}")
    d.add_argument("--version", choices=("v0", "v1"), default=None,
                   help="benchmark (rfsg/ImageNav-v0 or -v1) and its shipped test episodes; default: the config's env.version")
    d.set_defaults(func=_demo)

    g = sub.add_parser(
        "diagnose", help="why an agent fails: the funnel, wrong STOPs, what P(STOP) follows, goal-pose probes",
        description="Play the agent greedily on fixed episodes (one env) and print the funnel (goal in view, "
                    "within the success distance, stopped there), where the wrong STOPs are, the R² of P(STOP) "
                    "on the FORWARD count against the distance, P(STOP) on the goal pose after k FORWARDs and "
                    "k turns, agreement with the expert on the agent's own states and the stuck episodes "
                    "(rfsg.eval.diagnose).",
        formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    g.add_argument("--checkpoint", help="policy checkpoint (its config sets the env)")
    g.add_argument("--config", help="YAML config for the env with --agent oracle")
    g.add_argument("--agent", choices=["policy", "oracle"], default=None,
                   help="policy (needs --checkpoint) or oracle (the env's expert, with env.expert_* settings)")
    g.add_argument("--split", choices=["val", "test", "test_unseen"], default="val")
    g.add_argument("--difficulty", choices=["easy", "medium", "hard", "all"], default="all")
    g.add_argument("--episodes", type=int, default=None, help="first N episodes of each difficulty (default all)")
    g.add_argument("--episodes-file", default=None, metavar="PATH", help="an rfsg episode file instead of the split")
    g.add_argument("--probe-episodes", type=int, default=50, help="goal-pose probes on the first N episodes")
    g.add_argument("--sample-moves", action="store_true",
                   help="greedy STOP and sampled moves in the traces, drawn as rfsg eval --sample-moves draws them "
                        "with the same --seed (the probes stay greedy)")
    g.add_argument("--seed", type=int, default=None)
    g.add_argument("--device", default=None)
    g.add_argument("--json", help="write the figures (and per-episode traces) to this JSON file")
    g.add_argument("overrides", nargs="*", help="config overrides, e.g. model.stop_threshold=0.7")
    g.set_defaults(func=_diagnose)


def register_bench(bench_sub) -> None:
    """No benchmarks here: evaluation speed is env speed plus model speed (rfsg bench env / model)."""


def _eval(args) -> int:
    from rfsg.eval.evaluate import evaluate, resolve_config

    cfg, policy = resolve_config(args)
    summary, _ = evaluate(cfg, policy, checkpoint=args.checkpoint, out=args.out, json_path=args.json,
                       csv_path=args.csv)
    return 0 if summary["overall"]["n"] else 1


def _demo(args) -> int:
    from rfsg.eval.demo import run_demo

    return run_demo(args)


def _diagnose(args) -> int:
    import json
    from pathlib import Path

    from rfsg.eval.diagnose import ExpertAgent, PolicyAgent, diagnose, format_report
    from rfsg.eval.evaluate import resolve_config, run_config, select_episodes
    from rfsg.eval.metrics import sampled_moves_mode

    cfg, policy = resolve_config(args)
    episodes = select_episodes(cfg)
    agent = PolicyAgent(policy, cfg.device) if policy is not None else ExpertAgent()
    figures, traces = diagnose(agent, run_config(cfg).env, episodes, probe_episodes=args.probe_episodes,
                               seed=cfg.seed, detector_cfg=cfg.detector, sample_moves=cfg.eval.sample_moves,
                               move_temperature=cfg.eval.move_temperature)
    name = args.checkpoint or "expert"
    moves = f" | {sampled_moves_mode(cfg.seed, cfg.eval.move_temperature)}" if cfg.eval.sample_moves else ""
    print(format_report(figures, f"rfsg diagnose: {name} | {cfg.eval.split} {cfg.eval.difficulty} | "
                                 f"{len(episodes)} episodes{moves}"))
    if args.json:
        Path(args.json).parent.mkdir(parents=True, exist_ok=True)
        payload = {"checkpoint": args.checkpoint, "split": cfg.eval.split, "difficulty": cfg.eval.difficulty,
                   "sample_moves": cfg.eval.sample_moves, "move_temperature": cfg.eval.move_temperature, "seed": cfg.seed,
                   "success_distance": cfg.env.success_distance, "overrides": args.overrides,
                   "figures": figures, "episodes": [t.__dict__ for t in traces]}
        Path(args.json).write_text(json.dumps(payload, indent=1, default=float))
        print(f"wrote {args.json}")
    return 0
