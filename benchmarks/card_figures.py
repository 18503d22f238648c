"""The training budget of each shipped checkpoint (frames, updates, wall clock), written into its model
card and into docs/results.md from the card metadata inside the ``.pt`` (``payload["card"]``, which
``rfsg snapshot`` copies from the run's counters), so the pages cannot disagree with the file.

A block is whatever lies between ``<!-- card_figures:NAME -->`` and ``<!-- /card_figures -->``, NAME the
checkpoint's stem; the same text goes into every page that has the block.

usage: python benchmarks/card_figures.py [--docs]
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import torch

from rfsg.bench.docs import write_block

REPO = Path(__file__).resolve().parent.parent
CHECKPOINTS = REPO / "rfsg" / "data" / "checkpoints"
PAGES = ("docs/results.md",)


def card_of(path: Path) -> dict:
    return torch.load(path, map_location="cpu", weights_only=True)["card"]


def budget(card: dict) -> str:
    """``102,400 frames (200 updates) in 2,586 s, 40 frames/s``: the card's counters, rounded once here."""
    frames, seconds = int(card["frames"]), float(card["wall_clock_s"])
    return (f"{frames:,} frames ({int(card['updates'])} updates) in {seconds:,.0f} s, "
            f"{frames / seconds:.0f} frames/s")


def marker(name: str) -> tuple[str, str]:
    return f"<!-- card_figures:{name} -->", "<!-- /card_figures -->"


def pages_of(name: str) -> list[Path]:
    """The card itself and every page of PAGES that holds the checkpoint's block."""
    start = marker(name)[0]
    pages = [CHECKPOINTS / f"{name}.md", *(REPO / p for p in PAGES)]
    return [p for p in pages if p.is_file() and start in p.read_text()]


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--docs", action="store_true", help="write the blocks into the cards and docs/results.md")
    args = p.parse_args(argv)
    for path in sorted(CHECKPOINTS.glob("*.pt")):
        text = budget(card_of(path))
        print(f"{path.name}: {text}")
        if args.docs:
            for page in pages_of(path.stem):
                write_block(page, *marker(path.stem), text)
                print(f"  wrote {page.relative_to(REPO)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
