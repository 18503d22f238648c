"""Env throughput benchmark (same as ``rfsg bench env``): steps/s single-process and vectorised, 64 and 128 px.

    python benchmarks/env_throughput.py --json env.json
    python benchmarks/env_throughput.py --versions --docs   # v0 / v1 / FourRooms side by side into docs/envs.md
    python benchmarks/env_throughput.py --readme            # README's env row from the table in docs/envs.md

``--docs`` writes the table into docs/envs.md and README's env row (``<!-- versions_bench:readme -->``)
from the same records; ``--readme`` rewrites only the row, from the table already in docs/envs.md.
"""

import argparse
import os
import subprocess
from pathlib import Path

from rfsg.bench.docs import write_block
from rfsg.envs.bench import compare, run

REPO = Path(__file__).resolve().parent.parent
START, END = "<!-- versions_bench -->", "<!-- /versions_bench -->"
README_START = "<!-- versions_bench:readme -->"
LABELS = {
    "fourrooms": "MiniWorld-FourRooms-v0 (its own 4× MSAA, no detections)",
    "v0": "v0 (4× MSAA, its default)",
    "v1 msaa4": "v1 with 4× MSAA (`env.msaa=4`)",
    "v0 msaa1": "v0 without MSAA (`env.msaa=1`)",
    "v1": "**v1 (default: no MSAA)**",
    "v1 no det": "v1 without detections (`env.detections=false`)",
}


def versions_table(records: list[dict], meta: str) -> str:
    lines = ["", "| setting, 128 px | steps/s | ms/step | CPU ms/step | × FourRooms |", "|---|---|---|---|---|"]
    for r in records:
        lines.append(f"| {LABELS[r['setting']]} | {r['steps_per_s']:.0f} | {r['ms_per_step']:.2f} | "
                     f"{r['cpu_ms_per_step']:.2f} | {r['ratio_to_fourrooms']:.2f} |")
    return "\n".join(lines + ["", meta, ""])


def records_from_table(text: str) -> list[dict]:
    """The records of a table that :func:`versions_table` wrote, at the precision it prints."""
    setting = {label: name for name, label in LABELS.items()}
    records = []
    for line in text.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) == 5 and cells[0] in setting:
            records.append({"setting": setting[cells[0]], "steps_per_s": float(cells[1]), "ms_per_step": float(cells[2]),
                            "cpu_ms_per_step": float(cells[3]), "ratio_to_fourrooms": float(cells[4])})
    return records


def readme_cell(records: list[dict]) -> str:
    """README's env row: v1 (default) and v0 against FourRooms, as the table prints them."""
    by = {r["setting"]: r for r in records}
    v1, v0, fr = by["v1"], by["v0"], by["fourrooms"]
    return (f"v1 {v1['steps_per_s']:.0f} steps/s = {v1['ratio_to_fourrooms']:.2f}× MiniWorld's own FourRooms "
            f"measured beside it ({fr['steps_per_s']:.0f} steps/s); v0 {v0['ratio_to_fourrooms']:.2f}× "
            f"(docs/envs.md)")


def docs_table(page: Path = REPO / "docs" / "envs.md") -> str:
    return page.read_text().split(START, 1)[1].split(END, 1)[0]


if __name__ == "__main__":
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--json", help="write one record per setting (resolution, num_envs, steps_per_s, ...)")
    p.add_argument("--steps", type=int, default=1000, help="timed steps per setting")
    p.add_argument("--resolutions", type=int, nargs="+", default=[64, 128])
    p.add_argument("--num-envs", type=int, nargs="+", default=[1, 2, 4])
    p.add_argument("--versions", action="store_true", help="only the side-by-side comparison at 128 px")
    p.add_argument("--rounds", type=int, default=3, help="--versions: interleaved rounds, best of each")
    p.add_argument("--docs", action="store_true", help="--versions: write the table into docs/envs.md and README's row")
    p.add_argument("--readme", action="store_true", help="only README's row, from the table in docs/envs.md")
    a = p.parse_args()
    if a.readme:
        cell = readme_cell(records_from_table(docs_table()))
        write_block(REPO / "README.md", README_START, END, cell)
        print(f"wrote README.md: {cell}")
    elif not a.versions:
        run(a.resolutions, a.num_envs, a.steps, a.json)
    else:
        records = compare(128, a.steps, a.rounds)
        rev = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True, cwd=REPO).stdout.strip()
        meta = (f"*`python benchmarks/env_throughput.py --versions --steps {a.steps} --docs`: {a.rounds} interleaved "
                f"rounds, best of each; load average {os.getloadavg()[0]:.1f} at the end; git {rev or 'unknown'}.*")
        text = versions_table(records, meta)
        print(text)
        if a.docs:
            write_block(REPO / "docs" / "envs.md", START, END, text)
            write_block(REPO / "README.md", README_START, END, readme_cell(records))
            print("wrote docs/envs.md and README.md")
