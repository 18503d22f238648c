"""rfsg diagnose: the figures by hand on made-up traces, and on real episodes for agents whose STOP
is known: one that counts FORWARDs (R² near 1) and the aligned expert (near 0, STOP on the goal view)."""

import json
import math

import numpy as np
import pytest

from rfsg.envs.task import MOVE_FORWARD, STOP, TURN_LEFT, TURN_RIGHT
from rfsg.eval.diagnose import (CELL_M, EpisodeTrace, ExpertAgent, cell_walk, diagnose, format_report, press_counts,
                                r_squared, summarize)


class CountingAgent:
    """P(STOP) = 0.05 x (FORWARDs so far): greedy FORWARD until the 10th, then STOP. Blind to the images."""

    def reset(self):
        self.forwards = 0

    def probs(self, obs, env):
        s = min(1.0, 0.05 * self.forwards)
        return np.array([s, 1.0 - s, 0.0, 0.0])

    def taken(self, action):
        self.forwards += action == MOVE_FORWARD


class CirclingAgent:
    """FORWARD and TURN LEFT by turns, never STOP: a circle of 12 FORWARDs (3 m round) walked again and again."""

    def reset(self):
        self.t = 0

    def probs(self, obs, env):
        return np.array([0.0, 1.0, 0.0, 0.0]) if self.t % 2 == 0 else np.array([0.0, 0.0, 1.0, 0.0])

    def taken(self, action):
        self.t += 1


def _episodes(n=6):
    from rfsg.envs.episodes import episode_set_path, load_episodes

    return load_episodes(episode_set_path("v1/val_easy"))[:n]


def _env_cfg(**kw):
    from rfsg.config import load_config

    cfg = load_config(None, ["env.resolution=64", "env.num_actions=4", "env.detections=false", "env.split=val",
                             *[f"env.{k}={v}" for k, v in kw.items()]])
    return cfg.env


def test_r_squared_by_hand():
    x, y = [0, 1, 2, 3], [1.0, 3.0, 2.0, 5.0]
    slope, icpt = np.polyfit(x, y, 1)
    resid = np.array(y) - (slope * np.array(x) + icpt)
    want = 1 - (resid ** 2).sum() / ((np.array(y) - np.mean(y)) ** 2).sum()
    assert r_squared(x, y) == pytest.approx(want)
    assert math.isnan(r_squared([1, 1, 1], [0.0, 1.0, 2.0]))


def test_summary_of_hand_made_traces():
    a = EpisodeTrace("a", p_stop=[0.1, 0.2, 0.9], actions=[MOVE_FORWARD, MOVE_FORWARD, STOP], expert=[1, 2, 0],
                     distance=[3.0, 2.0, 0.5], in_view=[False, True, True],
                     blocked=[False, False, False], success=True, spl=0.8, stopped=True, final_distance=0.5)
    b = EpisodeTrace("b", p_stop=[0.0, 0.6], actions=[TURN_LEFT, STOP], expert=[1, 1], distance=[4.0, 4.0],
                     in_view=[False, False], blocked=[False, False], success=False, spl=0.0,
                     stopped=True, final_distance=4.0, final_heading_error=90.0, final_in_view=False)
    f = summarize([a, b], [], 1.0)
    assert f["sr"] == 0.5 and f["spl"] == pytest.approx(0.4)
    assert f["funnel"] == {"goal_seen": 1, "within_success_distance": 1, "stopped_there": 1,
                           "never_seen_successes": 0, "never_seen": 1}
    assert f["wrong_stops"]["count"] == 1 and f["wrong_stops"]["median_distance"] == 4.0
    assert f["stops"] == {"count": 2, "after_forward": 1} and f["step_limit"] == 0
    # within 1 m: only a's last step (0.9), above every other step's P(STOP)
    assert f["p_stop_auc_near"] == 1.0
    # a: FORWARD = FORWARD, FORWARD != LEFT, STOP = STOP; b: LEFT != FORWARD, STOP != FORWARD
    assert f["agreement"]["all"] == pytest.approx(2 / 5)
    assert f["agreement"]["goal_in_view"] == pytest.approx(1 / 2)
    assert f["agreement"]["forward_where_expert_turns"] == 1.0
    ps = [0.1, 0.2, 0.9, 0.0, 0.6]
    assert f["p_stop_r2"]["forward_count"] == pytest.approx(r_squared([0, 1, 2, 0, 0], ps))
    assert f["p_stop_r2"]["distance"] == pytest.approx(r_squared([3, 2, 0.5, 4, 4], ps))
    assert f["p_stop_r2"]["turn_run"] == pytest.approx(r_squared([0, 0, 0, 0, 1], ps))


def test_view_shared_needs_the_heading_too():
    """The goal position in view facing 120 degrees away from the goal view's heading is not the goal's
    view; within 60 degrees it is, from beyond the success distance. Episodes: a shares it at 2 m and
    succeeds, b sees the position only and succeeds, c never sees it, d shares it only on arrival."""
    kw = dict(blocked=[False, False], stopped=True, final_distance=0.5)
    a = EpisodeTrace("a", p_stop=[0.0, 0.9], actions=[MOVE_FORWARD, STOP], expert=[1, 0], distance=[2.0, 0.5],
                     in_view=[True, True], heading_error=[50.0, 120.0], success=True, spl=1.0, **kw)
    d = EpisodeTrace("d", p_stop=[0.0, 0.9], actions=[MOVE_FORWARD, STOP], expert=[1, 0], distance=[2.0, 0.5],
                     in_view=[True, True], heading_error=[120.0, 10.0], success=True, spl=1.0, **kw)
    b = EpisodeTrace("b", p_stop=[0.0, 0.9], actions=[MOVE_FORWARD, STOP], expert=[1, 0], distance=[2.0, 0.5],
                     in_view=[True, False], heading_error=[120.0, 10.0], success=True, spl=1.0, **kw)
    c = EpisodeTrace("c", p_stop=[0.0, 0.9], actions=[MOVE_FORWARD, STOP], expert=[1, 0], distance=[3.0, 3.0],
                     in_view=[False, False], heading_error=[10.0, 10.0], success=False, spl=0.0,
                     **{**kw, "final_distance": 3.0})
    f = summarize([a, b, c, d], [], 1.0)
    assert f["funnel"]["goal_seen"] == 3 and f["funnel"]["view_shared"] == 1
    assert f["funnel"]["view_shared_within_success_distance"] == 1 and f["funnel"]["never_shared_successes"] == 2
    assert "never finds the goal's view in 3/4 episodes (2 of them succeed)" in f["verdict"]
    assert "never finds" not in summarize([a, a, a, b], [], 1.0)["verdict"]  # 1 of 4 is not above 0.3 n
    # traces without headings (older files) have no such figure, and the verdict does not guess
    old = summarize([EpisodeTrace(**{**c.__dict__, "heading_error": []})], [], 1.0)
    assert "view_shared" not in old["funnel"] and "never finds" not in old["verdict"]


def test_press_counts_by_hand():
    c = press_counts([MOVE_FORWARD, MOVE_FORWARD, TURN_LEFT, TURN_RIGHT, MOVE_FORWARD, STOP])
    assert c["forward_count"].tolist() == [0, 1, 2, 2, 2, 3]
    assert c["forward_run"].tolist() == [0, 1, 2, 0, 0, 1]
    assert c["turn_run"].tolist() == [0, 0, 0, 1, 2, 0]


def test_counting_agent_is_caught():
    figures, traces = diagnose(CountingAgent(), _env_cfg(), _episodes(), probe_episodes=2)
    assert all(t.actions[-1] == STOP and t.actions[-2] == MOVE_FORWARD for t in traces if t.stopped)
    assert figures["p_stop_r2"]["forward_count"] > 0.99
    assert figures["stops"]["after_forward"] == figures["stops"]["count"] > 0
    gp = figures["goal_pose"]
    assert gp["after_forwards"]["1"] == pytest.approx(0.05) and gp["after_forwards"]["12"] == pytest.approx(0.6)
    assert gp["after_turns"]["12"] == 0.0  # turning does not count
    assert "counted, not seen" in figures["verdict"] and "0.600 after 12" in figures["verdict"]


def test_aligned_expert_stops_on_what_it_sees():
    figures, traces = diagnose(ExpertAgent(), _env_cfg(expert_stop_heading=15), _episodes(), probe_episodes=3)
    assert figures["sr"] == 1.0 and figures["agreement"]["all"] == 1.0
    assert figures["p_stop_r2"]["forward_count"] < 0.15 and figures["p_stop_r2"]["forward_run"] < 0.15
    gp = figures["goal_pose"]
    assert all(v == 1.0 for v in gp["after_forwards"].values() if not math.isnan(v))
    assert gp["after_own_steps_start_view"] == 0.0
    assert "counted" not in figures["verdict"]
    assert all(t.final_heading_error <= 15.0 + 1e-6 for t in traces)  # it STOPs facing the goal view's way
    av = figures["at_goal_view"]  # ... and at the first step it stands at the goal view
    assert av["stopped"] == av["episodes"] == len(traces) and av["steps"] >= av["stopped"]


def test_cell_walk_by_hand():
    assert CELL_M == 0.5
    # cells (0,0) (0,0) (1,0) (1,0) (0,0) (0,1): three changes, the second back into (0,0)
    path = [(0.1, 0.1), (0.3, 0.1), (0.6, 0.1), (0.6, 0.1), (0.3, 0.1), (0.3, 0.6)]
    assert cell_walk(path) == (3, pytest.approx(1 / 3))
    assert cell_walk([(-0.1, 0.2), (0.1, 0.2), (-0.2, 0.4)]) == (2, pytest.approx(1 / 2))  # floor, not truncation
    n, share = cell_walk([(0.2, 0.2)] * 4)
    assert n == 1 and math.isnan(share)


def test_search_figures_of_hand_made_traces():
    loop = EpisodeTrace("loop", p_stop=[0.0] * 5, actions=[MOVE_FORWARD] * 5, expert=[1] * 5,
                        distance=[3.0, 2.5, 2.0, 2.5, 3.0], in_view=[False] * 5, blocked=[False] * 5,
                        position=[(0.1, 0.1), (0.6, 0.1), (0.6, 0.6), (0.1, 0.6), (0.1, 0.1)],
                        heading_error=[0.0] * 5, stopped=False, final_distance=3.0)  # facing the goal's way, 2 m off
    done = EpisodeTrace("done", p_stop=[0.0, 0.9], actions=[MOVE_FORWARD, STOP], expert=[1, 0], distance=[1.5, 0.5],
                        in_view=[True, True], blocked=[False, False], position=[(0.1, 0.1), (0.1, 0.6)],
                        heading_error=[90.0, 10.0], success=True, spl=1.0, stopped=True, final_distance=0.5)
    se = summarize([loop, done], [], 1.0)["search"]
    assert se["step_limit"] == {"episodes": 1, "at_goal_view": 0, "p_stop_at_goal_view": pytest.approx(math.nan, nan_ok=True),
                                "median_cells": 4.0, "median_reentry_share": pytest.approx(1 / 4),
                                "median_closest_m": 2.0, "median_steps_near": 0.0,
                                "goal_view_share_near": pytest.approx(math.nan, nan_ok=True)}
    assert se["successes"] == {"episodes": 1, "at_goal_view": 1, "p_stop_at_goal_view": pytest.approx(0.9),
                               "median_cells": 2.0, "median_reentry_share": 0.0, "median_closest_m": 0.5,
                               "median_steps_near": 1.0, "goal_view_share_near": 1.0}
    hover = EpisodeTrace("hover", p_stop=[0.1] * 4, actions=[TURN_LEFT] * 4, expert=[1] * 4,
                         distance=[0.5, 0.6, 0.7, 1.2], in_view=[True] * 4, blocked=[False] * 4,
                         position=[(0.1, 0.1)] * 4, heading_error=[10.0, 90.0, 120.0, 0.0], stopped=False,
                         final_distance=1.2)  # within 1 m for 3 steps, facing the view in 1 of them
    assert summarize([loop, hover], [], 1.0)["search"]["step_limit"]["goal_view_share_near"] == pytest.approx(1 / 3)
    assert "search" not in summarize([EpisodeTrace(**{**done.__dict__, "position": []})], [], 1.0)


def test_search_tells_a_circling_agent_from_the_expert():
    episodes = _episodes(2)
    circ, traces = diagnose(CirclingAgent(), _env_cfg(max_steps=80), episodes, probe_episodes=0)
    assert [t.position[0] for t in traces] == [pytest.approx(tuple(e.start_xz)) for e in episodes]
    assert all(len(t.position) == len(t.actions) == 80 for t in traces)
    expert, _ = diagnose(ExpertAgent(), _env_cfg(expert_stop_heading=15), episodes, probe_episodes=0)
    assert circ["search"]["step_limit"]["episodes"] == 2 and circ["search"]["successes"]["episodes"] == 0
    assert circ["search"]["step_limit"]["median_reentry_share"] > 0.6
    assert expert["search"]["successes"]["median_reentry_share"] < 0.2
    assert "re-enter a visited cell" in format_report(circ, "t")


def test_cli_writes_the_figures(tmp_path, capsys):
    from rfsg.cli import main

    out = tmp_path / "d.json"
    rc = main(["diagnose", "--agent", "oracle", "--config", "configs/il/film_64.yaml", "--difficulty", "easy",
               "--episodes", "2", "--probe-episodes", "1", "--json", str(out), "env.expert_stop_heading=15"])
    assert rc == 0
    data = json.loads(out.read_text())
    assert data["figures"]["episodes"] == 2 and len(data["episodes"]) == 2
    assert "verdict:" in capsys.readouterr().out


def test_verdict_names_episodes_that_run_out_of_steps():
    """The shipped RFSG at threshold 0.5, its val medium trace: 44 of 50 episodes reach the 500-step limit,
    10 came within 1 m and 5 stopped there; the verdict says so, and does not when few run out of steps."""
    import gzip
    import json
    from pathlib import Path

    from rfsg.eval.diagnose import verdict

    path = Path(__file__).parents[2] / "docs/data/diagnose/rfsg_grounded_64_v1_t0.5.val_medium.json.gz"
    f = json.loads(gzip.open(path).read())["figures"]
    assert f["step_limit"] == 44 and f["funnel"]["within_success_distance"] == 10
    assert "runs out of steps in 44/50 episodes (10 came within the success distance, 5 stopped there)" in verdict(f)
    assert "runs out of steps" not in verdict({**f, "step_limit": 15})


@pytest.mark.parametrize("tempered", [[], ["eval.move_temperature=0.5"]])
def test_sampled_moves_play_the_episodes_rfsg_eval_plays_with_the_same_seed(tmp_path, capsys, tempered):
    """rfsg diagnose --sample-moves --seed S draws the moves as rfsg eval --sample-moves --seed S does, at
    the same eval.move_temperature too: the shipped FiLM agent's episodes come out the same, step for step;
    greedy they do not (the control). Both print the mode in the same words."""
    from rfsg.cli import main
    from rfsg.eval.metrics import read_csv

    ckpt = "rfsg/data/checkpoints/film_grounded_64_v2.pt"
    common = ["--checkpoint", ckpt, "--split", "val", "--difficulty", "easy", "--episodes", "3", "--seed", "7"]
    assert main(["eval", *common, "--num-envs", "1", "--sample-moves", "--out", str(tmp_path / "eval"), *tempered]) == 0
    mode = "greedy STOP, sampled moves (seed 7" + (", temperature 0.5)" if tempered else ")")
    assert mode in capsys.readouterr().out
    evaluated = {r.episode_id: r for r in read_csv(tmp_path / "eval" / "episodes.csv")}
    traces = {}
    for kind, flags in (("moves", ["--sample-moves", *tempered]), ("greedy", [])):
        out = tmp_path / f"{kind}.json"
        assert main(["diagnose", *common, *flags, "--probe-episodes", "1", "--json", str(out)]) == 0
        header = capsys.readouterr().out.splitlines()[0]
        assert (mode in header) == (kind == "moves") and header.startswith("rfsg diagnose:")
        traces[kind] = {e["episode_id"]: e for e in json.loads(out.read_text())["episodes"]}
    assert set(traces["moves"]) == set(evaluated)
    for eid, r in evaluated.items():
        t = traces["moves"][eid]
        assert (len(t["actions"]), t["success"], t["spl"]) == (r.steps, r.success, pytest.approx(r.spl))
    assert any(traces["greedy"][e]["actions"] != traces["moves"][e]["actions"] for e in evaluated)
