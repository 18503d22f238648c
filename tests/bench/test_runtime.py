"""``rfsg bench model``: the table's records and their fields (timings themselves are never asserted)."""

import importlib.util
import json

from rfsg.cli import main
from rfsg.bench.runtime import ROWS, format_table


def test_bench_model_writes_one_record_per_row_and_column(tmp_path, capsys):
    out = tmp_path / "model.json"
    assert main(["bench", "model", "--resolution", "64", "--threads", "1", "--backends", "reference,fast",
                 "--rounds", "1", "--iters", "1", "--iters16", "1", "--no-gpu", "--json", str(out)]) == 0
    result = json.loads(out.read_text())
    records = result["records"]
    for r in records:
        assert {"row", "device", "threads", "median_ms", "p90_ms", "steps_per_s", "backend", "cpu_ms"} <= set(r)
        assert r["device"] == "cpu" and r["threads"] == 1 and r["p90_ms"] >= r["median_ms"] > 0
    rows = {(r["row"], r["backend"]) for r in records}
    for row in ("baseline", "fusion", "scene_graph"):
        assert (row, "reference") in rows and (row, "fast") in rows
    assert ("distillation", "train_forward") in rows
    assert {("node_encoding", "reference"), ("graph", "reference"), ("detection_sim", "env")} <= rows
    assert {q["backend"] for q in result["ratios"]} == {"reference", "fast"}
    text = capsys.readouterr().out
    for row in ROWS:
        assert row in text
    if importlib.util.find_spec("ultralytics") is None:
        assert "n/a (install rfsg[yolo])" in format_table(records)


def test_machine_description_reads_the_instruction_set_from_the_machine():
    import subprocess

    from rfsg.bench.runtime import ISA_FLAGS, machine_description

    info = machine_description()
    # lscpu reads the same kernel flags by another path
    flags = next(line for line in subprocess.run(["lscpu"], capture_output=True, text=True).stdout.splitlines()
                 if line.startswith("Flags:")).split(":", 1)[1].split()
    assert info["isa"] == [f for f in ISA_FLAGS if f in flags]
    assert info["cpu"] and "model name" not in info["cpu"]
