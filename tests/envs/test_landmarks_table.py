"""benchmarks/landmarks.py: the docs table reports each measurement of the run, retrieval over all draws."""

import importlib.util
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
spec = importlib.util.spec_from_file_location("landmarks", REPO / "benchmarks" / "landmarks.py")
landmarks = importlib.util.module_from_spec(spec)
spec.loader.exec_module(landmarks)


def row(version, by_draw, blank):
    return {"version": version, "no_object": 0.24, "median_objects": 1.0, "median_share": 0.0145,
            "informative": 0.5, "landmark_frames": 0.186, "landmark_goals_none": 0.0,
            "retrieval": [sum(by_draw), 150 * len(by_draw)], "retrieval_by_draw": by_draw, "retrieval_goals": 150,
            "retrieval_no_object": blank}


def test_table_reports_retrieval_over_draws():
    text = landmarks.table([row("v0", [145, 134, 140], [36, 36]), row("v1", [139, 142, 141], [0, 0])], "*meta*")
    lines = text.splitlines()
    assert lines[1] == "| on the 150 shipped `test` goals, 128 px | v0 | v1 |"
    assert ("| thumbnail NN retrieval (within 1 m, 45 deg), goals x draws | 419/450 (93.1%; by draw 145, 134, 140) | "
            "422/450 (93.8%; by draw 139, 142, 141) |") in lines
    assert "| goal views with no object or painting | 24.0% | 24.0% |" in lines and lines[-1] == "*meta*"


def test_thumbnails_are_16x16_grey():
    import numpy as np

    t = landmarks.thumb(np.full((128, 128, 3), 200, np.uint8))
    assert t.shape == (256,) and np.all(t == 200)
