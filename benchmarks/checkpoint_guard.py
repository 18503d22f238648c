"""The navigation guard of a shipped checkpoint: named episodes that it solves greedily and that a
goal-blind agent does not, stored next to the checkpoint (``NAME.guard.json``) for
tests/test_shipped_checkpoints.py.

For every candidate episode (the first ``--candidates`` of each ``--sets`` of the checkpoint's benchmark) it
runs, greedily, with ``rfsg.eval.runner.run_episodes``:

- ``real``: the checkpoint as shipped;
- ``goal_constant``: the same policy with its goal input (``imagegoal`` and the goal view's detections)
  replaced by a constant, mid-grey, no detections: a goal-blind agent;
- ``goal_swapped``: the same policy shown the goal of another apartment (``DECOY``);
- ``random``: the uniform random agent (``rfsg eval --agent random``, seed 0).

The named episodes are those that ``real`` solves and neither goal-blind variant does, at most
``--named``, in candidate order. The floor on their SR is ``--floor``; the file keeps the SR of every
variant on the named episodes and on all candidates, ``real``'s exact actions on each named episode,
and the largest change of its logits when the goal is swapped along its own path.

``--write`` also writes the summary line of the model card (``NAME.md``, between ``<!-- checkpoint_guard -->``
and ``<!-- /checkpoint_guard -->``); ``--card`` rewrites only that line, from the guard file already there.

usage: python benchmarks/checkpoint_guard.py rfsg/data/checkpoints/film_pt_il_64_v1.pt [--candidates 50]
       [--sets test_easy val_easy] [--named 4] [--floor 0.75] [--write | --card]
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import re
import sys
import time
from pathlib import Path

import numpy as np
import torch

GOAL_KEYS = ("imagegoal", "imagegoal_detections", "imagegoal_num_detections")
DECOY = ("v1/val_easy", 0)
"""The other apartment whose goal the ``goal_swapped`` variant is shown: a val scene, never a test one."""
GREY = 128


class GoalOverride:
    """An agent that shows ``inner`` (a ``PolicyAgent``) the goal ``goal`` (the three GOAL_KEYS, one env's
    arrays) instead of the episode's, at every step."""

    def __init__(self, inner, goal: dict, name: str):
        self.inner, self.goal, self.name = inner, goal, name

    @property
    def state(self):
        return self.inner.state

    def reset(self, num_envs: int) -> None:
        self.inner.reset(num_envs)

    def act(self, obs: dict, starts: np.ndarray, envs=None) -> np.ndarray:
        return self.inner.act(override_goal(obs, self.goal), starts, envs)


def override_goal(obs: dict, goal: dict | None) -> dict:
    """``obs`` (a batch) with the goal keys replaced by ``goal`` broadcast over the batch (``None``: as is)."""
    if goal is None:
        return obs
    out = dict(obs)
    for k in GOAL_KEYS:
        out[k] = np.broadcast_to(np.asarray(goal[k]), np.shape(obs[k])).astype(np.asarray(obs[k]).dtype)
    return out


def constant_goal(cfg) -> dict:
    """A goal that carries no information: a uniform mid-grey image and no detections."""
    r, k = cfg.env.resolution, cfg.env.max_detections
    return {"imagegoal": np.full((r, r, 3), GREY, np.uint8), "imagegoal_detections": np.zeros((k, 6), np.float32),
            "imagegoal_num_detections": np.zeros((1,), np.int64)}


def episode(set_name: str, index: int):
    from rfsg.envs.episodes import episode_set_path, load_episodes

    return load_episodes(episode_set_path(set_name))[index]


def single_env(cfg, ep):
    """The env a ``rfsg eval`` worker plays ``ep`` in (``eval.max_steps``, the checkpoint's detector), in
    this process."""
    from rfsg.envs.vector import _make_env
    from rfsg.eval.evaluate import run_config

    return _make_env(run_config(cfg).env, [ep], cfg.seed, cfg.detector)


def batched(obs: dict) -> dict:
    return {k: np.asarray(v)[None] for k, v in obs.items()}


def goal_of(cfg, ep) -> dict:
    """The goal observation (GOAL_KEYS) of episode ``ep`` as the env renders it at reset."""
    env = single_env(cfg, ep)
    try:
        obs, _ = env.reset(seed=cfg.seed)
        return {k: np.asarray(obs[k]).copy() for k in GOAL_KEYS}
    finally:
        env.close()


def load(path):
    """``(policy, cfg)``: the checkpoint on the CPU with the evaluation settings of ``rfsg eval`` (greedy,
    500-step limit), as ``rfsg eval --checkpoint PATH`` resolves them."""
    from rfsg.eval.evaluate import resolve_config

    args = argparse.Namespace(checkpoint=str(path), config=None, overrides=["eval.num_envs=1"], device="cpu")
    cfg, policy = resolve_config(args)
    return policy, cfg


def agents(policy, cfg, decoy_goal: dict) -> dict:
    from rfsg.eval.agents import PolicyAgent, RandomAgent

    def greedy():
        return PolicyAgent(policy, "cpu", deterministic=True)

    return {"real": greedy(), "goal_constant": GoalOverride(greedy(), constant_goal(cfg), "goal_constant"),
            "goal_swapped": GoalOverride(greedy(), decoy_goal, "goal_swapped"),
            "random": RandomAgent(cfg.env.num_actions, cfg.seed)}


def run(agent, cfg, episodes: list):
    """``run_episodes`` of ``agent`` on ``episodes`` (one env, the eval settings of ``cfg``)."""
    from rfsg.eval.evaluate import make_eval_envs, run_config
    from rfsg.eval.runner import run_episodes

    envs = make_eval_envs(dataclasses.replace(cfg, eval=dataclasses.replace(cfg.eval, num_envs=1)), episodes)
    try:
        return run_episodes(agent, run_config(cfg), episodes, envs)
    finally:
        envs.close()


@torch.inference_mode()
def logits_along(policy, cfg, ep, actions: list[int], goal: dict | None = None, blind: dict | None = None) -> np.ndarray:
    """(T, A) logits of the greedy policy along the fixed action sequence ``actions`` from the start of
    ``ep``, shown the goal ``goal`` (None: the episode's own); ``blind`` (a goal) is then put in place of
    whatever goal it was shown, as a goal-blind agent would see it."""
    from rfsg.models.fast import FastPolicy
    from rfsg.rl.rollout import obs_to_torch

    fast = FastPolicy(policy.eval())
    env = single_env(cfg, ep)
    out = []
    try:
        obs, _ = env.reset(seed=cfg.seed)
        state = fast.initial_state(1, "cpu")
        prev, masks = torch.zeros(1, 1, dtype=torch.long), torch.zeros(1, 1)
        for a in actions:
            seen = override_goal(override_goal(batched(obs), goal), blind)
            logits, _, state = fast.forward_step(obs_to_torch(seen, "cpu"), state, prev, masks)
            out.append(logits[0].float().numpy())
            obs, _, terminated, truncated, _ = env.step(a)
            prev, masks = torch.tensor([[a]]), torch.ones(1, 1)
            if terminated or truncated:
                break
    finally:
        env.close()
    return np.stack(out)


def goal_effect(policy, cfg, ep, actions, decoy_goal, blind=None) -> dict:
    """How much swapping the goal for ``decoy_goal`` changes the logits along ``actions``."""
    own = logits_along(policy, cfg, ep, actions, None, blind)
    swapped = logits_along(policy, cfg, ep, actions, decoy_goal, blind)
    diff = np.abs(own - swapped)
    return {"steps": len(own), "max_abs_logit_change": float(diff.max()),
            "greedy_actions_changed": int((own.argmax(-1) != swapped.argmax(-1)).sum())}


CARD_START, CARD_END = "<!-- checkpoint_guard -->", "<!-- /checkpoint_guard -->"


def card_text(guard: dict) -> str:
    """The model card's line about the guard, from the guard file."""
    m, named = guard["measured"], guard["named"]
    on = m["sr_on_named"]
    k, solved, cands = len(named), len(m["solved"]), m["candidates"]
    changes = [e["max_abs_logit_change"] for e in m["goal_swap_along_own_path"].values()]
    sets = re.search(r"--sets (.+?) --candidates (\d+)", guard["written_by"])
    cands = f"{cands} candidates (the first {sets[2]} of {', '.join(sets[1].split())})"
    if not guard["goal_blind"]:
        return (f"the {k} episodes among its {solved} greedy successes in {cands} that neither goal-blind "
                f"variant solves (the policy shown a constant grey goal, or another apartment's goal) are named; "
                f"tests/test_shipped_checkpoints.py checks greedy SR >= {guard['sr_floor']:g} on them (measured "
                f"{on['real']:.2f}; goal-constant {on['goal_constant']:.2f} and random {on['random']:.2f}, both run in the "
                f"test too; goal-swapped {on['goal_swapped']:.2f}), that another apartment's goal "
                f"changes its logits (by {min(changes):.2f}-{max(changes):.2f} on the {k}), and its exact actions")
    traces = {tuple(n["actions"]) for n in named}
    same = f", with the same {len(named[0]['actions'])} actions in each" if len(traces) == 1 and k > 1 else ""
    ids = ", ".join(n["episode_id"] for n in named)
    return (f"it solves {solved} of {cands}: {ids}; and so do its goal-blind variants (SR there: "
            f"goal-constant {on['goal_constant']:.2f}, goal-swapped {on['goal_swapped']:.2f}){same}; another "
            f"apartment's goal changes its logits by at most {max(changes):.1e}. **It does not use its goal.** "
            f"tests/test_shipped_checkpoints.py checks SR >= {guard['sr_floor']:g} there (random "
            f"{on['random']:.2f}) and the exact actions; its two goal checks are strict expected failures "
            f"(goal_blind in the guard)")


def write_card(ckpt: Path, guard: dict) -> Path:
    from rfsg.bench.docs import write_block

    card = ckpt.with_suffix(".md")
    write_block(card, CARD_START, CARD_END, card_text(guard))
    return card


def dump(guard: dict) -> str:
    """The guard as JSON, one line per list of numbers (the action traces)."""
    text = json.dumps(guard, indent=1)
    return re.sub(r"\[[\d\s,.\-]+\]", lambda m: json.dumps(json.loads(m.group(0))), text) + "\n"


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("checkpoint")
    p.add_argument("--sets", nargs="+", default=["test_easy"], help="shipped episode sets of the checkpoint's version")
    p.add_argument("--candidates", type=int, default=50, help="first N episodes of each set")
    p.add_argument("--named", type=int, default=4)
    p.add_argument("--floor", type=float, default=0.75)
    p.add_argument("--write", action="store_true", help="write NAME.guard.json beside the checkpoint, and the card's line")
    p.add_argument("--card", action="store_true", help="only the card's line, from the NAME.guard.json there")
    args = p.parse_args(argv)
    ckpt = Path(args.checkpoint)
    if args.card:
        print(f"wrote {write_card(ckpt, json.loads(ckpt.with_suffix('.guard.json').read_text()))}")
        return 0
    torch.set_num_threads(1)
    t0 = time.time()
    policy, cfg = load(ckpt)
    decoy = episode(*DECOY)
    decoy_goal = goal_of(cfg, decoy)
    cands = [(s, i) for s in args.sets for i in range(args.candidates)]
    eps = [episode(f"{cfg.env.version}/{s}", i) for s, i in cands]
    results = {}
    for name, agent in agents(policy, cfg, decoy_goal).items():
        t = time.time()
        results[name] = run(agent, cfg, eps)
        ok = [r.result.success for r in results[name]]
        print(f"{name:<14} SR {np.mean(ok):.3f} ({sum(ok)}/{len(ok)}) in {time.time() - t:.0f} s", flush=True)
    solved = [k for k in range(len(eps)) if results["real"][k].result.success]
    named = [k for k in solved if not results["goal_constant"][k].result.success
             and not results["goal_swapped"][k].result.success][: args.named]
    # A checkpoint whose every success a goal-blind variant repeats is goal-blind: its solved episodes are
    # named all the same, for the floor against the random agent and the action trace.
    goal_blind = not named
    if goal_blind:
        named = solved[: args.named]
    for k in solved:
        print(f"  solved {eps[k].episode_id}: {len(results['real'][k].actions)} steps; goal_constant "
              f"{results['goal_constant'][k].result.success}, goal_swapped {results['goal_swapped'][k].result.success}")
    effects = {eps[k].episode_id: goal_effect(policy, cfg, eps[k], results["real"][k].actions, decoy_goal) for k in named}
    guard = {
        "written_by": f"python benchmarks/checkpoint_guard.py {ckpt.as_posix()} --sets {' '.join(args.sets)} "
                      f"--candidates {args.candidates} --named {args.named} --floor {args.floor} --write",
        "why": ("named: episodes of the candidates that the checkpoint solves greedily (500-step limit) and that "
                "neither goal-blind variant solves (goal_constant: its goal input a constant grey image with no "
                "detections; goal_swapped: shown the goal of the other apartment DECOY); floor: the least SR on "
                "them that the test accepts. goal_blind: no such episode exists, every success is repeated by a "
                "goal-blind variant; the named episodes are then the solved ones"),
        "decoy": {"set": DECOY[0], "index": DECOY[1], "episode_id": decoy.episode_id, "scene_id": decoy.scene_id},
        "named": [{"set": f"{cfg.env.version}/{cands[k][0]}", "index": cands[k][1], "episode_id": eps[k].episode_id,
                   "scene_id": eps[k].scene_id, "actions": results["real"][k].actions} for k in named],
        "sr_floor": args.floor,
        "goal_blind": goal_blind,
        "measured": {
            "candidates": len(eps),
            "sr_on_candidates": {n: float(np.mean([r.result.success for r in rs])) for n, rs in results.items()},
            "sr_on_named": {n: float(np.mean([rs[k].result.success for k in named])) if named else None
                            for n, rs in results.items()},
            "steps_on_named": {n: [len(rs[k].actions) for k in named] for n, rs in results.items()},
            "solved": {eps[k].episode_id: {n: bool(rs[k].result.success) for n, rs in results.items()} for k in solved},
            "goal_swap_along_own_path": effects,
            "seconds": round(time.time() - t0),
        },
    }
    print(json.dumps(guard["measured"], indent=1))
    if args.write:
        out = ckpt.with_suffix(".guard.json")
        out.write_text(dump(guard))
        print(f"wrote {out} and {write_card(ckpt, guard)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
