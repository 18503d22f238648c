"""How closely fitted fusions reproduce their teacher's fused maps on the frames of an agent's own *val*
episodes, the frames the rendered views do not sample (``pretrain.rollout_policy``; docs/results.md).

The frames are recorded once with ``--frames-of`` (greedy STOP at its threshold, sampled moves, as
evaluated; ``rfsg.rl.rollout_pairs``) on the val scenes, under the training env's episode rule of that
checkpoint's config, and every student is measured on the same fixed batches (``sample_batch`` with
``--seed``): R^2 against the teacher of the fused map after stage 4, the visual embedding and the
goal-relative head (whose STOP logit is the switch), each with its goal contrast (``rfsg.rl.fusion_fit``).

usage: python benchmarks/fusion_fit_frames.py --teacher T.pt --frames-of C.pt --student LABEL=S.pt ...
           [--frames 4000] [--envs 4] [--seed 0] [--docs PAGE --snippet NAME]
"""

from __future__ import annotations

import argparse
import sys

import numpy as np
import torch

from rfsg.bench.docs import labelled, write_block
from rfsg.rl.checkpoint import load_policy
from rfsg.rl.pretrain import fusion_r2, sample_batch
from rfsg.rl.rollout_pairs import record_checkpoint_pairs

TERMS = ("stage4", "embedding", "supervision")
NAMES = {"stage4": "stage 4", "embedding": "embedding", "supervision": "goal-relative head"}


def table(rows: list[tuple[str, dict]], frames: int, episodes: int, source: str) -> str:
    head = " | ".join(f"R² {NAMES[t]} (goal contrast)" for t in TERMS)
    lines = [f"R² against the teacher on {frames:,} frames of {episodes} val episodes of {source} "
             "(written by benchmarks/fusion_fit_frames.py)", "", f"| student | {head} |",
             "|---|" + "---|" * len(TERMS)]
    for label, r2 in rows:
        cells = " | ".join(f"{r2[t]:.3f} ({r2[t + '_goal']:.3f})" for t in TERMS)
        lines.append(f"| {label} | {cells} |")
    return "\n".join(lines) + "\n"


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--teacher", required=True)
    p.add_argument("--frames-of", required=True, help="the checkpoint whose val episodes give the frames")
    p.add_argument("--student", action="append", required=True, help="LABEL=CHECKPOINT (repeatable)")
    p.add_argument("--frames", type=int, default=4000)
    p.add_argument("--envs", type=int, default=4)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--batches", type=int, default=16)
    p.add_argument("--docs")
    p.add_argument("--snippet")
    args = p.parse_args(argv)
    torch.set_num_threads(1)
    pairs, _, cfg = record_checkpoint_pairs(args.frames_of, "val", args.frames, args.envs, args.seed)
    pc = cfg.pretrain
    rng = np.random.default_rng(args.seed)
    batches = [sample_batch(pairs, rng, pc.batch_goals, pc.obs_per_goal, pc.stop_fraction, cfg.env.stop_label_radius,
                            pc.max_distance) for _ in range(args.batches)]
    teacher, _ = load_policy(args.teacher, "cpu")
    rows = []
    for spec in args.student:
        label, path = labelled(spec, "CHECKPOINT")
        rows.append((label, fusion_r2(load_policy(path, "cpu")[0], teacher, pairs, batches, "cpu")))
    text = table(rows, len(pairs.obs), len(pairs.goals), args.frames_of)
    print(text)
    if args.docs:
        write_block(args.docs, f"<!-- fusion_fit_frames:{args.snippet} -->\n", "<!-- /fusion_fit_frames -->", text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
