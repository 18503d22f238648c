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


def test_table_reads_back_at_its_precision():
    recs = [{"setting": s, "steps_per_s": 100.0 + k, "ms_per_step": 1.25, "cpu_ms_per_step": 0.5 + k / 100,
             "ratio_to_fourrooms": round(1.0 - k / 7, 3)} for k, s in enumerate(env_throughput.LABELS)]
    back = env_throughput.records_from_table(env_throughput.versions_table(recs, "*meta*"))
    assert [r["setting"] for r in back] == list(env_throughput.LABELS)
    for r, b in zip(recs, back):
        assert b["steps_per_s"] == round(r["steps_per_s"]) and b["ratio_to_fourrooms"] == round(r["ratio_to_fourrooms"], 2)
    # the README row is the same from the records and from the table they print
    assert env_throughput.readme_cell(back) == env_throughput.readme_cell(recs)
    assert env_throughput.readme_cell(recs).startswith("v1 104 steps/s = 0.43× MiniWorld's own FourRooms")


def test_readme_env_row_is_the_docs_table():
    """README's env row is written from the table in docs/envs.md (--docs writes both from one run)."""
    readme = (REPO / "README.md").read_text()
    row = readme.split(env_throughput.README_START, 1)[1].split(env_throughput.END, 1)[0]
    records = env_throughput.records_from_table(env_throughput.docs_table())
    assert {r["setting"] for r in records} == set(env_throughput.LABELS)
    want = env_throughput.readme_cell(records)
    assert row == want, "run python benchmarks/env_throughput.py --readme"
    # negative control: a table re-measured without rewriting the README (v1 one step/s faster) fails
    remeasured = [dict(r, steps_per_s=r["steps_per_s"] + 1) if r["setting"] == "v1" else r for r in records]
    assert env_throughput.readme_cell(remeasured) != row
