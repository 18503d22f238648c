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

DEMO_CHECKPOINT = "rfsg/data/checkpoints/rfsg_il_64_v1.pt"
"""The trained agent shipped in the repository (resolved inside the installed package)."""


def shipped_checkpoint() -> Path:
    """The shipped agent inside the installed package (``DEMO_CHECKPOINT``)."""
    return Path(rfsg.__file__).resolve().parent.parent / DEMO_CHECKPOINT


def _row(name: str, s: dict) -> str:
    o = s["overall"]
    ci = lambda c: "" if c is None else f" [{100 * c[0]:5.1f}, {100 * c[1]:5.1f}]"  # noqa: E731
    return f"{name:<28}{o['n']:>4}   {100 * o['sr']:5.1f}{ci(o['sr_ci95'])}   {100 * o['spl']:5.1f}{ci(o['spl_ci95'])}"


def run_demo(args) -> int:
    from rfsg.config import Config, resolve_device
    from rfsg.eval.agents import load_policy
    from rfsg.eval.evaluate import evaluate, make_eval_envs, select_episodes

    t0 = time.time()
    out = Path(args.out)
    ckpt = Path(args.checkpoint) if args.checkpoint else shipped_checkpoint()
    policy = None
    if ckpt.is_file():
        policy, cfg = load_policy(ckpt, resolve_device("cpu"))
        print(f"rfsg demo: trained agent {ckpt}")
    else:
        cfg = Config()
        print(f"rfsg demo: no trained checkpoint shipped yet ({ckpt} is absent).\n"
              f"Showing the two reference agents instead: the oracle (shortest-path follower, the upper "
              f"bound) and the random agent (the lower bound). These are not learned results.")
    if args.version:
        cfg = dataclasses.replace(cfg, env=dataclasses.replace(cfg.env, version=args.version))
    cfg = dataclasses.replace(cfg, device="cpu", eval=dataclasses.replace(
        cfg.eval, split="test", difficulty="all", episodes=args.episodes, num_envs=args.num_envs,
        video=False, maps=False, max_videos=1))
    agents = (["policy"] if policy is not None else []) + ["oracle", "random"]
    shown = agents[0]
    episodes = select_episodes(cfg)
    summaries = {}
    envs = make_eval_envs(cfg, episodes)
    try:
        for name in agents:
            c = dataclasses.replace(cfg, eval=dataclasses.replace(cfg.eval, agent=name, video=name == shown,
                                                                  maps=name == shown))
            summaries[name], _ = evaluate(c, policy if name == "policy" else None,
                                          checkpoint=str(ckpt) if name == "policy" else None,
                                          out=str(out / name), quiet=name != shown, envs=envs,
                                          episodes=episodes)
    finally:
        envs.close()
    print(f"\nsame {len(episodes)} test episodes, all agents (SR and SPL in %, 95% CI):")
    print(f"{'agent':<28}{'n':>4}   {'SR':<19}   {'SPL':<19}")
    labels = {"policy": "RFSG policy (checkpoint)", "oracle": "oracle (upper bound)", "random": "random (lower bound)"}
    for name in agents:
        print(_row(labels[name], summaries[name]))
    videos = sorted((out / shown / "videos").glob("*"))
    if videos:
        shutil.copy(videos[0], out / f"video{videos[0].suffix}")
    shutil.copy(out / shown / "maps.png", out / "maps.png")
    print(f"\nwrote {out / ('video' + (videos[0].suffix if videos else ''))} ({shown}, episode "
          f"{videos[0].stem if videos else '-'}), {out / 'maps.png'}, and per-agent CSV/JSON under {out}/<agent>/ "
          f"in {time.time() - t0:.0f} s")
    return 0
