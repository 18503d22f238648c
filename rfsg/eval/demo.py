"""``rfsg demo``: the shipped agent on a few test episodes, with the two reference rows, a video
and a map, in about a minute on two CPU cores. Downloads nothing.

Without a shipped checkpoint it runs the oracle and the random agent and says so: it never prints
numbers for an agent it did not run.
"""

from __future__ import annotations

import dataclasses
import shutil
import time
from pathlib import Path

import rfsg

DEMO_CHECKPOINTS = ("rfsg/data/checkpoints/rfsg_ppo_64_v3.pt", "rfsg/data/checkpoints/film_ppo_64_v1.pt",
                    "rfsg/data/checkpoints/film_grounded_64_v2.pt", "rfsg/data/checkpoints/film_pt_il_64_v1.pt")
"""The trained agents shipped in the repository (resolved inside the installed package), the best first
(test SR at their evaluation settings, docs/results.md): the demo plays each one that is there, and records
the video of the first."""
DEMO_CHECKPOINT = DEMO_CHECKPOINTS[0]
DEMO_SETTINGS = {"film_ppo_64_v1": {"sample_moves": True}, "film_grounded_64_v2": {"sample_moves": True},
                 "rfsg_ppo_64_v3": {"sample_moves": True, "stop_threshold": 0.5}}
"""Evaluation settings chosen on val for a shipped agent, by file stem (docs/results.md, "Greedy STOP,
sampled moves"): the demo plays it with them, also when it is named with --checkpoint. Others play greedy."""


def shipped_checkpoint(path: str = DEMO_CHECKPOINT) -> Path:
    """A shipped agent inside the installed package."""
    return Path(rfsg.__file__).resolve().parent.parent / path


def _row(name: str, s: dict, width: int = 28) -> str:
    o = s["overall"]
    ci = lambda c: "" if c is None else f" [{100 * c[0]:5.1f}, {100 * c[1]:5.1f}]"  # noqa: E731
    return f"{name:<{width}}{o['n']:>4}   {100 * o['sr']:5.1f}{ci(o['sr_ci95'])}   {100 * o['spl']:5.1f}{ci(o['spl_ci95'])}"


def _label(cfg, ckpt: Path) -> str:
    moves = ", sampled moves" if DEMO_SETTINGS.get(ckpt.stem, {}).get("sample_moves") else ""
    return f"{'RFSG' if cfg.model.fusion == 'rfsg' else 'FiLM'} {ckpt.stem}{moves}"


def _settings(cfg, c, ckpt: Path):
    """The demo config of one trained agent: the shared one with its model, its env's image and action
    settings, and its DEMO_SETTINGS."""
    chosen = DEMO_SETTINGS.get(ckpt.stem, {})
    model = dataclasses.replace(c.model, stop_threshold=chosen.get("stop_threshold", c.model.stop_threshold))
    env = dataclasses.replace(cfg.env, **{k: getattr(c.env, k) for k in ("resolution", "num_actions", "detections")})
    return dataclasses.replace(cfg, model=model, env=env,
                               eval=dataclasses.replace(cfg.eval, sample_moves=chosen.get("sample_moves", False)))


def run_demo(args) -> int:
    from rfsg.config import Config, resolve_device
    from rfsg.eval.agents import load_policy
    from rfsg.eval.evaluate import evaluate, make_eval_envs, select_episodes

    t0 = time.time()
    out = Path(args.out)
    paths = [Path(p) for p in args.checkpoint] if args.checkpoint else [shipped_checkpoint(p) for p in DEMO_CHECKPOINTS]
    policies = [(p, *load_policy(p, resolve_device("cpu"))) for p in paths if p.is_file()]
    for p, _, _ in policies:
        print(f"rfsg demo: trained agent {p}")
    if policies:
        cfg = policies[0][2]
    else:
        cfg = Config()
        print(f"rfsg demo: no trained checkpoint shipped yet ({', '.join(map(str, paths))} absent).\n"
              f"Showing the reference agents instead: the oracle (shortest-path follower, the upper "
              f"bound), the searching expert and the random agent (the lower bound). These are not learned results.")
    if args.version:
        cfg = dataclasses.replace(cfg, env=dataclasses.replace(cfg.env, version=args.version))
    cfg = dataclasses.replace(cfg, device="cpu", eval=dataclasses.replace(
        cfg.eval, split="test", difficulty="all", episodes=args.episodes, num_envs=args.num_envs,
        video=False, maps=False, max_videos=1))
    search_env = dataclasses.replace(cfg.env, expert="search", expert_stop_heading=max(cfg.env.expert_stop_heading,
                                                                                        cfg.env.turn_angle / 2))
    # (directory, label, agent kind, policy, checkpoint, config): the first one gets the video and the map
    runs = [(f"policy{i}" if i else "policy", _label(c, p), "policy", pol, p, _settings(cfg, c, p))
            for i, (p, pol, c) in enumerate(policies)]
    runs += [("oracle", "oracle (upper bound)", "oracle", None, None, cfg),
             ("search", "searching expert", "oracle", None, None, dataclasses.replace(cfg, env=search_env)),
             ("random", "random (lower bound)", "random", None, None, cfg)]
    shown = runs[0][0]
    episodes = select_episodes(cfg)
    summaries, envs = {}, {}
    try:
        for name, _, kind, policy, ckpt, c in runs:
            key = (c.env.resolution, c.env.num_actions, c.env.detections, c.env.expert)
            if key not in envs:
                envs[key] = make_eval_envs(c, episodes)
            c = dataclasses.replace(c, eval=dataclasses.replace(c.eval, agent=kind, video=name == shown,
                                                                maps=name == shown))
            summaries[name], _ = evaluate(c, policy, checkpoint=str(ckpt) if ckpt else None, out=str(out / name),
                                          quiet=name != shown, envs=envs[key], episodes=episodes)
    finally:
        for e in envs.values():
            e.close()
    print(f"\nsame {len(episodes)} test episodes, all agents (SR and SPL in %, 95% CI):")
    width = max(28, 2 + max(len(label) for _, label, *_ in runs))
    print(f"{'agent':<{width}}{'n':>4}   {'SR':<19}   {'SPL':<19}")
    for name, label, *_ in runs:
        print(_row(label, summaries[name], width))
    videos = sorted((out / shown / "videos").glob("*"))
    if videos:
        shutil.copy(videos[0], out / f"video{videos[0].suffix}")
    shutil.copy(out / shown / "maps.png", out / "maps.png")
    print(f"\nwrote {out / ('video' + (videos[0].suffix if videos else ''))} ({runs[0][1]}, episode "
          f"{videos[0].stem if videos else '-'}), {out / 'maps.png'}, and per-agent CSV/JSON under {out}/<agent>/ "
          f"in {time.time() - t0:.0f} s")
    return 0
