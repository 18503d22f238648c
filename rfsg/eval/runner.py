"""Run a fixed set of episodes over parallel environments and collect per-episode results.

The episode list is split over ``num_envs`` environments (env i runs episodes i, i+K, i+2K, ...),
each env runs its share once, and the results come back in the order of the list, so the numbers
do not depend on ``num_envs`` for a deterministic agent. The vector env autoresets in the same
step (docs/architecture.md): when env i finishes, its final metrics are in ``infos["final_info"]``
and the observation it returns is already the first one of its next episode.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Sequence

import numpy as np

from rfsg.eval.agents import graph_adjacency
from rfsg.eval.metrics import EpisodeResult

FORWARD, BACKWARD, LEFT, RIGHT = 1, 4, 2, 3


@dataclass
class EpisodeRun:
    result: EpisodeResult
    actions: list[int] = field(default_factory=list)
    """Every action the agent took, in order."""
    poses: np.ndarray | None = None
    """(T + 1, 3) rows (x, z, heading) from the start to the end, when paths were recorded; heading
    is MiniWorld's ``dir`` (radians, 0 looks down +x)."""
    video: Path | None = None


def shares(n: int, num_envs: int) -> list[list[int]]:
    """Episode indices run by each env: env i runs i, i + K, i + 2K, ..."""
    return [list(range(i, n, num_envs)) for i in range(num_envs)]


def final_pose(pose, action: int, step_length: float, turn_angle: float) -> tuple[float, float, float]:
    """The pose after ``action`` from ``pose``, given how far the agent moved (``step_length``, 0 if
    blocked). The vector env has already reset a finished env, so the last pose is rebuilt from the
    last action and the change in ``path_length``."""
    x, z, d = pose
    if action == FORWARD or action == BACKWARD:
        s = step_length if action == FORWARD else -step_length
        return (x + s * math.cos(d), z - s * math.sin(d), d)
    if action in (LEFT, RIGHT):
        return (x, z, d + math.radians(turn_angle) * (1 if action == LEFT else -1))
    return (x, z, d)


def _index(batch: dict, i: int) -> dict:
    return {k: v[i] for k, v in batch.items()}


def _final_info(infos: dict, i: int) -> dict:
    """Env ``i``'s entries of gymnasium's batched ``final_info`` (``_key`` masks say who has them)."""
    final = infos["final_info"]
    return {k: v[i] for k, v in final.items() if not k.startswith("_") and final[f"_{k}"][i]}


def agent_poses(envs) -> list[tuple[float, float, float]]:
    return [(float(a.pos[0]), float(a.pos[2]), float(a.dir)) for a in envs.get_attr("agent")]


class _Track:
    """What is being recorded for the episode an env is running."""

    def __init__(self, index: int):
        self.index = index
        self.actions: list[int] = []
        self.poses: list[tuple] = []
        self.walked = 0.0
        self.recorder = None


def run_episodes(agent, cfg, episodes: Sequence, envs, *, record_paths: bool = False,
                 recorder_factory: Callable | None = None,
                 progress: Callable[[EpisodeRun], None] | None = None) -> list[EpisodeRun]:
    """Run ``agent`` once on each of ``episodes`` with ``envs``, a vector env over ``episodes`` made
    by ``rfsg.eval.evaluate.make_eval_envs``; returns the runs in the order of ``episodes``.

    ``record_paths`` keeps every pose (for maps). ``recorder_factory(index, first_obs)`` returns a
    video recorder for episode ``index`` (or None to skip it), see ``rfsg.eval.recording``."""
    num_envs = envs.num_envs
    todo = shares(len(episodes), num_envs)
    runs: dict[int, EpisodeRun] = {}
    record_paths = record_paths or recorder_factory is not None
    # A seeded reset starts every env at the head of its share.
    obs, infos = envs.reset(seed=cfg.seed)
    agent.reset(num_envs)
    tracks: list[_Track | None] = [_Track(t[0]) if t else None for t in todo]
    done = [0] * num_envs
    starts = np.ones(num_envs, bool)
    while any(t is not None for t in tracks):
        poses = agent_poses(envs) if record_paths else None
        actions = agent.act(obs, starts, envs)
        state = getattr(agent, "state", None)
        for i, t in enumerate(tracks):
            if t is None:
                continue
            t.actions.append(int(actions[i]))
            if record_paths:
                if t.poses:
                    t.walked += math.dist(t.poses[-1][:2], poses[i][:2])
                t.poses.append(poses[i])
            if starts[i] and recorder_factory is not None:
                t.recorder = recorder_factory(t.index, _index(obs, i))
            if t.recorder is not None:
                t.recorder.frame(_index(obs, i), poses[i], float(infos["distance_to_goal"][i]), int(actions[i]),
                                 graph_adjacency(state, i))
        obs, _, terminated, truncated, infos = envs.step(actions)
        ended = np.logical_or(terminated, truncated)
        for i in np.flatnonzero(ended):
            t = tracks[i]
            if t is None:  # this env has run its share; it keeps stepping with the others
                continue
            info = _final_info(infos, i)
            run = EpisodeRun(EpisodeResult.from_info(info, stopped=bool(terminated[i])), t.actions)
            expected = str(episodes[t.index].episode_id)
            if run.result.episode_id != expected:
                raise RuntimeError(f"env {i} ran episode {run.result.episode_id}, expected {expected}: the vector "
                                   f"env must run env i's share of the list in order")
            if record_paths:
                last = final_pose(t.poses[-1], t.actions[-1], float(info["path_length"]) - t.walked,
                                  cfg.env.turn_angle)
                run.poses = np.array(t.poses + [last], dtype=np.float64)
            if t.recorder is not None:
                run.video = t.recorder.finish(infos["final_obs"][i], run.poses[-1], run.result,
                                              graph_adjacency(state, i))
            runs[t.index] = run
            if progress:
                progress(run)
            done[i] += 1
            tracks[i] = _Track(todo[i][done[i]]) if done[i] < len(todo[i]) else None
        starts = ended
    return [runs[k] for k in range(len(episodes))]
