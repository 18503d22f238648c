"""The shipped checkpoints: weights-only files that load with ``weights_only=True``, whose config
builds the model they hold, whose card figures are the file's own, and that navigate by their goal.

The navigation guard of each ``NAME.pt`` is ``NAME.guard.json``, written by
``benchmarks/checkpoint_guard.py``: named episodes that the checkpoint solves greedily and that a
goal-blind variant of it does not, and a floor on the SR there. The tests run the checkpoint greedily
on them (``rfsg.eval.runner.run_episodes``, the loop of ``rfsg eval``) and check

- SR >= the floor, where the uniform random agent and the goal-blind agent (the same policy with its goal
  input a constant grey image without detections) fall below it (negative controls, run here);
- that another apartment's goal image changes the logits along the checkpoint's own path by more
  than ``EPSILON``, where the goal-blind agent changes them by nothing (negative control);
- and, as an extra, the exact actions recorded in the guard.

A checkpoint whose guard says ``goal_blind`` (measured: every success of it is repeated by a goal-blind
variant) is expected to fail the two goal checks: they are strict xfails (raising ``GoalBlind``), so
they fail the day the checkpoint is replaced by one that uses its goal, and its negative controls still
count as failures. rfsg_il_64_v1.pt is such a checkpoint: it plays the same 91 actions on both of its
solved episodes, whatever the goal.
"""

import functools
import importlib.util
import json
from pathlib import Path

import numpy as np
import pytest
import torch

REPO = Path(__file__).resolve().parents[1]
CHECKPOINTS = sorted((REPO / "rfsg/data/checkpoints").glob("*.pt"))
EPSILON = 0.05
"""Least change of some logit when the goal is swapped, on the first named episode (measured: FiLM
0.57-2.87 on each of its 6 named episodes, 2.05 on the first; the goal-blind agent exactly 0;
rfsg_il_64_v1 at most 2.6e-4 on its 2)."""

spec = importlib.util.spec_from_file_location("checkpoint_guard", REPO / "benchmarks" / "checkpoint_guard.py")
guard_tools = importlib.util.module_from_spec(spec)
spec.loader.exec_module(guard_tools)


def guard_of(path: Path) -> dict:
    return json.loads(path.with_suffix(".guard.json").read_text())


@functools.cache
def loaded(path: Path):
    torch.set_num_threads(1)
    return guard_tools.load(path)


def named_episodes(path: Path) -> list:
    eps = [guard_tools.episode(n["set"], n["index"]) for n in guard_of(path)["named"]]
    assert [e.episode_id for e in eps] == [n["episode_id"] for n in guard_of(path)["named"]]
    return eps


@functools.cache
def runs(path: Path, variant: str) -> list:
    """The runs of ``variant`` (real, goal_constant, random) on the named episodes, once per session."""
    policy, cfg = loaded(path)
    agent = guard_tools.agents(policy, cfg, decoy_goal=None)[variant]
    return guard_tools.run(agent, cfg, named_episodes(path))


def sr(runs_) -> float:
    return float(np.mean([r.result.success for r in runs_]))


class GoalBlind(Exception):
    """A goal check failed: what a checkpoint whose guard says ``goal_blind`` is expected to raise."""


def require(condition: bool, message: str) -> None:
    if not condition:
        raise GoalBlind(message)


def goal_params() -> list:
    """CHECKPOINTS, those whose guard says ``goal_blind`` marked as strict expected failures of the goal
    checks (only GoalBlind counts: a failing negative control is still a failure)."""
    params = []
    for path in CHECKPOINTS:
        guard = guard_of(path)
        marks = ()
        if guard.get("goal_blind"):
            m = guard["measured"]
            marks = pytest.mark.xfail(strict=True, raises=GoalBlind, reason=(
                f"{path.name} is goal-blind (benchmarks/checkpoint_guard.py): on its solved episodes SR real "
                f"{m['sr_on_named']['real']}, goal_constant {m['sr_on_named']['goal_constant']}, goal_swapped "
                f"{m['sr_on_named']['goal_swapped']}; another apartment's goal changes its logits by at most "
                f"{max(e['max_abs_logit_change'] for e in m['goal_swap_along_own_path'].values()):.1e}"))
        params.append(pytest.param(path, marks=marks, id=path.name))
    return params


def test_a_checkpoint_is_shipped():
    assert CHECKPOINTS, "rfsg/data/checkpoints/ holds no .pt"


@pytest.mark.parametrize("path", CHECKPOINTS, ids=lambda p: p.name)
def test_shipped_checkpoint_loads_weights_only_and_fits_its_config(path):
    from rfsg.config import config_from_dict
    from rfsg.models import build_policy
    from rfsg.rl.checkpoint import state_dict_mismatch

    payload = torch.load(path, weights_only=True)
    assert path.stat().st_size < 20e6
    cfg = config_from_dict(payload["config"])
    policy = build_policy(cfg, device="cpu", load_node_encoder=False)
    assert state_dict_mismatch(policy, payload["model"]) == []
    card = payload["card"]
    assert card["frames"] > 0 and card["git_revision"] and card["command"]


@pytest.mark.parametrize("path", CHECKPOINTS, ids=lambda p: p.name)
def test_every_checkpoint_has_a_navigation_guard(path):
    guard = guard_of(path)
    assert guard["named"] and 0 < guard["sr_floor"] <= 1
    assert all(n["set"].startswith("v1/") and n["actions"] for n in guard["named"])
    assert guard["measured"]["sr_on_named"]["real"] >= guard["sr_floor"]


@pytest.mark.parametrize("path", CHECKPOINTS, ids=lambda p: p.name)
def test_greedy_sr_on_the_named_episodes_reaches_the_floor_and_random_does_not(path):
    floor = guard_of(path)["sr_floor"]
    real = runs(path, "real")
    assert sr(real) >= floor, [(r.result.episode_id, r.result.success, len(r.actions)) for r in real]
    # negative control: the uniform random agent on the same episodes
    assert sr(runs(path, "random")) < floor


@pytest.mark.parametrize("path", goal_params())
def test_goal_blind_agent_falls_below_the_floor(path):
    """Negative control of the floor: the same policy shown a constant goal."""
    blind = sr(runs(path, "goal_constant"))
    require(blind < guard_of(path)["sr_floor"], f"the goal-blind agent reaches the floor: SR {blind}")


def goal_swap_change(path: Path, blind: bool) -> float:
    """Largest logit change on the first named episode when the goal is another apartment's, along the
    recorded path; ``blind``: for the goal-blind agent (whatever goal it is shown, it sees the constant)."""
    policy, cfg = loaded(path)
    guard = guard_of(path)
    decoy = guard_tools.goal_of(cfg, guard_tools.episode(guard["decoy"]["set"], guard["decoy"]["index"]))
    const = guard_tools.constant_goal(cfg) if blind else None
    effect = guard_tools.goal_effect(policy, cfg, named_episodes(path)[0], guard["named"][0]["actions"], decoy,
                                     blind=const)
    assert effect["steps"] == len(guard["named"][0]["actions"])
    return effect["max_abs_logit_change"]


@pytest.mark.parametrize("path", goal_params())
def test_another_apartments_goal_changes_the_logits(path):
    # negative control: a goal-blind agent fails the check (it changes nothing at all)
    assert not goal_swap_change(path, blind=True) > EPSILON
    change = goal_swap_change(path, blind=False)
    require(change > EPSILON, f"another apartment's goal changes the logits by {change:.2e} only")


@pytest.mark.parametrize("path", CHECKPOINTS, ids=lambda p: p.name)
def test_greedy_actions_on_the_named_episodes_are_the_recorded_ones(path):
    got = [r.actions for r in runs(path, "real")]
    assert got == [n["actions"] for n in guard_of(path)["named"]]


@pytest.mark.parametrize("path", CHECKPOINTS, ids=lambda p: p.name)
def test_card_budget_is_the_files_own(path):
    """The budget line of the card (and of docs/results.md) is benchmarks/card_figures.py's text of the
    card inside the .pt, whose numbers are the run's counters."""
    spec = importlib.util.spec_from_file_location("card_figures", REPO / "benchmarks" / "card_figures.py")
    card_figures = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(card_figures)
    payload = torch.load(path, weights_only=True)
    card, counters = payload["card"], payload["counters"]
    assert (card["frames"], card["updates"]) == (counters["frames"], counters["update"])
    assert abs(card["wall_clock_s"] - counters["wall_time"]) < 0.1
    want = card_figures.budget(card)
    start, end = card_figures.marker(path.stem)
    pages = card_figures.pages_of(path.stem)
    assert path.with_suffix(".md") in pages

    def blocks_agree(text: str) -> bool:
        body = text.split(start, 1)[1].split(end, 1)[0]
        return body == want

    for page in pages:
        assert blocks_agree(page.read_text()), page
    # negative control: the figure docs/results.md quoted before (2,515 s) against the card's 2,586 s
    stale = f"{start}102,400 frames (200 updates) in 2,515 s, 41 frames/s{end}"
    assert not blocks_agree(stale)


@pytest.mark.parametrize("path", CHECKPOINTS, ids=lambda p: p.name)
def test_card_line_is_the_guards(path):
    """The card's guard line is benchmarks/checkpoint_guard.py's text of the guard file beside it."""
    guard = guard_of(path)
    card = path.with_suffix(".md").read_text()
    line = card.split(guard_tools.CARD_START, 1)[1].split(guard_tools.CARD_END, 1)[0]
    assert line == guard_tools.card_text(guard), "run python benchmarks/checkpoint_guard.py PATH --card"
    # negative control: a guard with another floor gives another line
    assert guard_tools.card_text(dict(guard, sr_floor=guard["sr_floor"] / 2)) != line
