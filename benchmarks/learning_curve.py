"""Learning curves: val SR/SPL (95% CIs) of every checkpoint of one or more training runs, and a plot.

With ``--train NAME=CONFIG`` it first trains each config for ``--frames`` frames (all checkpoints
kept), e.g. ``il`` and ``ppo`` at equal frames on the embedded benchmark; with only ``--run
NAME=RUN_DIR`` it evaluates the checkpoints of existing runs. Evaluation is incremental: a
checkpoint already in the CSV is not evaluated again, so the script can follow a run in progress.

Each checkpoint is evaluated by ``rfsg eval`` (greedy, one env) on the shipped ``--split`` episodes
of ``--difficulty`` (the first ``--episodes`` of them, default all) with ``--max-steps``. Output in ``--out``: ``curve.csv`` (one row per run and
checkpoint: frames, wall clock, SR and SPL with their 95% intervals), ``curve.json`` and ``curve.png``.

usage:
  python benchmarks/learning_curve.py --train il=configs/il/film_64.yaml --train ppo=configs/results/baseline_64.yaml \\
      --frames 200000 --out outputs/learning_curve
  python benchmarks/learning_curve.py --run il=runs/il_film_64 --out docs/images/learning_curve
"""

from __future__ import annotations

import argparse
import csv
import json
import re
import subprocess
import sys
import tempfile
from pathlib import Path

from rfsg.bench.docs import write_block

REPO = Path(__file__).resolve().parent.parent
FIELDS = ("run", "checkpoint", "update", "frames", "wall_time_s", "episodes", "sr", "sr_lo", "sr_hi", "spl",
          "spl_lo", "spl_hi")


def _pairs(items: list[str], what: str) -> dict[str, str]:
    out = {}
    for item in items:
        if "=" not in item:
            raise SystemExit(f"{what} must be NAME=PATH, got {item!r}")
        name, path = item.split("=", 1)
        out[name] = path
    return out


def train(name: str, config: str, frames: int, run_dir: Path, every: int) -> None:
    cmd = [sys.executable, "-m", "rfsg", "train", "--config", config, f"train.run_dir={run_dir}",
           f"train.total_frames={frames}", f"train.checkpoint_interval={every}", "train.keep_checkpoints=1000",
           "train.progress=false"]
    if (run_dir / "ckpt" / "latest.pt").is_file():
        cmd.append("--resume")
    print(" ".join(cmd[1:]), flush=True)
    subprocess.run(cmd, check=True, cwd=REPO)


def evaluate(ckpt: Path, args) -> dict:
    import torch

    saved = torch.load(ckpt, map_location="cpu", weights_only=False)
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "summary.json"
        cmd = [sys.executable, "-m", "rfsg", "eval", "--checkpoint", str(ckpt), "--split", args.split,
               "--difficulty", args.difficulty, "--num-envs", "1", "--json", str(out), "--out", tmp,
               f"eval.max_steps={args.max_steps}"] + (["--episodes", str(args.episodes)] if args.episodes else [])
        subprocess.run(cmd, check=True, cwd=REPO, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        summary = json.loads(out.read_text())
    row = summary["overall"]
    c = saved["counters"]
    return {"checkpoint": ckpt.name, "update": c["update"], "frames": c["frames"],
            "wall_time_s": round(c["wall_time"], 1), "episodes": row["n"], "sr": row["sr"],
            "sr_lo": row["sr_ci95"][0], "sr_hi": row["sr_ci95"][1], "spl": row["spl"],
            "spl_lo": row["spl_ci95"][0] if row["spl_ci95"] else row["spl"],
            "spl_hi": row["spl_ci95"][1] if row["spl_ci95"] else row["spl"]}


def read_rows(path: Path) -> list[dict]:
    if not path.is_file():
        return []
    with open(path) as f:
        return [{k: (v if k in ("run", "checkpoint") else float(v)) for k, v in r.items()} for r in csv.DictReader(f)]


def plot(rows: list[dict], path: Path, title: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(10, 3.8))
    for name in sorted({r["run"] for r in rows}):
        rs = sorted((r for r in rows if r["run"] == name), key=lambda r: r["frames"])
        x = [r["frames"] / 1e3 for r in rs]
        for ax, key in zip(axes, ("sr", "spl")):
            ax.plot(x, [r[key] for r in rs], marker="o", label=name)
            ax.fill_between(x, [r[f"{key}_lo"] for r in rs], [r[f"{key}_hi"] for r in rs], alpha=0.2)
    for ax, key in zip(axes, ("SR", "SPL")):
        ax.set_xlabel("training frames (thousands)")
        ax.set_ylabel(f"{key} (95% CI)")
        ax.set_ylim(0, 1)
        ax.grid(alpha=0.3)
        ax.legend()
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def markdown(rows: list[dict], args) -> str:
    first = f" (first {args.episodes} episodes)" if getattr(args, "episodes", None) else ""
    lines = [f"{args.split} {args.difficulty}{first}, greedy, {args.max_steps}-step limit, 95% CIs "
             f"(written by benchmarks/learning_curve.py)", "",
             "| run | frames | wall clock | SR | SPL |", "|---|---|---|---|---|"]
    for r in sorted(rows, key=lambda r: (r["run"], r["frames"])):
        lines.append(f"| {r['run']} | {r['frames'] / 1e3:.0f}k | {r['wall_time_s'] / 60:.0f} min | "
                     f"{r['sr']:.2f} [{r['sr_lo']:.2f}, {r['sr_hi']:.2f}] | "
                     f"{r['spl']:.2f} [{r['spl_lo']:.2f}, {r['spl_hi']:.2f}] |")
    return "\n".join(lines) + "\n"


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--train", action="append", default=[], metavar="NAME=CONFIG")
    p.add_argument("--run", action="append", default=[], metavar="NAME=RUN_DIR")
    p.add_argument("--frames", type=int, default=200_000, help="with --train: frames per run")
    p.add_argument("--checkpoint-every", type=int, default=50, help="with --train: updates between checkpoints")
    p.add_argument("--split", default="val")
    p.add_argument("--difficulty", default="easy")
    p.add_argument("--max-steps", type=int, default=500)
    p.add_argument("--episodes", type=int, default=None, help="the first N episodes of the difficulty (default all)")
    p.add_argument("--out", default="outputs/learning_curve")
    p.add_argument("--docs", action="append", default=[], metavar="PAGE",
                   help="also write the table into this page's <!-- learning_curve:SNIPPET --> block")
    p.add_argument("--snippet", default="il_film_64", help="the snippet name in --docs pages")
    args = p.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    runs = {k: Path(v) for k, v in _pairs(args.run, "--run").items()}
    for name, config in _pairs(args.train, "--train").items():
        runs[name] = out / "runs" / name
        train(name, config, args.frames, runs[name], args.checkpoint_every)
    if not runs:
        raise SystemExit("nothing to do: give --train NAME=CONFIG and/or --run NAME=RUN_DIR")
    csv_path = out / "curve.csv"
    rows = read_rows(csv_path)
    done = {(r["run"], r["checkpoint"]) for r in rows}
    for name, run_dir in runs.items():
        ckpts = sorted((run_dir / "ckpt").glob("ckpt.*.pt"), key=lambda q: int(re.findall(r"\d+", q.name)[0]))
        if not ckpts:
            raise SystemExit(f"{run_dir}/ckpt holds no checkpoints")
        for ckpt in ckpts:
            if (name, ckpt.name) in done:
                continue
            row = {"run": name, **evaluate(ckpt, args)}
            print(f"{name} {ckpt.name}: {row['frames']:.0f} frames, SR {row['sr']:.3f} "
                  f"[{row['sr_lo']:.3f}, {row['sr_hi']:.3f}], SPL {row['spl']:.3f}", flush=True)
            rows.append(row)
            with open(csv_path, "w", newline="") as f:
                w = csv.DictWriter(f, FIELDS)
                w.writeheader()
                w.writerows(sorted(rows, key=lambda r: (r["run"], r["frames"])))
    (out / "curve.json").write_text(json.dumps(rows, indent=1) + "\n")
    table = markdown(rows, args)
    (out / "curve.md").write_text(table)
    for doc in args.docs:
        write_block(doc, f"<!-- learning_curve:{args.snippet} -->\n", "<!-- /learning_curve -->", table)
    plot(rows, out / "curve.png", f"{args.split} {args.difficulty}, greedy, {args.max_steps}-step limit")
    print(f"wrote {csv_path}, {out / 'curve.png'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
