"""benchmarks/view_funnel.py: episodes split by what a turn at the start shows, beside the agent's frames."""

import importlib.util
import math
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
spec = importlib.util.spec_from_file_location("view_funnel", REPO / "benchmarks" / "view_funnel.py")
view_funnel = importlib.util.module_from_spec(spec)
spec.loader.exec_module(view_funnel)


def _ep(eid, in_view, heading, distance, success):
    return {"episode_id": eid, "in_view": in_view, "heading_error": heading, "distance": distance, "success": success}


def test_groups_by_hand():
    eps = [_ep("a", [True, True], [30.0, 10.0], [2.0, 0.5], True),    # shares the view at 2 m
           _ep("b", [True, True], [100.0, 10.0], [2.0, 0.5], True),   # only on arrival: not counted
           _ep("c", [False, False], [10.0, 10.0], [3.0, 3.0], False),
           _ep("d", [True], [20.0], [4.0], False)]
    scan = {"a": (True, True), "b": (True, False), "c": (False, False), "d": (True, True)}
    rows = {r["episodes"]: r for r in view_funnel.groups(eps, scan, 1.0)}
    assert rows["a turn at the start shares the goal's view"] == {
        "episodes": "a turn at the start shares the goal's view", "n": 2, "view_shared": 2, "success": 1}
    assert rows["a turn at the start has only the goal position in view"]["view_shared"] == 0
    assert rows["a turn at the start has neither"]["n"] == 1
    assert rows["all"] == {"episodes": "all", "n": 4, "view_shared": 2, "success": 2}
    assert "| X | all | 4 | 2 | 2 |" in view_funnel.table([("X", list(rows.values()))])


def test_start_scan_agrees_with_the_env():
    """Where the scan says a turn at the start shares the view, the env placed at the start turned to
    some heading has the goal in view within 60 degrees of its heading; where it says the position is
    never in view, no heading has it."""
    from rfsg.envs.episodes import episode_set_path, load_episodes
    from rfsg.envs.imagenav import ImageNavEnv

    eps = load_episodes(episode_set_path("v1/val_easy"))[:12]
    scan = view_funnel.start_scan([e.episode_id for e in eps], "val")
    assert any(v[1] for v in scan.values()) and not all(v[1] for v in scan.values())
    env = ImageNavEnv(split="val", resolution=16, seed=0, num_actions=4, detections=False)
    try:
        env.reset(seed=0)
        for ep in eps:
            env.reset(options={"episode": ep})
            x, z, h0 = float(env.agent.pos[0]), float(env.agent.pos[2]), float(env.agent.dir)
            found = []
            for k in range(12):
                env.place_agent(x, z, h0 + math.radians(30 * k))
                found.append((env.goal_in_view(), math.degrees(env._angle()) <= 60 + 1e-6))
            assert scan[ep.episode_id] == (any(v for v, _ in found), any(v and a for v, a in found)), ep.episode_id
    finally:
        env.close()
    with pytest.raises(ValueError, match="not in the shipped"):
        view_funnel.start_scan(["v1_val_easy_9999"], "val")
