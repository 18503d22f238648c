"""`rfsg bench env --versions` / benchmarks/env_throughput.py: every setting runs, ratios are to FourRooms,
and the docs hold the table the script writes."""

import importlib.util
from pathlib import Path

import pytest

from rfsg.envs.bench import compare

REPO = Path(__file__).resolve().parents[2]
spec = importlib.util.spec_from_file_location("env_throughput", REPO / "benchmarks" / "env_throughput.py")
env_throughput = importlib.util.module_from_spec(spec)
spec.loader.exec_module(env_throughput)


def test_compare_runs_every_setting_against_fourrooms(capsys):
    records = compare(resolution=32, steps=20, rounds=1)
    by = {r["setting"]: r for r in records}
    assert set(by) == set(env_throughput.LABELS)
    assert by["fourrooms"]["ratio_to_fourrooms"] == 1.0
    for r in records:
        assert r["ratio_to_fourrooms"] == pytest.approx(r["steps_per_s"] / by["fourrooms"]["steps_per_s"], abs=1e-3)
    assert by["v1"]["version"] == "v1" and by["v1"]["detections"] and not by["v1 no det"]["detections"]
    assert by["v0"]["msaa"] == 4 and by["v1"]["msaa"] == 1


def test_versions_table_has_a_row_per_setting():
    recs = [{"setting": s, "steps_per_s": 100.0 + k, "ms_per_step": 1.0, "cpu_ms_per_step": 0.9,
             "ratio_to_fourrooms": 1.0 - k / 10} for k, s in enumerate(env_throughput.LABELS)]
    text = env_throughput.versions_table(recs, "*meta*")
    rows = [line for line in text.splitlines() if line.startswith("| ")]
    assert len(rows) == 1 + len(recs) and "| **v1 (default: no MSAA)** | 104 | 1.00 | 0.90 | 0.60 |" in rows
    assert text.splitlines()[-1] == "*meta*"


def test_the_docs_hold_the_versions_table():
    src = (REPO / "docs" / "envs.md").read_text()
    assert env_throughput.START in src and env_throughput.END in src
    block = src.split(env_throughput.START, 1)[1].split(env_throughput.END, 1)[0]
    assert "benchmarks/env_throughput.py --versions" in block, "run benchmarks/env_throughput.py --versions --docs"
