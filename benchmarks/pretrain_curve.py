"""The held-out curves of ``rfsg pretrain`` runs as one markdown table (issue 22 item 4), read from each
run's ``metrics.jsonl`` and optionally written into a docs block, so that the docs quote the runs.

    python benchmarks/pretrain_curve.py --run "FiLM from the snapshot=runs/pretrain_film_64_sv_snapshot" \\
        [--run LABEL=RUN_DIR ...] [--every 1000] --docs docs/results.md --snippet shared_view

Per evaluation step it gives the pairs seen, the learner's wall clock (pairs / the run's cumulative
pairs/s: training time, without the evaluations), and on the fixed held-out ``val`` batches the
view-match STOP AUC, the 3-class direction accuracy beside its majority rate, the expert-action
agreement, the position error, (with ``pretrain.covis_coef``) the co-visibility AUC among the cells
that show an object, (with ``pretrain.inview_coef``) the in-view AUC and (with ``pretrain.depth_coef``) the
depth map's mean absolute relative error beside the best constant's, each metric beside the wrong-goal-image control (``wrong_goal/``:
every goal image swapped for another scene's), which says what is learned without the goal.
A block is what lies between ``<!-- pretrain_curve:NAME -->`` and ``<!-- /pretrain_curve -->``.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from rfsg.bench.docs import labelled, write_block

END = "<!-- /pretrain_curve -->"
HEADER = ("| run | step | pairs | learner wall clock | view-match STOP AUC (wrong goal) | direction accuracy (wrong goal) "
          "/ majority | action agreement (wrong goal) | position MAE m (wrong goal) | co-visibility AUC among object "
          "cells (wrong goal) | in-view AUC (wrong goal) | depth abs-rel (wrong goal) / best constant |\n"
          "|---|---|---|---|---|---|---|---|---|---|---|")


def rows(run_dir: Path, every: int) -> list[dict]:
    path = run_dir / "metrics.jsonl"
    if not path.is_file():
        raise FileNotFoundError(f"{path}: not an rfsg pretrain run directory (it has no metrics.jsonl)")
    lines = [json.loads(line) for line in path.read_text().splitlines() if line.strip()]
    lines = [r for r in lines if "val/stop_auc" in r]
    last = lines[-1]["update"] if lines else None
    return [r for r in lines if r["update"] % every == 0 or r["update"] == last]


def line(label: str, r: dict) -> str:
    def both(key: str, fmt: str) -> str:
        return f"{r[f'val/{key}']:{fmt}} ({r[f'val/wrong_goal/{key}']:{fmt}})"

    minutes = r["frames"] / r["perf/pairs_per_s"] / 60
    covis = both("covis_object_auc", ".3f") if "val/covis_object_auc" in r else "–"  # runs without pretrain.covis_coef
    inview = both("inview_auc", ".3f") if "val/inview_auc" in r else "–"  # runs without pretrain.inview_coef
    depth = (f"{both('depth_abs_rel', '.3f')} / {r['val/depth_abs_rel_constant']:.3f}"
             if "val/depth_abs_rel" in r else "–")  # runs without pretrain.depth_coef
    return (f"| {label} | {r['update']} | {r['frames'] / 1000:.0f}k | {minutes:.1f} min | {both('stop_auc', '.3f')} | "
            f"{both('direction_accuracy', '.3f')} / {r['val/direction_majority']:.3f} | {both('action_accuracy', '.3f')} | "
            f"{both('position_mae', '.2f')} | {covis} | {inview} | {depth} |")


def table(runs: list[tuple[str, Path]], every: int) -> str:
    return "\n".join([HEADER] + [line(label, r) for label, d in runs for r in rows(d, every)])


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--run", action="append", required=True, metavar="LABEL=RUN_DIR")
    p.add_argument("--every", type=int, default=1000, help="rows at these step multiples (and the last step)")
    p.add_argument("--docs", help="write the table into this page's pretrain_curve:SNIPPET block")
    p.add_argument("--snippet", default="curve")
    args = p.parse_args(argv)
    runs = []
    for spec in args.run:
        label, where = labelled(spec, "RUN_DIR")
        runs.append((label, Path(where)))
    text = table(runs, args.every)
    print(text)
    if args.docs:
        write_block(args.docs, f"<!-- pretrain_curve:{args.snippet} -->\n", END, text + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
