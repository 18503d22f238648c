"""Two agents on the same episodes, each run with several seeds: is the difference more than noise?

One seed's SR on 100 episodes has a 95% CI of about +-0.10, and two seeds of one agent have differed
by 0.13 (docs/results.md), so two agents' CIs overlap for any gain this project can reach in a session.
Pairing removes most of that: each episode's success (and SPL) is averaged over the agent's runs, the
per-episode differences B - A are taken, and their mean gets a seeded percentile bootstrap interval
(:func:`rfsg.eval.metrics.bootstrap_interval`) over episodes. Both sides must hold the same episodes, each
the same number of times.

usage: python benchmarks/paired_comparison.py --a "v2=RUN1/episodes.csv,RUN2/episodes.csv" \\
           --b "near=RUN3/episodes.csv,..." [--b ...] [--docs PAGE --snippet NAME]

A run is one ``rfsg eval`` per-episode CSV (a difficulty each); list every CSV of every seed, or name a
folder of ``benchmarks/stop_threshold.py`` runs (``LABEL=FOLDER``), which stands for its runs at
``--threshold`` with sampled moves for each of ``--seeds`` on each of ``--difficulties``. Each
``--b`` is a candidate, paired with the baseline ``--a``, two rows (SR, SPL) each, and with ``--outcomes``
two more: the share of runs that STOP wrongly (away from the goal) and that never STOP (the step limit). With
``--docs`` the table goes between ``<!-- paired_comparison:NAME -->`` and ``<!-- /paired_comparison -->``.
"""

from __future__ import annotations

import argparse
import importlib.util
import sys
from collections import Counter, defaultdict
from pathlib import Path

import numpy as np

from rfsg.bench.docs import labelled, write_block
from rfsg.eval.metrics import bootstrap_interval, read_csv

END = "<!-- /paired_comparison -->"
METRICS = {"sr": "SR", "spl": "SPL", "wrong_stop": "wrong STOPs", "no_stop": "never STOPs"}


def sweep_csvs(folder: str, threshold: float, seeds: list[int], difficulties: list[str]) -> list[str]:
    """A stop_threshold.py folder -> the per-episode CSVs of its sampled-moves runs, named as it names them."""
    spec = importlib.util.spec_from_file_location("stop_threshold", Path(__file__).with_name("stop_threshold.py"))
    sweep = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(sweep)
    return [str(sweep.run_dir(Path(folder), threshold, d, s) / "episodes.csv") for s in seeds for d in difficulties]


def agent_csvs(spec: str, args) -> tuple[str, list[str]]:
    """LABEL=CSV,CSV,... or LABEL=FOLDER (its runs at ``args.threshold`` for ``args.seeds`` on
    ``args.difficulties``) -> (label, the CSVs)."""
    label, value = labelled(spec, "CSV,CSV,... or FOLDER")
    if Path(value).is_dir():
        return label, sweep_csvs(value, args.threshold, [int(s) for s in args.seeds.split(",")], args.difficulties.split(","))
    return label, [c for c in value.split(",") if c]


def per_episode(csvs: list[str]) -> dict[str, dict[str, float]]:
    """-> {episode_id: {"sr", "spl", "wrong_stop", "no_stop", "runs"}}: each episode's mean over the runs that hold it."""
    runs: dict[str, list] = defaultdict(list)
    for path in csvs:
        if not Path(path).is_file():
            raise SystemExit(f"{path}: no such per-episode CSV (rfsg eval --out DIR writes DIR/episodes.csv)")
        for r in read_csv(path):
            runs[r.episode_id].append(r)
    return {e: {"sr": float(np.mean([r.success for r in rs])), "spl": float(np.mean([r.spl for r in rs])),
                "wrong_stop": float(np.mean([r.stopped and not r.success for r in rs])),
                "no_stop": float(np.mean([not r.stopped for r in rs])), "runs": len(rs)} for e, rs in runs.items()}


def compare(a: dict, b: dict) -> dict:
    """Paired B - A over the episodes both hold; raises SystemExit if they hold different ones."""
    if set(a) != set(b):
        only_a, only_b = sorted(set(a) - set(b)), sorted(set(b) - set(a))
        raise SystemExit(f"the two sides hold different episodes: only in A {only_a[:3]} ({len(only_a)}), "
                         f"only in B {only_b[:3]} ({len(only_b)}); give each side the same difficulties")
    for side, name in ((a, "A"), (b, "B")):
        counts = Counter(v["runs"] for v in side.values())
        if len(counts) > 1:
            raise SystemExit(f"side {name} runs its episodes unequal numbers of times {dict(counts)}: "
                             f"give every seed's CSV of every difficulty")
    ids = sorted(a)
    out = {"episodes": len(ids), "runs_a": a[ids[0]]["runs"], "runs_b": b[ids[0]]["runs"]}
    for key in METRICS:
        xa = np.array([a[e][key] for e in ids])
        xb = np.array([b[e][key] for e in ids])
        out[key] = {"a": float(xa.mean()), "b": float(xb.mean()), "diff": float((xb - xa).mean()),
                    "ci95": bootstrap_interval(xb - xa)}
    return out


def table(label_a: str, rows: list[tuple[str, dict]], outcomes: bool = False) -> str:
    """``rows``: (candidate label, :func:`compare` result) each, all against the baseline ``label_a``; with
    ``outcomes`` the wrong-STOP and never-STOP rows too."""
    c0 = rows[0][1]
    lines = [f"{c0['episodes']} episodes, {c0['runs_a']} runs each of the baseline {label_a}; paired bootstrap over "
             f"episodes (written by benchmarks/paired_comparison.py)", "",
             f"| candidate | runs an episode | metric | {label_a} | candidate | candidate − {label_a} [95% CI] | beyond noise |",
             "|---|---|---|---|---|---|---|"]
    for label_b, c in rows:
        for key in list(METRICS)[:4 if outcomes else 2]:
            m, name = c[key], METRICS[key]
            lo, hi = m["ci95"]
            verdict = "yes, higher" if lo > 0 else "yes, lower" if hi < 0 else "no"
            lines.append(f"| {label_b} | {c['runs_b']} | {name} | {m['a']:.3f} | {m['b']:.3f} | "
                         f"{m['diff']:+.3f} [{lo:+.3f}, {hi:+.3f}] | {verdict} |")
    return "\n".join(lines)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--a", required=True, help="LABEL=CSV,CSV,... (the baseline)")
    p.add_argument("--b", required=True, action="append", help="LABEL=CSV,CSV,... (a candidate; repeatable)")
    p.add_argument("--seeds", default="101,1", help="LABEL=FOLDER: the sampled-moves seeds to read")
    p.add_argument("--difficulties", default="easy,medium", help="LABEL=FOLDER: the difficulties to read")
    p.add_argument("--threshold", type=float, default=0.5, help="with --seeds: the model.stop_threshold of the runs read in each folder")
    p.add_argument("--outcomes", action="store_true", help="add rows for the shares of wrong STOPs and of runs that never STOP")
    p.add_argument("--docs", help="markdown page with a <!-- paired_comparison:NAME --> block")
    p.add_argument("--snippet", default="comparison")
    args = p.parse_args(argv)
    def side(spec):
        label, csvs = agent_csvs(spec, args)
        return label, per_episode(csvs)

    label_a, a = side(args.a)
    text = table(label_a, [(label_b, compare(a, b)) for label_b, b in map(side, args.b)], args.outcomes)
    print(text)
    if args.docs:
        write_block(args.docs, f"<!-- paired_comparison:{args.snippet} -->\n", END, text + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
