"""benchmarks/pretrain_curve.py: the held-out rows of rfsg pretrain runs, beside the wrong-goal control."""

import importlib.util
import json
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
spec = importlib.util.spec_from_file_location("pretrain_curve", REPO / "benchmarks" / "pretrain_curve.py")
pretrain_curve = importlib.util.module_from_spec(spec)
spec.loader.exec_module(pretrain_curve)
KEYS = ("stop_auc", "direction_accuracy", "action_accuracy", "position_mae", "covis_object_auc", "inview_auc",
        "depth_abs_rel")


def _run(tmp_path: Path, steps) -> Path:
    d = tmp_path / "run"
    d.mkdir()
    lines = []
    for s in steps:
        r = {"update": s, "frames": 128 * s, "perf/pairs_per_s": 64.0, "val/direction_majority": 0.4,
             "val/depth_abs_rel_constant": 0.45}
        r.update({f"val/{k}": 0.5 + s / 10_000 for k in KEYS})
        r.update({f"val/wrong_goal/{k}": 0.25 for k in KEYS})
        if s == 1250:  # a run without the dense targets has no such metrics
            r = {k: v for k, v in r.items() if "covis" not in k and "inview" not in k and "depth" not in k}
        lines.append(json.dumps(r))
    lines.insert(1, json.dumps({"update": 1, "frames": 1, "loss/x": 1.0}))  # a line without val metrics is skipped
    (d / "metrics.jsonl").write_text("\n".join(lines) + "\n")
    return d


def test_rows_every_and_last_with_the_control(tmp_path):
    d = _run(tmp_path, [250, 500, 750, 1000, 1250])
    doc = tmp_path / "r.md"
    doc.write_text("a\n<!-- pretrain_curve:x -->\nSTALE\n<!-- /pretrain_curve -->\nb\n")
    assert pretrain_curve.main(["--run", f"A=B={d}", "--every", "500", "--docs", str(doc), "--snippet", "x"]) == 0
    text = doc.read_text()
    assert "STALE" not in text
    body = [ln for ln in text.splitlines() if ln.startswith("| A=B |")]
    assert [ln.split(" | ")[1] for ln in body] == ["500", "1000", "1250"]  # the multiples and the last step
    # step 1000: 128k pairs at 64 pairs/s = 2000 s of learner time; the metric 0.6 beside the control 0.25
    assert ("| A=B | 1000 | 128k | 33.3 min | 0.600 (0.250) | 0.600 (0.250) / 0.400 | 0.600 (0.250) | 0.60 (0.25) | "
            "0.600 (0.250) | 0.600 (0.250) | 0.600 (0.250) / 0.450 |") in text
    assert body[-1].endswith("| – | – | – |")


def test_a_directory_that_is_not_a_run_is_named(tmp_path):
    with pytest.raises(FileNotFoundError, match="has no metrics.jsonl"):
        pretrain_curve.main(["--run", f"A={tmp_path}"])
