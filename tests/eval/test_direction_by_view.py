"""benchmarks/direction_by_view.py: the in-view pairs by relative yaw and co-visibility, on hand-made poses."""

import importlib.util
import json
import math
from pathlib import Path

import numpy as np
import pytest

from rfsg.rl.pretrain import ViewPairs

REPO = Path(__file__).resolve().parents[2]
spec = importlib.util.spec_from_file_location("direction_by_view", REPO / "benchmarks" / "direction_by_view.py")
direction_by_view = importlib.util.module_from_spec(spec)
spec.loader.exec_module(direction_by_view)


def _pairs() -> ViewPairs:
    # One scene, two goals at the origin (headings 0 and 2 rad), three observations 2 m behind facing +x
    # (MiniWorld: forward is (cos h, -sin h)): the goal position ahead, to the left (z = +1 puts it at
    # left = +1, bearing 26.6 deg) and to the right. Goal 1's third pair is out of view.
    obs_pose = np.array([[-2.0, 0.0, 0.0], [-2.0, 1.0, 0.0], [-2.0, -1.0, 0.0]], np.float32)
    cells = np.zeros((3, 4, 4), np.uint8)
    cells[0, 1, 2] = 5
    goal_objects = np.zeros((2, 256), bool)
    goal_objects[0, 5] = True
    return ViewPairs(obs=np.zeros((3, 64, 64, 3), np.uint8), obs_pose=obs_pose, obs_start=np.array([0, 3]),
                     goals=np.zeros((2, 64, 64, 3), np.uint8), goal_pose=np.array([[0, 0, 0], [0, 0, 2.0]], np.float32),
                     goal_scene=np.array([0, 0]), dist=np.array([2.0, 2.2, 2.2, 2.0, 2.2, 2.2], np.float32),
                     action=np.zeros(6, np.int8), dist_start=np.array([0, 3, 6]),
                     visible=np.array([True, True, True, True, True, False]), obs_cells=cells,
                     goal_objects=goal_objects, obs_depth=np.ones((3, 4, 4), np.float16))


def test_visible_pairs_by_hand():
    v = direction_by_view.visible_pairs(_pairs())
    np.testing.assert_array_equal(v["goal"], [0, 0, 0, 1, 1])
    np.testing.assert_array_equal(v["cls"], [1, 0, 2, 1, 0])  # ahead, left, right
    np.testing.assert_allclose(v["dyaw"], [0, 0, 0, math.degrees(2.0), math.degrees(2.0)], atol=1e-4)
    np.testing.assert_array_equal(v["covis"], [True, False, False, False, False])


def test_breakdown_and_table(tmp_path):
    v = direction_by_view.visible_pairs(_pairs())
    rows = direction_by_view.breakdown(v, {"A": (np.array([1, 0, 0, 1, 1]), np.array([1, 1, 1, 1, 1])),
                                           "B": (np.array(v["cls"]), np.zeros(5, int))})
    by = {r["pairs"]: r for r in rows}
    near, far = by["relative yaw 0–30°"], by["relative yaw 90–180°"]
    assert (near["n"], far["n"], by["relative yaw 30–60°"]["n"]) == (3, 2, 0)
    assert near["accuracy"]["A"] == pytest.approx([2 / 3, 1 / 3]) and far["accuracy"]["A"][0] == pytest.approx(0.5)
    assert near["accuracy"]["B"] == pytest.approx([1.0, 1 / 3]) and near["majority"] == pytest.approx(1 / 3)
    assert near["covis_share"] == pytest.approx(1 / 3) and near["share"] == pytest.approx(0.6)
    co = by["an object of the goal view co-visible"]
    assert co["n"] == 1 and co["accuracy"]["A"][0] == 1.0
    assert by["all pairs with the goal position in view"]["accuracy"]["A"][0] == pytest.approx(3 / 5)
    text = direction_by_view.table(rows, "src")
    assert "| relative yaw 0–30° | 3 | 0.60 | 0.33 | 0.333 | 0.667 (0.333) | 1.000 (0.333) |" in text
    assert "direction accuracy (wrong goal): A | direction accuracy (wrong goal): B |" in text
    assert "nan" in text  # the empty bucket says so rather than hiding


def test_main_without_checkpoint_writes_the_block(tmp_path):
    path = tmp_path / "p.npz"
    _pairs().save(path)
    doc = tmp_path / "r.md"
    doc.write_text("a\n<!-- direction_by_view:x -->\nSTALE\n<!-- /direction_by_view -->\n")
    out = tmp_path / "o.json"
    assert direction_by_view.main(["--pairs", str(path), "--docs", str(doc), "--snippet", "x", "--json", str(out)]) == 0
    assert "STALE" not in doc.read_text() and "| all pairs with the goal position in view | 5 |" in doc.read_text()
    assert json.loads(out.read_text())["rows"][-1]["n"] == 5
