"""Render the summary JSONs of `make results` (rfsg eval --json) as the markdown table of docs/results.md.

usage: python benchmarks/results_table.py outputs/results > table.md
"""

import json
import sys
from pathlib import Path

AGENTS = ("random", "film", "rfsg", "oracle")
SPLITS = ("val", "test", "test_unseen")


def cell(rate: float, ci) -> str:
    ci = f" [{100 * ci[0]:.1f}, {100 * ci[1]:.1f}]" if ci else ""
    return f"{100 * rate:.1f}{ci}"


def main(folder: str) -> None:
    root = Path(folder)
    print("| agent | split | n | SR % [95% CI] | SPL % [95% CI] | SR easy / medium / hard % |")
    print("|---|---|---|---|---|---|")
    for agent in AGENTS:
        for split in SPLITS:
            path = root / f"{agent}_{split}.json"
            if not path.is_file():
                continue
            summary = json.loads(path.read_text())
            o, by = summary["overall"], summary["by_difficulty"]
            bins = " / ".join(f"{100 * by[d]['sr']:.0f}" for d in ("easy", "medium", "hard") if d in by)
            print(f"| {agent} | {split} | {o['n']} | {cell(o['sr'], o['sr_ci95'])} | "
                  f"{cell(o['spl'], o['spl_ci95'])} | {bins} |")


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "outputs/results")
