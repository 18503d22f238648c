"""Generated measurements in the docs: the text between a start and an end marker is rewritten by the
script that measured it (benchmarks/*.py), so pages cannot drift from the numbers."""

from __future__ import annotations

import re
from pathlib import Path


def write_block(doc: str | Path, start: str, end: str, body: str) -> None:
    """Replace what lies between ``start`` and the next ``end`` in ``doc`` by ``body``; a page without
    the markers is an error that names them."""
    doc = Path(doc)
    pattern = re.compile(f"({re.escape(start)}).*?({re.escape(end)})", re.S)
    text = doc.read_text()
    if not pattern.search(text):
        raise SystemExit(f"{doc} has no {start.strip()} ... {end} block")
    doc.write_text(pattern.sub(lambda m: m.group(1) + body + m.group(2), text))


def labelled(spec: str, value: str) -> tuple[str, str]:
    """Split a table row given on the command line as ``LABEL=VALUE`` at its last ``=``, so that a label
    may hold one (``"A, test=..."``); ``value`` names what should follow, for the error."""
    label, sep, rest = spec.rpartition("=")
    if not sep or not label or not rest:
        raise SystemExit(f"{spec!r}: expected LABEL={value}")
    return label, rest
