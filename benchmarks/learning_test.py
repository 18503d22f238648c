"""The learning test's measurement (tests/rl/test_learning.py runs the same function and asserts on it):
``configs/tiny.yaml`` trained for its 10k frames, then the trained policy and the uniform random agent
on the same 150 held-out episodes (actions sampled for both). ``--docs`` writes the figures into
README.md (``<!-- learning_test:readme -->``) and docs/training.md (``<!-- learning_test:table -->``).

usage: python benchmarks/learning_test.py [--run-dir outputs/learning_test] [--json PATH] [--from-json PATH] [--docs]
  --from-json  write the docs from a measurement saved by --json instead of measuring again
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import sys
import time
from pathlib import Path

from rfsg.bench.docs import write_block

REPO = Path(__file__).resolve().parent.parent
CONFIG = REPO / "configs" / "tiny.yaml"
EVAL_EPISODES = 150
EVAL_SEED = 10_000  # far from the training seeds (seed + i)
END = "<!-- /learning_test -->"


def held_out_episodes(env_cfg, count: int, seed: int) -> list:
    """``count`` episodes of the training distribution, drawn by one env seeded apart from training."""
    from rfsg.envs import make_vector_env

    envs = make_vector_env(env_cfg, 1, seed)
    try:
        envs.reset()
        episodes = []
        for _ in range(count):
            episodes.append(envs.get_attr("episode")[0])
            envs.reset()
        return episodes
    finally:
        envs.close()


def success_rate(cfg, agent: str, episodes, policy=None) -> dict:
    from rfsg.eval.evaluate import evaluate

    ev = dataclasses.replace(cfg.eval, agent=agent, split=cfg.env.split, max_steps=cfg.env.max_steps,
                             num_envs=2, deterministic=False, out_dir=str(cfg.train.run_dir) + "/eval")
    summary, runs = evaluate(dataclasses.replace(cfg, eval=ev), policy, episodes=episodes, quiet=True)
    return {"sr": summary["overall"]["sr"], "successes": sum(r.result.success for r in runs), "n": len(runs)}


def measure(run_dir: str | Path) -> dict:
    """Train configs/tiny.yaml into ``run_dir`` and score the result and the random agent."""
    from rfsg.config import load_config
    from rfsg.rl.checkpoint import load_policy
    from rfsg.rl.trainer import train

    cfg = load_config(CONFIG, [f"train.run_dir={run_dir}", "train.progress=false"])
    t0 = time.time()
    latest = train(cfg)
    train_s = time.time() - t0
    policy, _ = load_policy(latest, "cpu")
    import torch

    frames = int(torch.load(latest, map_location="cpu", weights_only=False)["counters"]["frames"])
    episodes = held_out_episodes(cfg.env, EVAL_EPISODES, EVAL_SEED)
    return {"frames": frames, "train_s": round(train_s, 1), "policy": success_rate(cfg, "policy", episodes, policy),
            "random": success_rate(cfg, "random", episodes), "load": round(os.getloadavg()[0], 1)}


def readme_cell(m: dict) -> str:
    p, r = m["policy"], m["random"]
    return (f"SR {p['sr']:.3f} vs random {r['sr']:.3f} on the same {p['n']} held-out episodes "
            f"({m['frames']:,} frames, {m['train_s'] / 60:.1f} min of training)")


def table(m: dict) -> str:
    p, r = m["policy"], m["random"]
    return "\n".join(["", "| run | SR |", "|---|---|",
                      f"| trained policy ({m['frames']:,} frames) | **{p['sr']:.3f}** ({p['successes']}/{p['n']}) |",
                      f"| uniform random | {r['sr']:.3f} ({r['successes']}/{r['n']}) |", "",
                      f"*Written by `python benchmarks/learning_test.py --docs`: {m['train_s']:.0f} s of training, "
                      f"load average {m['load']} at the end.*", ""])


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--run-dir", default="outputs/learning_test")
    p.add_argument("--json", default=None)
    p.add_argument("--from-json", default=None)
    p.add_argument("--docs", action="store_true")
    args = p.parse_args(argv)
    m = json.loads(Path(args.from_json).read_text()) if args.from_json else measure(args.run_dir)
    print(json.dumps(m, indent=1))
    print(readme_cell(m))
    if args.json:
        Path(args.json).write_text(json.dumps(m, indent=1) + "\n")
    if args.docs:
        write_block(REPO / "README.md", "<!-- learning_test:readme -->", END, readme_cell(m))
        write_block(REPO / "docs" / "training.md", "<!-- learning_test:table -->", END, table(m))
        print("wrote README.md and docs/training.md")
    return 0


if __name__ == "__main__":
    sys.exit(main())
