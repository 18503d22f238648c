"""The searching expert's reference row (issue 22 item 3) beside the shortest-path oracle's, written into
docs/results.md: SR, SPL and mean steps on every shipped v1 split.

Runs ``rfsg eval --agent oracle --split S --num-envs 1 env.expert=E env.expert_stop_heading=15`` for E in
shortest and search (all aligned to the goal view before they STOP, so they differ only in what they
know), and search with the view rule (``env.search_view_yaw=60``: the goal counts as seen once a frame
shares its view, not once its position is in view), and the view rule that also counts the goal seen within
1 m at such a heading (``env.search_seen_within=1``: near the goal its position is beside or behind the
camera), then writes the table between
``<!-- search_table:rows -->`` and ``<!-- /search_table -->``.

usage: python benchmarks/search_table.py [--out outputs/search_table] [--from-json] [--docs docs/results.md]
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
from pathlib import Path

EXPERTS = {"shortest": ["env.expert=shortest"], "search": ["env.expert=search"],
           "search, view rule": ["env.expert=search", "env.search_view_yaw=60"],
           "search, view rule or within 1 m": ["env.expert=search", "env.search_view_yaw=60", "env.search_seen_within=1"]}
"""Row label -> the rfsg eval overrides of that expert."""
SPLITS = ("val", "test", "test_unseen")
REPO = Path(__file__).resolve().parent.parent


def _slug(expert: str) -> str:
    return expert.replace(", ", "_").replace(" ", "_")


def _json(out: Path, expert: str, split: str) -> Path:
    return out / f"{_slug(expert)}_{split}.json"


def run(out: Path, extra: list[str]) -> None:
    for expert, settings in EXPERTS.items():
        for split in SPLITS:
            path = _json(out, expert, split)
            cmd = [sys.executable, "-m", "rfsg", "eval", "--agent", "oracle", "--split", split, "--num-envs", "1",
                   "--out", str(out / f"{_slug(expert)}_{split}"), "--json", str(path), *settings,
                   "env.expert_stop_heading=15", *extra]
            print(" ".join(cmd[1:]), flush=True)
            subprocess.run(cmd, check=True, cwd=REPO)


def table(out: Path) -> str:
    lines = ["| expert | split | n | SR % | SPL % | mean steps |", "|---|---|---|---|---|---|"]
    for expert in EXPERTS:
        for split in SPLITS:
            o = json.loads(_json(out, expert, split).read_text())["overall"]
            lines.append(f"| {expert} | {split} | {o['n']} | {100 * o['sr']:.1f} | {100 * o['spl']:.1f} | "
                         f"{o['mean_steps']:.1f} |")
    return "\n".join(lines)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--out", default="outputs/search_table")
    p.add_argument("--from-json", action="store_true", help="reuse the JSON files in --out")
    p.add_argument("--docs", help="write the table into this page's search_table:rows block")
    p.add_argument("overrides", nargs="*", help="more rfsg eval overrides, e.g. env.resolution=64")
    args = p.parse_args(argv)
    out = Path(args.out)
    if not args.from_json:
        out.mkdir(parents=True, exist_ok=True)
        run(out, args.overrides)
    text = table(out)
    print(text)
    if args.docs:
        from rfsg.bench.docs import write_block

        write_block(args.docs, "<!-- search_table:rows -->\n", "<!-- /search_table -->", text + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
