"""Render `rfsg eval --json` summaries as the markdown tables of docs/results.md.

usage:
  python benchmarks/results_table.py outputs/results > table.md
      every {agent}_{split}.json of `make results` in a folder, one row each;
  python benchmarks/results_table.py --row "RFSG, test=runs/eval/rfsg-test.json" ... [--docs PAGE --snippet NAME]
      one row per (label, summary) with SR and SPL and their 95% CIs per difficulty and overall; with
      --docs the table replaces what lies between <!-- results_table:NAME --> and <!-- /results_table -->;
  python benchmarks/results_table.py --pool OUT.json RUN_A/episodes.csv RUN_B/episodes.csv ...
      one summary of the episodes of several `rfsg eval` runs of one agent (e.g. a split run one
      difficulty at a time), with the settings and meta of the summary.json beside the first CSV.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from rfsg.bench.docs import labelled, write_block

AGENTS = ("random", "film", "rfsg", "oracle")
SPLITS = ("val", "test", "test_unseen")
DIFFICULTIES = ("easy", "medium", "hard")


def cell(rate: float, ci) -> str:
    ci = f" [{100 * ci[0]:.1f}, {100 * ci[1]:.1f}]" if ci else ""
    return f"{100 * rate:.1f}{ci}"


def folder_table(folder: str) -> str:
    root = Path(folder)
    lines = ["| agent | split | n | SR % [95% CI] | SPL % [95% CI] | SR easy / medium / hard % |",
             "|---|---|---|---|---|---|"]
    for agent in AGENTS:
        for split in SPLITS:
            path = root / f"{agent}_{split}.json"
            if not path.is_file():
                continue
            summary = json.loads(path.read_text())
            o, by = summary["overall"], summary["by_difficulty"]
            bins = " / ".join(f"{100 * by[d]['sr']:.0f}" for d in DIFFICULTIES if d in by)
            lines.append(f"| {agent} | {split} | {o['n']} | {cell(o['sr'], o['sr_ci95'])} | "
                         f"{cell(o['spl'], o['spl_ci95'])} | {bins} |")
    return "\n".join(lines)


def rows_table(rows: list[tuple[str, Path]]) -> str:
    """One row per summary: SR and SPL [95% CI] for each difficulty present, then overall."""
    summaries = [(label, json.loads(path.read_text())) for label, path in rows]
    bins = [d for d in DIFFICULTIES if any(d in s["by_difficulty"] for _, s in summaries)]
    head = ["agent", "n"] + [f"{d} {m}" for d in bins for m in ("SR %", "SPL %")] + ["overall SR %", "overall SPL %"]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for label, s in summaries:
        cells = [label, str(s["overall"]["n"])]
        for d in bins:
            b = s["by_difficulty"].get(d)
            cells += ["–", "–"] if b is None else [cell(b["sr"], b["sr_ci95"]), cell(b["spl"], b["spl_ci95"])]
        o = s["overall"]
        cells += [cell(o["sr"], o["sr_ci95"]), cell(o["spl"], o["spl_ci95"])]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def pool(out: Path, csvs: list[Path]) -> dict:
    """Write (and return) the summary of the episodes of ``csvs`` as one run."""
    from rfsg.eval.metrics import read_csv, summarize, write_json

    first = json.loads((csvs[0].parent / "summary.json").read_text())
    meta = {k: v for k, v in first.items() if k not in ("format", "overall", "by_difficulty", "settings")}
    settings = {k: v for k, v in first["settings"].items() if k not in ("sr_interval", "spl_interval")}
    results = [r for path in csvs for r in read_csv(path)]
    ids = [r.episode_id for r in results]
    if len(set(ids)) != len(ids):
        raise ValueError(f"--pool: an episode appears twice in {[str(c) for c in csvs]}")
    summary = summarize(results, settings, {**meta, "pooled_from": [str(c) for c in csvs]},
                        first["settings"].get("spl_interval", "t"))
    write_json(summary, out)
    return summary


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("folder", nargs="?", help="a `make results` folder of {agent}_{split}.json")
    p.add_argument("--row", action="append", default=[], metavar="LABEL=SUMMARY.json",
                   help="a row: its label and an `rfsg eval --json` summary (repeatable, in order)")
    p.add_argument("--docs", action="append", default=[], help="write the table into this page's block")
    p.add_argument("--snippet", default="agents", help="the block name in --docs pages")
    p.add_argument("--pool", nargs="+", metavar=("OUT.json", "CSV"),
                   help="write one summary of the episodes.csv files of several runs of one agent, and stop")
    args = p.parse_args(argv)
    if args.pool:
        if len(args.pool) < 2:
            p.error("--pool OUT.json CSV [CSV ...]")
        o = pool(Path(args.pool[0]), [Path(c) for c in args.pool[1:]])["overall"]
        print(f"{args.pool[0]}: {o['n']} episodes, SR {o['sr']:.3f}, SPL {o['spl']:.3f}")
        return 0
    if args.row:
        rows = []
        for item in args.row:
            label, path = labelled(item, "SUMMARY.json")
            if not Path(path).is_file():
                p.error(f"--row {item!r}: {path} is not a file")
            rows.append((label, Path(path)))
        table = rows_table(rows)
    elif args.folder:
        table = folder_table(args.folder)
    else:
        p.error("give a results folder or --row LABEL=SUMMARY.json")
    print(table)
    for doc in args.docs:
        write_block(doc, f"<!-- results_table:{args.snippet} -->\n", "<!-- /results_table -->", table + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
