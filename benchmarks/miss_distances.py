"""Where an agent's misses end: how far from the goal its wrong STOPs are, and its runs that never STOP.

A wrong STOP at 1.1 m and one at 4 m are different failures: the first is the switch firing on the success
radius (a view the camera can hardly tell from the goal's), the second a view mistaken for another. The same
for the runs that reach the step limit: ending within the success distance means the agent found the goal and
did not stop; far away, that it never found it. For each agent, over all its runs (every seed's CSV of every
difficulty), the table gives the count and share of each kind of miss, the quartiles of their geodesic distance
to the goal at the end (``distance_to_goal`` in the per-episode CSV), and the share near the goal.

usage: python benchmarks/miss_distances.py --agent "v2=CSV,CSV,..." [--agent "off=FOLDER" ...]
           [--seeds 101,1,2] [--difficulties easy,medium] [--threshold 0.5] [--near 1.5]
           [--docs PAGE --snippet NAME]

An agent is given as in benchmarks/paired_comparison.py: its CSVs, or a folder of ``stop_threshold.py`` runs
read at ``--threshold`` for each of ``--seeds`` on each of ``--difficulties``. With ``--docs`` the table goes
between ``<!-- miss_distances:NAME -->`` and ``<!-- /miss_distances -->``.
"""

from __future__ import annotations

import argparse
import importlib.util
import sys
from pathlib import Path

import numpy as np

from rfsg.bench.docs import write_block
from rfsg.eval.metrics import read_csv

END = "<!-- /miss_distances -->"


def misses(csvs: list[str], near: float) -> dict:
    """-> {"runs", "wrong": {...}, "never": {...}}: each kind's count, share of runs, distance quartiles (m),
    and share ending within ``near`` (wrong STOPs) or within the success distance (never-STOPs; the runs'
    own success distance is not in the CSV, so the benchmark's 1 m)."""
    rows = []
    for path in csvs:
        if not Path(path).is_file():
            raise SystemExit(f"{path}: no such per-episode CSV (rfsg eval --out DIR writes DIR/episodes.csv)")
        rows += read_csv(path)
    out = {"runs": len(rows)}
    for kind, pick, within in (("wrong", lambda r: r.stopped and not r.success, near),
                               ("never", lambda r: not r.stopped, 1.0)):
        d = np.array([r.distance_to_goal for r in rows if pick(r)])
        out[kind] = {"n": len(d), "share": len(d) / max(len(rows), 1),
                     "quartiles": [float(q) for q in np.percentile(d, [25, 50, 75])] if len(d) else None,
                     "near": float((d < within).mean()) if len(d) else None}
    return out


def _cells(m: dict) -> str:
    if not m["n"]:
        return "0 (0.000) | – | – "
    q1, q2, q3 = m["quartiles"]
    return f"{m['n']} ({m['share']:.3f}) | {q2:.2f} [{q1:.2f}, {q3:.2f}] | {m['near']:.2f} "


def table(rows: list[tuple[str, dict]], near: float) -> str:
    lines = ["Over all runs of each agent (written by benchmarks/miss_distances.py); distances are geodesic, to the "
             "goal, at the episode's end; median [quartiles]", "",
             f"| agent | runs | wrong STOPs (share) | their distance (m) | within {near:g} m "
             "| never STOPs (share) | their end distance (m) | within 1 m |",
             "|---|---|---|---|---|---|---|---|"]
    for label, m in rows:
        lines.append(f"| {label} | {m['runs']} | {_cells(m['wrong'])}| {_cells(m['never'])}|")
    return "\n".join(lines)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--agent", required=True, action="append", help="LABEL=CSV,CSV,... or LABEL=FOLDER (repeatable)")
    p.add_argument("--seeds", default="101,1", help="LABEL=FOLDER: the sampled-moves seeds to read")
    p.add_argument("--difficulties", default="easy,medium", help="LABEL=FOLDER: the difficulties to read")
    p.add_argument("--threshold", type=float, default=0.5, help="LABEL=FOLDER: the model.stop_threshold of the runs")
    p.add_argument("--near", type=float, default=1.5, help="metres: the wrong STOPs counted as near the goal")
    p.add_argument("--docs", help="markdown page with a <!-- miss_distances:NAME --> block")
    p.add_argument("--snippet", default="misses")
    args = p.parse_args(argv)
    spec = importlib.util.spec_from_file_location("paired_comparison", Path(__file__).with_name("paired_comparison.py"))
    paired = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(paired)
    rows = [(label, misses(csvs, args.near)) for label, csvs in (paired.agent_csvs(a, args) for a in args.agent)]
    text = table(rows, args.near)
    print(text)
    if args.docs:
        write_block(args.docs, f"<!-- miss_distances:{args.snippet} -->\n", END, text + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
