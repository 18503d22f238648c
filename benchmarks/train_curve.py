"""The training episodes of ``rfsg train`` runs as one markdown table, read from each run's ``metrics.jsonl``
and optionally written into a docs block, so that the docs quote the runs.

    python benchmarks/train_curve.py --run "PPO, moves only=runs/ppo/film_v2_moves" [--run LABEL=RUN_DIR ...] \\
        [--block 100] --docs docs/results.md --snippet ppo_v2

Per block of ``--block`` updates it gives the frames at the block's end and the means of the logged values
over the block: training-episode SR and steps (each log line holds the mean of the last ``train.window``
episodes), the policy's entropy, and, where the run logs it, the imitation loss (``ppo.il_coef``, or a DAgger run's
action loss) and PPO's approximate KL. A block is what lies between ``<!-- train_curve:NAME -->`` and ``<!-- /train_curve -->``.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from rfsg.bench.docs import labelled, write_block

END = "<!-- /train_curve -->"
HEADER = ("| run | updates | frames | training SR | training steps | entropy | imitation loss | approx. KL |\n"
          "|---|---|---|---|---|---|---|---|")


def blocks(run_dir: Path, size: int) -> list[dict]:
    """-> one dict per block of ``size`` updates (the last one may be partial), in order; an update logged
    twice (by a resumed run) counts once, as its last record."""
    path = Path(run_dir) / "metrics.jsonl"
    if not path.is_file():
        raise SystemExit(f"{path}: not an rfsg train run directory (it has no metrics.jsonl)")
    lines = [json.loads(x) for x in path.read_text().splitlines() if x.strip()]
    # A resumed run logs again the updates after its last checkpoint: the later record is the run that went on.
    lines = sorted({r["update"]: r for r in lines if "episode/success" in r}.values(), key=lambda r: r["update"])
    if not lines:
        raise SystemExit(f"{path}: no logged training episodes yet")
    out = []
    for first in range(0, lines[-1]["update"], size):
        chunk = [r for r in lines if first < r["update"] <= first + size]
        if not chunk:
            continue

        def mean(key):
            values = [r[key] for r in chunk if key in r]
            return float(np.mean(values)) if values else None

        # A DAgger run (it logs its accuracy) has no separate term: its action loss is the imitation loss.
        imitation = mean("loss/imitation") if any("loss/imitation" in r for r in chunk) else (
            mean("loss/action_loss") if any("loss/accuracy" in r for r in chunk) else None)
        out.append({"first": first + 1, "last": chunk[-1]["update"], "frames": chunk[-1]["frames"],
                    "success": mean("episode/success"), "steps": mean("episode/steps"),
                    "entropy": mean("loss/entropy"), "imitation": imitation,
                    "approx_kl": mean("loss/approx_kl")})
    return out


def line(label: str, b: dict) -> str:
    def fmt(v, spec):
        return "–" if v is None else format(v, spec)

    return (f"| {label} | {b['first']}–{b['last']} | {b['frames']:,} | {b['success']:.2f} | {b['steps']:.0f} | "
            f"{fmt(b['entropy'], '.2f')} | {fmt(b['imitation'], '.2f')} | {fmt(b['approx_kl'], '.1e')} |")


def table(runs: list[tuple[str, Path]], size: int) -> str:
    return "\n".join([HEADER] + [line(label, b) for label, d in runs for b in blocks(d, size)])


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--run", action="append", required=True, help="LABEL=RUN_DIR (repeatable)")
    p.add_argument("--block", type=int, default=100, help="updates per row")
    p.add_argument("--docs", help="markdown page with a <!-- train_curve:NAME --> block")
    p.add_argument("--snippet", default="train_curve")
    args = p.parse_args(argv)
    if args.block < 1:
        p.error(f"--block must be >= 1, got {args.block}")
    runs = [(label, Path(d)) for label, d in (labelled(s, "RUN_DIR") for s in args.run)]
    text = (f"Training episodes, means of the logged {args.block}-update blocks (written by benchmarks/train_curve.py)"
            "\n\n" + table(runs, args.block))
    print(text)
    if args.docs:
        write_block(args.docs, f"<!-- train_curve:{args.snippet} -->\n", END, text + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
