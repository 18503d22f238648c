"""``rfsg diagnose``: why an ImageNav agent fails, in figures.

It plays the agent greedily on fixed episodes, one env, and records at every step P(STOP), the
action, the expert's action for the same state (``env.supervision``), the geodesic distance, whether
the goal position is in view (rfsg.envs.visibility) and whether a move was blocked. From these:

- **funnel**: episodes in which the goal was ever in view, ever within the success distance, and
  that stopped there (SR); and those in which the goal's *view* was shared from beyond the success
  distance (its position in view with the heading within ``SHARED_VIEW_DEG`` of the goal view's), the
  frames in which the goal image can be recognised before the agent is there;
- **wrong STOPs**: how many, how far from the goal, with the goal in view or not, heading error;
- **what P(STOP) follows**: R² of P(STOP) on the number of FORWARDs so far in the episode, on the
  FORWARDs in a row and on the turns in a row (``press_counts``), against its R² on the distance to
  the goal. An agent that sees the goal depends on the distance; one that
  counts presses on the FORWARD count (issue 22);
- **goal-pose probes** on the first ``probe_episodes``: P(STOP) on the goal pose, where the frame is
  the goal image, after k FORWARDs onto it and after k in-place turns onto it (fresh state), and
  after 30 of the agent's own steps, on the goal view and on the start view;
- **agreement with the expert** on the agent's own states, by whether the goal is in view, and how
  often the agent goes FORWARD where the expert turns;
- **stuck** episodes: a run of ``STUCK_RUN`` blocked moves;
- **search**: for the episodes that reach the step limit and for the successes, the median number of
  ``CELL_M`` floor cells visited, the share of cell changes that re-enter a cell visited before (an agent
  that loops re-enters; one that explores does not), the closest geodesic approach to the goal, the steps
  spent within the success distance and the share of those steps at the goal view (heading within
  ``VIEW_MATCH_DEG``), how many stood at the goal view and the mean P(STOP) over their steps there.

An agent is anything with ``reset()``, ``probs(obs, env) -> (A,)`` action probabilities for the
current observation (it may keep a recurrent state) and ``taken(action)``; :class:`PolicyAgent`
wraps a trained policy and :class:`ExpertAgent` the env's expert.
"""

from __future__ import annotations

import dataclasses
import gzip
import json
import math
from dataclasses import dataclass, field
from pathlib import Path

import gymnasium as gym
import numpy as np

from rfsg.envs.task import MOVE_FORWARD, STOP, TURN_LEFT, TURN_RIGHT, heading_error
from rfsg.eval.metrics import t_interval, wilson_interval

STUCK_RUN = 20
"""Consecutive blocked moves that make an episode "stuck"."""
PROBE_STEPS = (1, 4, 12)
OWN_STEPS = 30
COUNT_RISE = 0.2
"""A rise of P(STOP) on the goal pose from 1 to 12 presses beyond this reads as counting (verdict)."""
VIEW_MATCH_DEG = 30.0
"""The heading error of the "at the goal view" steps (the default view-match STOP label)."""
CELL_M = 0.5
"""The side of the floor cells of the search figures: two FORWARDs of 0.25 m."""
SHARED_VIEW_DEG = 60.0
"""A step shares the goal's view when the goal position is in view and the heading is within this of the
goal view's. The goal position in view says where the goal camera stands, not what it shows: turned away
from the agent, the goal image shows nothing the frame does (benchmarks/direction_by_view.py). The funnel
counts the steps beyond the success distance, where the view is found rather than arrived at."""


class PolicyAgent:
    """A policy at batch 1 through its fast path, greedy, with its recurrent state."""

    def __init__(self, policy, device="cpu"):
        from rfsg.models.fast import FastPolicy

        self.policy = FastPolicy(policy.eval())
        self.device = device

    def reset(self) -> None:
        import torch

        self.state = self.policy.initial_state(1, self.device)
        self.prev = torch.zeros(1, 1, dtype=torch.long, device=self.device)
        self.masks = torch.zeros(1, 1, device=self.device)

    def probs(self, obs: dict, env) -> np.ndarray:
        import torch

        batch = {k: torch.as_tensor(np.asarray(v))[None].to(self.device) for k, v in obs.items()}
        with torch.inference_mode():
            logits, _, self.state = self.policy.forward_step(batch, self.state, self.prev, self.masks)
        self.masks = torch.ones_like(self.masks)
        return torch.softmax(logits.float(), -1)[0].cpu().numpy()

    def taken(self, action: int) -> None:
        self.prev = self.prev.new_full((1, 1), int(action))


class ExpertAgent:
    """The env's shortest-path expert (``oracle_action``, with the env's expert settings) as one-hot probabilities."""

    def reset(self) -> None:
        pass

    def probs(self, obs: dict, env) -> np.ndarray:
        p = np.zeros(env.cfg.num_actions)
        p[env.oracle_action(env.cfg.expert_stop_distance or None)] = 1.0
        return p

    def taken(self, action: int) -> None:
        pass


@dataclass
class EpisodeTrace:
    episode_id: str
    p_stop: list[float] = field(default_factory=list)
    actions: list[int] = field(default_factory=list)
    expert: list[int] = field(default_factory=list)
    distance: list[float] = field(default_factory=list)
    in_view: list[bool] = field(default_factory=list)
    blocked: list[bool] = field(default_factory=list)
    heading_error: list[float] = field(default_factory=list)
    """Degrees between the agent's heading and the goal view's."""
    position: list[tuple[float, float]] = field(default_factory=list)
    """The agent's floor position (x, z) before each step."""
    success: bool = False
    spl: float = 0.0
    stopped: bool = False
    final_distance: float = math.nan
    final_heading_error: float = math.nan
    final_in_view: bool = False


def trace_episode(agent, env, episode, moves_generator=None, move_temperature: float = 1.0) -> EpisodeTrace:
    """Play ``agent`` greedily on ``episode`` and record every step (see the module doc); with a torch
    ``moves_generator``, greedy STOP and sampled moves (at ``move_temperature``) as ``rfsg eval --sample-moves``
    draws them (:func:`rfsg.models.policy.greedy_stop_sampled_moves`), so that the same seed plays the same episodes."""
    sim = env.unwrapped
    obs, info = env.reset(options={"episode": episode})
    agent.reset()
    t = EpisodeTrace(episode.episode_id)
    while True:
        p = agent.probs(obs, sim)
        action = int(np.argmax(p)) if moves_generator is None else sampled_move(p, moves_generator, move_temperature)
        t.p_stop.append(float(p[STOP]))
        t.actions.append(action)
        t.expert.append(int(info["expert_action"]))
        t.distance.append(sim.geodesic_distance())
        t.in_view.append(sim.goal_in_view())
        t.heading_error.append(math.degrees(heading_error(sim.agent.dir, sim.episode.goal_dir)))
        t.position.append((float(sim.agent.pos[0]), float(sim.agent.pos[2])))
        if action == STOP:
            t.final_heading_error = math.degrees(heading_error(sim.agent.dir, sim.episode.goal_dir))
            t.final_in_view = t.in_view[-1]
        collisions = sim._collisions
        obs, _, terminated, truncated, info = env.step(action)
        agent.taken(action)
        t.blocked.append(sim._collisions > collisions)
        if terminated or truncated:
            t.success, t.spl, t.stopped = bool(info["success"]), float(info["spl"]), bool(terminated)
            t.final_distance = sim.geodesic_distance()
            return t


def sampled_move(p: np.ndarray, generator, temperature: float = 1.0) -> int:
    """Greedy STOP, else a move drawn from ``p`` by ``generator`` (``rfsg eval --sample-moves``'s draw, at batch 1)."""
    import torch

    from rfsg.models.policy import greedy_stop_sampled_moves

    logits = torch.log(torch.as_tensor(p, dtype=torch.float32))[None]
    return int(greedy_stop_sampled_moves(logits, generator, temperature)[0])


def read_report(path) -> dict:
    """An ``rfsg diagnose --json`` file, plain or gzipped (docs/data/diagnose keeps them gzipped)."""
    path = Path(path)
    return json.loads(gzip.open(path, "rt").read() if path.name.endswith(".gz") else path.read_text())


def _place(env, pose) -> dict:
    """``place_agent`` on the simulator, the observation through the env's detector wrapper if any."""
    obs = env.unwrapped.place_agent(*pose)
    return env.observation(obs) if isinstance(env, gym.ObservationWrapper) else obs


def _probe_stop(agent, env, pose, actions) -> float | None:
    """P(STOP) at the goal pose after taking ``actions`` from ``pose`` with a fresh state, or None if
    a move was blocked (the agent would not stand on the goal pose)."""
    sim = env.unwrapped
    obs = _place(env, pose)
    agent.reset()
    for a in actions:
        agent.probs(obs, sim)
        collisions = sim._collisions
        obs, _, terminated, truncated, _ = env.step(a)
        agent.taken(a)
        if sim._collisions > collisions or terminated or truncated:
            return None
    return float(agent.probs(obs, sim)[STOP])


def _own_steps_then(agent, env, episode, pose) -> float:
    """P(STOP) at ``pose`` after ``OWN_STEPS`` of the agent's own greedy steps from the episode start
    (a STOP replaced by its most likely move, so that the episode goes on)."""
    obs, _ = env.reset(options={"episode": episode})
    agent.reset()
    for _ in range(OWN_STEPS):
        p = agent.probs(obs, env.unwrapped).copy()
        p[STOP] = -1.0
        action = int(np.argmax(p))
        obs, _, terminated, truncated, _ = env.step(action)
        agent.taken(action)
        if terminated or truncated:
            break
    return float(agent.probs(_place(env, pose), env.unwrapped)[STOP])


def probe_episode(agent, env, episode) -> dict:
    """The goal-pose probes of the module doc for one episode; entries are None where a move was blocked."""
    cfg = env.unwrapped.cfg
    gx, gz = episode.goal_xz
    gd = episode.goal_dir
    step, turn = cfg.forward_step, math.radians(cfg.turn_angle)
    out: dict = {"forward": {}, "turn": {}}
    for k in PROBE_STEPS:
        back = (gx - k * step * math.cos(gd), gz + k * step * math.sin(gd), gd)
        env.reset(options={"episode": episode})
        out["forward"][k] = _probe_stop(agent, env, back, [MOVE_FORWARD] * k)
        env.reset(options={"episode": episode})
        out["turn"][k] = _probe_stop(agent, env, (gx, gz, gd + k * turn), [TURN_RIGHT] * k)
    out["own_then_goal"] = _own_steps_then(agent, env, episode, (gx, gz, gd))
    sx, sz = episode.start_xz
    out["own_then_start"] = _own_steps_then(agent, env, episode, (sx, sz, episode.start_dir))
    return out


def press_counts(actions) -> dict[str, np.ndarray]:
    """For each step of an episode, counted before it: FORWARDs so far, FORWARDs in a row, turns in a row."""
    out = {k: np.zeros(len(actions), np.int64) for k in ("forward_count", "forward_run", "turn_run")}
    total = fwd = turn = 0
    for i, a in enumerate(actions):
        out["forward_count"][i], out["forward_run"][i], out["turn_run"][i] = total, fwd, turn
        total += a == MOVE_FORWARD
        fwd = fwd + 1 if a == MOVE_FORWARD else 0
        turn = turn + 1 if a in (TURN_LEFT, TURN_RIGHT) else 0
    return out


def r_squared(x, y) -> float:
    """R² of the least-squares line of ``y`` on ``x`` (the squared Pearson correlation); nan if either is constant."""
    x, y = np.asarray(x, np.float64), np.asarray(y, np.float64)
    if len(x) < 2 or x.std() == 0 or y.std() == 0:
        return math.nan
    return float(np.corrcoef(x, y)[0, 1] ** 2)


def _mean(values) -> float:
    values = [v for v in values if v is not None]
    return float(np.mean(values)) if values else math.nan


def _share(mask, of=None) -> float:
    mask = np.asarray(mask, bool)
    of = np.ones_like(mask) if of is None else np.asarray(of, bool)
    return float(mask[of].mean()) if of.any() else math.nan


def _auc(score: np.ndarray, positive: np.ndarray) -> float:
    """ROC-AUC of ``score`` for the ``positive`` steps (nan without both kinds): does P(STOP) tell the
    steps within the success distance from the others."""
    from rfsg.detect.encoder_eval import roc_auc

    positive = np.asarray(positive, bool)
    if positive.all() or not positive.any():
        return math.nan
    return float(roc_auc(score[positive], score[~positive]))


def _longest_run(flags) -> int:
    best = run = 0
    for f in flags:
        run = run + 1 if f else 0
        best = max(best, run)
    return best


def view_shared(in_view, heading_error, distance, success_distance: float) -> bool:
    """Did a step of the episode share the goal's view (``SHARED_VIEW_DEG``) from beyond the success
    distance? Arriving at the goal facing its way shares the view too; those steps do not count."""
    return bool(np.any(np.asarray(in_view, bool) & (np.asarray(heading_error) <= SHARED_VIEW_DEG)
                       & (np.asarray(distance) >= success_distance)))


def cell_walk(position) -> tuple[int, float]:
    """The floor cells (``CELL_M``) of a path: -> (cells visited, share of the cell changes that enter a
    cell visited before; nan without a change)."""
    cells = [tuple(c) for c in np.floor(np.asarray(position, float).reshape(-1, 2) / CELL_M).astype(int)]
    seen, changes, again = set(cells[:1]), 0, 0
    for prev, cell in zip(cells, cells[1:]):
        if cell != prev:
            changes += 1
            again += cell in seen
            seen.add(cell)
    return len(seen), (again / changes if changes else math.nan)


def at_goal_view(t: EpisodeTrace, success_distance: float) -> np.ndarray:
    """(steps,) bool: within the success distance and heading within ``VIEW_MATCH_DEG`` of the goal view's
    (all False for traces written before headings were recorded)."""
    if not t.heading_error:
        return np.zeros(len(t.distance), bool)
    return (np.array(t.distance) < success_distance) & (np.array(t.heading_error) <= VIEW_MATCH_DEG)


def _search(traces: list[EpisodeTrace], success_distance: float) -> dict:
    walks = [cell_walk(t.position) for t in traces]
    at_view = [at_goal_view(t, success_distance) for t in traces]
    p_view = np.concatenate([np.array(t.p_stop)[v] for t, v in zip(traces, at_view)]) if traces else np.zeros(0)
    near = sum(sum(d < success_distance for d in t.distance) for t in traces)
    return {"episodes": len(traces),
            "at_goal_view": int(sum(v.any() for v in at_view)),
            "p_stop_at_goal_view": float(p_view.mean()) if len(p_view) else math.nan,
            "median_cells": float(np.median([w[0] for w in walks])) if walks else math.nan,
            "median_reentry_share": float(np.nanmedian([w[1] for w in walks]))
            if any(not math.isnan(w[1]) for w in walks) else math.nan,
            "median_closest_m": float(np.median([min(t.distance + [t.final_distance]) for t in traces]))
            if traces else math.nan,
            "median_steps_near": float(np.median([sum(d < success_distance for d in t.distance) for t in traces]))
            if traces else math.nan,
            # pooled over the group's steps: does the agent face the goal view where a STOP would succeed?
            "goal_view_share_near": float(sum(v.sum() for v in at_view) / near) if near else math.nan}


def summarize(traces: list[EpisodeTrace], probes: list[dict], success_distance: float) -> dict:
    """The figures of the module doc from the traces and probes."""
    n = len(traces)
    seen = [any(t.in_view) for t in traces]
    near = [min(t.distance + [t.final_distance]) < success_distance for t in traces]
    wrong = [t for t in traces if t.stopped and not t.success]
    steps = {k: np.concatenate([getattr(t, k) for t in traces]) for k in
             ("p_stop", "actions", "expert", "distance", "in_view")}
    counts = [press_counts(t.actions) for t in traces]
    steps.update({k: np.concatenate([c[k] for c in counts]) for k in counts[0]})
    stops = [(t.actions[i - 1] if i else -1) for t in traces for i, a in enumerate(t.actions) if a == STOP]
    turns = np.isin(steps["expert"], (TURN_LEFT, TURN_RIGHT))
    agree = steps["actions"] == steps["expert"]
    in_view = steps["in_view"].astype(bool)
    stuck = [t.episode_id for t in traces if _longest_run(t.blocked) >= STUCK_RUN]
    figures = {
        "episodes": n,
        "sr": _mean([float(t.success) for t in traces]),
        "sr_ci95": wilson_interval(int(sum(t.success for t in traces)), n),
        "spl": _mean([t.spl for t in traces]),
        "spl_ci95": t_interval([t.spl for t in traces]),
        "mean_steps": _mean([len(t.actions) for t in traces]),
        "funnel": {"goal_seen": int(sum(seen)), "within_success_distance": int(sum(near)),
                   "stopped_there": int(sum(t.success for t in traces)),
                   "never_seen_successes": int(sum(t.success for t, s in zip(traces, seen) if not s)),
                   "never_seen": int(n - sum(seen))},
        "wrong_stops": {"count": len(wrong),
                        "median_distance": float(np.median([t.final_distance for t in wrong])) if wrong else math.nan,
                        "goal_in_view": int(sum(t.final_in_view for t in wrong)),
                        "median_heading_error_deg": float(np.median([t.final_heading_error for t in wrong]))
                        if wrong else math.nan},
        "stops": {"count": len(stops), "after_forward": int(sum(a == MOVE_FORWARD for a in stops))},
        "step_limit": int(sum(not t.stopped for t in traces)),
        "p_stop_auc_near": _auc(steps["p_stop"], steps["distance"] < success_distance),
        "p_stop_r2": {"forward_count": r_squared(steps["forward_count"], steps["p_stop"]),
                      "forward_run": r_squared(steps["forward_run"], steps["p_stop"]),
                      "turn_run": r_squared(steps["turn_run"], steps["p_stop"]),
                      "distance": r_squared(steps["distance"], steps["p_stop"])},
        "agreement": {"all": _share(agree), "goal_in_view": _share(agree, in_view),
                      "goal_not_in_view": _share(agree, ~in_view),
                      "forward_where_expert_turns": _share(steps["actions"] == MOVE_FORWARD, turns)},
        "stuck": {"count": len(stuck), "episodes": stuck},
    }
    heading = np.concatenate([t.heading_error for t in traces]) if all(t.heading_error for t in traces) else None
    if heading is not None:  # the steps where a STOP would be a success that the camera can see
        at_view = (steps["distance"] < success_distance) & (heading <= VIEW_MATCH_DEG)
        shared = [view_shared(t.in_view, t.heading_error, t.distance, success_distance) for t in traces]
        figures["funnel"]["view_shared"] = int(sum(shared))
        figures["funnel"]["view_shared_within_success_distance"] = int(sum(s and m for s, m in zip(shared, near)))
        figures["funnel"]["never_shared_successes"] = int(sum(t.success for t, s in zip(traces, shared) if not s))
        figures["at_goal_view"] = {"steps": int(at_view.sum()),
                                   "episodes": int(sum(at_goal_view(t, success_distance).any() for t in traces)),
                                   "mean_p_stop": float(steps["p_stop"][at_view].mean()) if at_view.any() else math.nan,
                                   "stopped": int(sum(a == STOP for a in steps["actions"][at_view]))}
    if all(t.position for t in traces):  # traces written before positions were recorded have none
        figures["search"] = {"cell_m": CELL_M, "step_limit": _search([t for t in traces if not t.stopped], success_distance),
                             "successes": _search([t for t in traces if t.success], success_distance)}
    if probes:
        figures["goal_pose"] = {
            "episodes": len(probes),
            "after_forwards": {str(k): _mean([p["forward"][k] for p in probes]) for k in PROBE_STEPS},
            "after_turns": {str(k): _mean([p["turn"][k] for p in probes]) for k in PROBE_STEPS},
            "own_steps": OWN_STEPS,
            "after_own_steps_goal_view": _mean([p["own_then_goal"] for p in probes]),
            "after_own_steps_start_view": _mean([p["own_then_start"] for p in probes]),
        }
    figures["verdict"] = verdict(figures)
    return figures


def verdict(f: dict) -> str:
    """One line: the first failure that explains the SR, in the order of the funnel."""
    r2 = f["p_stop_r2"]
    r2f = max((v for v in (r2["forward_count"], r2["forward_run"], r2["turn_run"]) if not math.isnan(v)),
              default=math.nan)
    r2d = r2["distance"]
    fun, n = f["funnel"], f["episodes"]
    parts = [f"SR {f['sr']:.2f}"]
    if not math.isnan(r2f) and r2f > 0.3 and (math.isnan(r2d) or r2f > r2d):
        parts.append(f"STOP is counted, not seen (R² {r2f:.2f} on a press count vs {r2d:.2f} on the distance)")
    gp = f.get("goal_pose")
    for kind in ("forwards", "turns") if gp else ():  # on the goal view, P(STOP) should not grow with presses
        a, z = gp[f"after_{kind}"]["1"], gp[f"after_{kind}"]["12"]
        if not (math.isnan(a) or math.isnan(z)) and z - a > COUNT_RISE:
            parts.append(f"STOP is counted, not seen (on the goal pose P(STOP) {a:.3f} after 1 {kind[:-1]}, "
                         f"{z:.3f} after 12)")
    if gp and not math.isnan(gp["after_forwards"]["1"]) and gp["after_forwards"]["1"] < 0.5:
        parts.append(f"does not stop on the goal view (P(STOP) {gp['after_forwards']['1']:.3f} after one FORWARD)")
    if n and f["wrong_stops"]["count"] > 0.3 * n:
        parts.append(f"stops wrongly in {f['wrong_stops']['count']}/{n} episodes "
                     f"(median {f['wrong_stops']['median_distance']:.1f} m)")
    if n and f["step_limit"] > 0.3 * n:
        parts.append(f"runs out of steps in {f['step_limit']}/{n} episodes ({fun['within_success_distance']} came "
                     f"within the success distance, {fun['stopped_there']} stopped there)")
    if n and fun["never_seen"] > 0.2 * n and fun["never_seen_successes"] == 0:
        parts.append(f"does not search ({fun['never_seen']}/{n} never see the goal, none succeed)")
    if n and "view_shared" in fun and n - fun["view_shared"] > 0.3 * n:
        parts.append(f"never finds the goal's view in {n - fun['view_shared']}/{n} episodes "
                     f"({fun['never_shared_successes']} of them succeed)")
    if f["stuck"]["count"]:
        parts.append(f"stuck in {f['stuck']['count']}")
    if len(parts) == 1:
        parts.append("STOP is seen" + ("" if math.isnan(r2f) else f" (R² {r2f:.2f} FORWARD count vs {r2d:.2f} distance)"))
    return "; ".join(parts)


def diagnose(agent, env_cfg, episodes, *, probe_episodes: int = 50, seed: int = 0, detector_cfg=None,
             progress=None, sample_moves: bool = False, move_temperature: float = 1.0) -> tuple[dict, list[EpisodeTrace]]:
    """Trace ``agent`` on ``episodes`` and probe the first ``probe_episodes``; -> (figures, traces).
    ``sample_moves``: the traces take greedy STOP and moves drawn from a generator seeded with ``seed``
    at ``move_temperature`` (the probes stay greedy)."""
    import torch

    from rfsg.envs.vector import _make_env

    env = _make_env(dataclasses.replace(env_cfg, supervision=True), list(episodes), seed, detector_cfg)
    base = env.unwrapped
    generator = torch.Generator().manual_seed(seed) if sample_moves else None
    try:
        env.reset(seed=seed)
        traces, probes = [], []
        for i, ep in enumerate(episodes):
            traces.append(trace_episode(agent, env, ep, generator, move_temperature))
            if i < probe_episodes:
                probes.append(probe_episode(agent, env, ep))
            if progress:
                progress(traces[-1])
    finally:
        env.close()
    return summarize(traces, probes, base.cfg.success_distance), traces


def format_report(f: dict, title: str) -> str:
    """The figures as the text ``rfsg diagnose`` prints."""
    fun, ws, r2, ag, st = f["funnel"], f["wrong_stops"], f["p_stop_r2"], f["agreement"], f["stops"]
    n = f["episodes"]
    ci = f["sr_ci95"] or (math.nan, math.nan)
    lines = [title, f"  SR {f['sr']:.3f} [{ci[0]:.3f}, {ci[1]:.3f}]  SPL {f['spl']:.3f}  mean steps "
                    f"{f['mean_steps']:.0f}  ({n} episodes)",
             f"  funnel: goal in view {fun['goal_seen']}/{n} -> within the success distance "
             f"{fun['within_success_distance']} -> stopped there {fun['stopped_there']}; "
             f"never in view {fun['never_seen']} (successes {fun['never_seen_successes']})"
             + (f"; the goal's view shared from beyond the success distance (in view, heading within "
                f"{SHARED_VIEW_DEG:.0f} deg) in {fun['view_shared']}/{n}, "
                f"{fun['view_shared_within_success_distance']} of them within the success distance, "
                f"{fun['never_shared_successes']} successes without" if "view_shared" in fun else ""),
             f"  wrong STOPs {ws['count']}: median {ws['median_distance']:.2f} m from the goal, goal in view at "
             f"{ws['goal_in_view']}, median heading error {ws['median_heading_error_deg']:.0f} deg",
             f"  STOPs right after a FORWARD: {st['after_forward']}/{st['count']}; episodes at the step limit "
             f"{f['step_limit']}; ROC-AUC of P(STOP) for 'within the success distance' {f['p_stop_auc_near']:.2f}",
             f"  R² of P(STOP): on the FORWARD count {r2['forward_count']:.3f}, on the FORWARDs in a row "
             f"{r2['forward_run']:.3f}, on the turns in a row {r2['turn_run']:.3f}, on the distance {r2['distance']:.3f}",
             f"  agreement with the expert on its own states {ag['all']:.2f} (goal in view {ag['goal_in_view']:.2f}, "
             f"not in view {ag['goal_not_in_view']:.2f}); FORWARD where the expert turns "
             f"{ag['forward_where_expert_turns']:.2f}",
             f"  stuck ({STUCK_RUN}+ blocked moves in a row): {f['stuck']['count']}"]
    av = f.get("at_goal_view")
    if av:
        lines.append(f"  at the goal view (within the success distance, heading within {VIEW_MATCH_DEG:.0f} deg): "
                     f"{av['episodes']}/{n} episodes, {av['steps']} steps, mean P(STOP) {av['mean_p_stop']:.3f}, "
                     f"STOP taken {av['stopped']}")
    se = f.get("search")
    if se:
        lines.append(f"  search ({se['cell_m']} m cells): " + "; ".join(
            f"{label} {g['episodes']} ({g['at_goal_view']} at the goal view, mean P(STOP) there "
            f"{g['p_stop_at_goal_view']:.2f}): median {g['median_cells']:.0f} cells, {g['median_reentry_share']:.0%} of "
            f"the cell changes re-enter a visited cell, closest approach {g['median_closest_m']:.2f} m, "
            f"{g['median_steps_near']:.0f} steps within the success distance"
            for label, g in (("at the step limit", se["step_limit"]), ("successes", se["successes"]))
            if g["episodes"]))
    gp = f.get("goal_pose")
    if gp:
        fw = ", ".join(f"{k}: {v:.3f}" for k, v in gp["after_forwards"].items())
        tu = ", ".join(f"{k}: {v:.3f}" for k, v in gp["after_turns"].items())
        lines += [f"  P(STOP) on the goal pose ({gp['episodes']} episodes): after k FORWARDs {{{fw}}}, "
                  f"after k turns {{{tu}}}",
                  f"  P(STOP) after {gp['own_steps']} own steps: on the goal view "
                  f"{gp['after_own_steps_goal_view']:.3f}, on the start view {gp['after_own_steps_start_view']:.3f}"]
    lines.append(f"  verdict: {f['verdict']}")
    return "\n".join(lines)
