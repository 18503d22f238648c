"""The README's test count (issue 23 item 6), from pytest's own collection, so the page cannot drift.

For each suite of ``make test`` (the main venv, ``.venv-yolo``'s ``-m yolo`` and ``.venv-habitat``'s
``-m habitat_lab``, as the Makefile runs them) it runs ``pytest --collect-only -q`` and reads the count
pytest prints, then writes one sentence between ``<!-- test_count -->`` and ``<!-- /test_count -->``.

usage: python benchmarks/test_count.py [--docs README.md]
"""

from __future__ import annotations

import argparse
import os
import re
import subprocess
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
SUITES = (  # (name, python, pytest arguments, extra environment), as the Makefile's test target
    ("main", ".venv/bin/python", [], {}),
    ("YOLO", ".venv-yolo/bin/python", ["-m", "yolo", "tests/detect"], {}),
    ("habitat-lab", ".venv-habitat/bin/python", ["-m", "habitat_lab", "tests/envs/habitat/test_habitat_lab_reader.py"],
     {"RFSG_HABITAT_LAB": "1", "RFSG_MAIN_PYTHON": str(REPO / ".venv/bin/python")}),
)


def collected(output: str) -> int:
    """The count of ``pytest --collect-only -q``'s last line: "598 tests collected" or "11/28 tests
    collected (17 deselected)"."""
    m = re.search(r"(\d+)(?:/\d+)? tests? collected", output)
    if m is None:
        raise ValueError(f"no test count in pytest's output: {output[-500:]!r}")
    return int(m.group(1))


def count(python: str, args: list[str], env: dict) -> int:
    done = subprocess.run([str(REPO / python), "-m", "pytest", "--collect-only", "-q", *args], cwd=REPO,
                          capture_output=True, text=True, env={**os.environ, **env})
    return collected(done.stdout)


def sentence(counts: dict[str, int]) -> str:
    parts = [f"{n} tests in the main venv" if name == "main" else f"{n} in the {name} venv" for name, n in counts.items()]
    return "`make test` runs " + ", ".join(parts[:-1]) + " and " + parts[-1] + "."


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--docs", help="write the sentence into this page's test_count block")
    args = p.parse_args(argv)
    text = sentence({name: count(py, a, env) for name, py, a, env in SUITES})
    print(text)
    if args.docs:
        from rfsg.bench.docs import write_block

        write_block(args.docs, "<!-- test_count -->", "<!-- /test_count -->", text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
