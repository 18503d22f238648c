"""Tune ``model.stop_threshold`` of a stop-switch checkpoint on ``val`` (issue 22 item 2), never on test.

For each threshold it runs ``rfsg eval --checkpoint C --split val --difficulty D
model.stop_threshold=X`` on each named difficulty (greedy, the default 500-step limit), pools the
difficulties' per-episode results, and prints one row per threshold: SR and SPL with 95% CIs, mean
steps, episodes at the step limit, and STOPs taken away from the goal. The chosen threshold is the
highest SR, then the highest SPL; it is printed last and written into ``--json``.

usage: python benchmarks/stop_threshold.py --checkpoint C [--thresholds 0.5,0.3,0.2,0.1,0.05]
           [--difficulties easy,medium] [--moves-seeds 0,1] [--out outputs/stop_threshold]
           [--docs PAGE --snippet NAME]

With ``--moves-seeds`` every threshold is also run with greedy STOP and sampled moves
(``rfsg eval --sample-moves --seed S``, ``eval.sample_moves``), one row per seed; the chosen row may be
either kind. A run whose per-episode CSV exists in ``--out`` is not run again; with ``--existing`` nothing
is run and only the finished (threshold, seed) pairs get rows.

With ``--docs`` the table goes between ``<!-- stop_threshold:NAME -->`` and ``<!-- /stop_threshold -->``.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
END = "<!-- /stop_threshold -->"


def run_dir(out: Path, threshold: float, difficulty: str, moves_seed: int | None = None) -> Path:
    """The folder of one run of a sweep in ``out`` (benchmarks/paired_comparison.py reads sweeps by it too)."""
    kind = "" if moves_seed is None else f"_moves_s{moves_seed}"
    return Path(out) / f"t{threshold:g}{kind}_{difficulty}"


def run(checkpoint: str, threshold: float, difficulty: str, out: Path, moves_seed: int | None = None) -> Path:
    """One ``rfsg eval`` (greedy, or with ``moves_seed`` greedy STOP and sampled moves); -> its per-episode CSV."""
    where = run_dir(out, threshold, difficulty, moves_seed)
    csv = where / "episodes.csv"
    if not csv.is_file():
        moves = [] if moves_seed is None else ["--sample-moves", "--seed", str(moves_seed)]
        cmd = [sys.executable, "-m", "rfsg", "eval", "--checkpoint", checkpoint, "--split", "val", "--difficulty",
               difficulty, "--out", str(where), "--num-envs", "1", *moves, f"model.stop_threshold={threshold:g}"]
        print(" ".join(cmd[2:]), flush=True)
        subprocess.run(cmd, check=True, cwd=REPO)
    return csv


def row(csvs: list[Path], threshold: float, max_steps: int, moves_seed: int | None = None) -> dict:
    from rfsg.eval.metrics import aggregate, read_csv

    results = [r for c in csvs for r in read_csv(c)]
    out = {"threshold": threshold, "moves_seed": moves_seed, **aggregate(results)}
    out["at_step_limit"] = sum(r.steps >= max_steps for r in results)
    out["wrong_stops"] = sum(r.stopped and not r.success for r in results)
    return out


def best(rows: list[dict]) -> dict:
    return max(rows, key=lambda r: (r["sr"], r["spl"], -r["threshold"]))


def mode(r: dict) -> str:
    return "greedy" if r.get("moves_seed") is None else f"greedy STOP, sampled moves (seed {r['moves_seed']})"


def table(rows: list[dict], checkpoint: str, difficulties: list[str]) -> str:
    kinds = {mode(r) for r in rows}
    both = len(kinds) > 1 or kinds != {"greedy"}
    lines = [f"`{checkpoint}`, val {' + '.join(difficulties)}" + ("" if both else ", greedy")
             + " (written by benchmarks/stop_threshold.py)", "",
             "| model.stop_threshold |" + (" actions |" if both else "") + " n | SR [95% CI] | SPL [95% CI] | "
             "mean steps | at step limit | wrong STOPs |",
             "|---|" + ("---|" if both else "") + "---|---|---|---|---|---|"]
    for r in rows:
        sr, spl = r["sr_ci95"], r["spl_ci95"]
        lines.append(f"| {r['threshold']:g} |" + (f" {mode(r)} |" if both else "") + f" {r['n']} | {r['sr']:.2f} "
                     f"[{sr[0]:.2f}, {sr[1]:.2f}] | {r['spl']:.2f} [{max(spl[0], 0):.2f}, {spl[1]:.2f}] | "
                     f"{r['mean_steps']:.0f} | {r['at_step_limit']} | {r['wrong_stops']} |")
    b = best(rows)
    kind = "greedy" if b.get("moves_seed") is None else "greedy STOP, sampled moves"  # a seed is not a setting
    lines += ["", f"Chosen on val: **{b['threshold']:g}**" + (f", {kind}" if both else "") + " (highest SR, then SPL)."]
    return "\n".join(lines)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--checkpoint", required=True)
    p.add_argument("--thresholds", default="0.5,0.3,0.2,0.1,0.05")
    p.add_argument("--difficulties", default="easy,medium")
    p.add_argument("--moves-seeds", default="", help="also run each threshold with sampled moves, one row per seed")
    p.add_argument("--existing", action="store_true",
                   help="run nothing: rows only for the (threshold, seed) runs whose CSVs are in --out")
    p.add_argument("--out", default="outputs/stop_threshold")
    p.add_argument("--json", help="write the rows and the chosen threshold here (default OUT/sweep.json)")
    p.add_argument("--docs", help="write the table into this page's stop_threshold:SNIPPET block")
    p.add_argument("--snippet", default="sweep")
    args = p.parse_args(argv)
    from rfsg.config import Config

    thresholds = [float(t) for t in args.thresholds.split(",")]
    bad = [t for t in thresholds if not 0.0 < t < 1.0]
    if bad:
        p.error(f"--thresholds are probabilities in (0, 1), got {bad}")
    difficulties = args.difficulties.split(",")
    out = Path(args.out)
    max_steps = Config().eval.max_steps
    seeds = [None] + [int(x) for x in args.moves_seeds.split(",") if x]
    def done(t, s):
        return all((run_dir(out, t, d, s) / "episodes.csv").is_file() for d in difficulties)

    rows = [row([run(args.checkpoint, t, d, out, s) for d in difficulties], t, max_steps, s)
            for t in thresholds for s in seeds if not args.existing or done(t, s)]
    if not rows:
        p.error(f"--existing: no finished runs in {out}")
    text = table(rows, args.checkpoint, difficulties)
    print(text)
    chosen = best(rows)
    Path(args.json or out / "sweep.json").write_text(json.dumps(
        {"rows": rows, "chosen": chosen["threshold"], "chosen_moves_seed": chosen["moves_seed"]}, indent=2))
    if args.docs:
        from rfsg.bench.docs import write_block

        write_block(args.docs, f"<!-- stop_threshold:{args.snippet} -->\n", END, text + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
