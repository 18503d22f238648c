"""benchmarks/diagnose_table.py: rfsg diagnose JSON files become rows of docs/results.md; pooling
several files equals one summary over all their episodes."""

import dataclasses
import importlib.util
import json
import math
from pathlib import Path

import pytest

from rfsg.envs.task import MOVE_FORWARD, STOP, TURN_LEFT
from rfsg.eval.diagnose import EpisodeTrace, summarize

REPO = Path(__file__).resolve().parents[2]
spec = importlib.util.spec_from_file_location("diagnose_table", REPO / "benchmarks" / "diagnose_table.py")
diagnose_table = importlib.util.module_from_spec(spec)
spec.loader.exec_module(diagnose_table)


def _trace(i, success):
    n = 3 + i
    return EpisodeTrace(f"e{i}", p_stop=[0.1 * k for k in range(n)], actions=[MOVE_FORWARD] * (n - 1) + [STOP],
                        expert=[MOVE_FORWARD] * (n - 2) + [TURN_LEFT, STOP], distance=[3.0 - 0.2 * k for k in range(n)],
                        in_view=[k > 0 for k in range(n)],
                        blocked=[False] * n, success=success, spl=0.5 * success, stopped=True,
                        final_distance=0.5 if success else 2.0)


def _write(path, traces, probe_episodes, after1):
    gp = {"episodes": probe_episodes, "after_forwards": {"1": after1, "4": 0.2, "12": 0.3},
          "after_turns": {"1": 0.0, "4": 0.0, "12": 0.0}, "own_steps": 30, "after_own_steps_goal_view": after1,
          "after_own_steps_start_view": 0.0}
    figures = dict(summarize(traces, [], 1.0), goal_pose=gp)
    path.write_text(json.dumps({"success_distance": 1.0, "figures": figures,
                                "episodes": [dataclasses.asdict(t) for t in traces]}))


def test_pooled_rows_equal_one_summary(tmp_path, capsys):
    a, b = [_trace(0, True), _trace(1, False)], [_trace(2, True), _trace(3, True), _trace(4, False)]
    _write(tmp_path / "a.json", a, 2, 0.9)
    _write(tmp_path / "b.json", b, 3, 0.4)
    pooled = diagnose_table.pooled([str(tmp_path / "a.json"), str(tmp_path / "b.json")])
    whole = summarize(a + b, [], 1.0)
    for key in ("sr", "spl", "funnel", "wrong_stops", "stops", "agreement", "p_stop_r2"):
        assert json.dumps(pooled[key]) == json.dumps(whole[key]), key  # NaN-safe
    assert pooled["episodes"] == 5 and pooled["sr"] == pytest.approx(3 / 5)
    # probes weighted by their episode counts: (2 x 0.9 + 3 x 0.4) / 5
    assert pooled["goal_pose"]["after_forwards"]["1"] == pytest.approx(0.6)
    assert pooled["goal_pose"]["episodes"] == 5

    doc = tmp_path / "page.md"
    doc.write_text("x\n<!-- diagnose_table:t -->\nold\n<!-- /diagnose_table -->\ny\n")
    diagnose_table.main(["--row", f"A={tmp_path / 'a.json'},{tmp_path / 'b.json'}", "--docs", str(doc), "--snippet", "t"])
    text = doc.read_text()
    assert "old" not in text and text.startswith("x\n") and text.endswith("y\n")
    line = next(ln for ln in text.splitlines() if ln.startswith("| A |"))
    cells = [c.strip() for c in line.strip("|").split("|")]
    assert cells[1] == "5" and cells[2].startswith("0.60 [0.") and cells[10].startswith("0.600 /")
    assert f"- **A**: {pooled['verdict']}" in text
    assert not math.isnan(pooled["p_stop_r2"]["forward_count"])
    diagnose_table.main(["--row", f"A={tmp_path / 'a.json'}", "--docs", str(doc), "--snippet", "t", "--verdicts"])
    text = doc.read_text()
    assert "| A |" not in text and text.count("- **A**: ") == 1
    import gzip

    gz = tmp_path / "a.json.gz"
    gz.write_bytes(gzip.compress((tmp_path / "a.json").read_bytes()))
    assert json.dumps(diagnose_table.pooled([str(gz)])) == json.dumps(diagnose_table.pooled([str(tmp_path / "a.json")]))


def test_search_table_pools_the_traces(tmp_path, capsys):
    """--search: the medians over the pooled traces; files without positions give a row of dashes."""
    def walk(i, success, path):
        t = _trace(i, success)
        return dataclasses.replace(t, position=path[:len(t.actions)] + [path[-1]] * (len(t.actions) - len(path)),
                                   stopped=success)
    loop = [(0.1, 0.1), (0.6, 0.1), (0.1, 0.1), (0.6, 0.1), (0.1, 0.1)]  # 4 changes, 3 re-entries
    line = [(0.1, 0.1), (0.6, 0.1), (1.1, 0.1)]
    _write(tmp_path / "a.json", [walk(2, False, loop), walk(0, True, line)], 1, 0.5)
    _write(tmp_path / "b.json", [walk(3, False, loop[:3]), walk(1, True, line)], 1, 0.5)  # 2 changes, 1 re-entry
    _write(tmp_path / "old.json", [_trace(0, True)], 1, 0.5)
    diagnose_table.main(["--row", f"A={tmp_path / 'a.json'},{tmp_path / 'b.json'}", "--row", f"old={tmp_path / 'old.json'}",
                         "--search"])
    out = capsys.readouterr().out.splitlines()
    a = [c.strip() for c in next(ln for ln in out if ln.startswith("| A |")).strip("|").split("|")]
    # step limit: 2 episodes, cells 2 and 2, re-entries 3/4 and 1/2 -> median 62%; closest approach min(distance)
    closest = sorted(min(_trace(i, False).distance + [2.0]) for i in (2, 3))
    assert a[1:8] == ["2 (0)", "2", "62%", f"{sum(closest) / 2:.2f}", "0", "–", "–"]  # never within 1 m, no heading
    assert a[8:11] == ["2", "3", "0%"]
    assert next(ln for ln in out if ln.startswith("| old |")) == "| old |" + " – |" * 14
