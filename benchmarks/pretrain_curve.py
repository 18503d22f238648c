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
With ``--fusion`` (runs of ``pretrain.trainable: fusion``) the columns are the fit's instead: the R^2 of
each stage's fused map, the visual embedding and the goal-relative head against the teacher's, each
beside the R^2 of its goal contrast, after a first row that is the teacher itself on the same batches
(read from the first run's config.yaml and evaluated here).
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


FUSION_HEADER = ("| run | step | pairs | learner wall clock | view-match STOP AUC (wrong goal) | direction accuracy "
                 "(wrong goal) / majority | action agreement (wrong goal) | R² stage 1 (goal contrast) | stage 2 | stage 3 "
                 "| stage 4 | embedding | goal-relative head |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|")
FUSION_TERMS = ("stage1", "stage2", "stage3", "stage4", "embedding", "supervision")


def fusion_line(label: str, r: dict) -> str:
    def both(key: str) -> str:
        return f"{r[f'val/{key}']:.3f} ({r[f'val/wrong_goal/{key}']:.3f})"

    def r2(term: str) -> str:
        key = f"val/fusion_r2_{term}"
        return f"{r[key]:.3f} ({r[key + '_goal']:.3f})" if key in r else "–"  # the teacher's row, or no head term

    clock = f"{r['frames'] / r['perf/pairs_per_s'] / 60:.1f} min" if "perf/pairs_per_s" in r else "–"
    pairs = f"{r['frames'] / 1000:.0f}k" if "frames" in r else "–"
    return (f"| {label} | {r.get('update', '–')} | {pairs} | {clock} | {both('stop_auc')} | "
            f"{both('direction_accuracy')} / {r['val/direction_majority']:.3f} | {both('action_accuracy')} | "
            + " | ".join(r2(t) for t in FUSION_TERMS) + " |")


def teacher_row(run_dir: Path) -> dict:
    """The fit's teacher on the run's own held-out batches, in the keys of a metrics.jsonl row."""
    import yaml

    from rfsg.config import config_from_dict
    from rfsg.rl.checkpoint import load_policy
    from rfsg.rl.pretrain import evaluate_pairs, held_out_batches, held_out_pairs

    cfg = config_from_dict(yaml.safe_load((run_dir / "config.yaml").read_text()))
    teacher, _ = load_policy(cfg.pretrain.fusion_teacher or cfg.train.init_from, "cpu")
    pairs = held_out_pairs(cfg)
    metrics = evaluate_pairs(teacher, pairs, held_out_batches(cfg, pairs), "cpu", cfg.env.stop_label_radius)
    return {f"val/{k}": v for k, v in metrics.items()}


def fusion_table(runs: list[tuple[str, Path]], every: int, teacher: str) -> str:
    lines = [FUSION_HEADER, fusion_line(teacher, teacher_row(runs[0][1]))]
    return "\n".join(lines + [fusion_line(label, r) for label, d in runs for r in rows(d, every)])


def table(runs: list[tuple[str, Path]], every: int) -> str:
    return "\n".join([HEADER] + [line(label, r) for label, d in runs for r in rows(d, every)])


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--run", action="append", required=True, metavar="LABEL=RUN_DIR")
    p.add_argument("--every", type=int, default=1000, help="rows at these step multiples (and the last step)")
    p.add_argument("--fusion", metavar="TEACHER_LABEL", help="the fusion-fit table, its first row the teacher, so labelled")
    p.add_argument("--docs", help="write the table into this page's pretrain_curve:SNIPPET block")
    p.add_argument("--snippet", default="curve")
    args = p.parse_args(argv)
    runs = []
    for spec in args.run:
        label, where = labelled(spec, "RUN_DIR")
        runs.append((label, Path(where)))
    text = fusion_table(runs, args.every, args.fusion) if args.fusion else table(runs, args.every)
    print(text)
    if args.docs:
        write_block(args.docs, f"<!-- pretrain_curve:{args.snippet} -->\n", END, text + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
