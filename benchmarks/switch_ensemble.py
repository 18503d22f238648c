"""A second encoder for the STOP switch: does another trained agent's switch, read beside the shipped agent's
on the same frames, fire at the goal views it reads low without firing more in the wrong places?

Session 23 found the shipped RFSG agent's switch limited by its embedding: no readout of anything else the
agent holds fires on more goal views at its rate of wrong frames. A second, independently trained encoder
errs elsewhere if its errors are not the same as the first's; an ensemble of the two switches then gains
what neither has alone. The FiLM agent's switch (a different fusion, trained by its own DAgger and PPO runs)
is such an encoder, already trained. Both switches read one frame and the goal, so on the shipped agent's
walks the second one is a pure function of the frames.

- **Walks.** The shipped agent (``--agent``) plays its val runs as ``rfsg eval --sample-moves --seed S``
  plays them, with STOP masked so that every run goes on to the step limit: the moves are drawn at every
  step whatever the STOP (:func:`rfsg.models.policy.greedy_stop_sampled_moves`), so the run under any STOP
  rule is the prefix of this walk up to the rule's first firing, exactly. One generator draws the moves of
  all the runs in turn, so after the first run they are not the eval's draws (its runs end at their STOP):
  the agent's own row is its SR on these walks, and every rule is paired with it. At every frame it records both
  switches' logits, the largest move probability, the goal-view label and the geodesic distance. The same on
  ``--train-episodes`` training-split walks (seed ``--seed``), where the ensembles' operating points are set.
- **Rules** (fixed before the replay), each a combined switch logit z in the agent's own STOP:
  ``s = sigmoid(z - logit(threshold))``, STOP where ``s`` beats (1 - s) times the largest move probability
  (:func:`rfsg.models.policy.stop_switch_log_probs` at the argmax). The agent's own is z = its switch; the
  second agent's alone; their mean; their mean and their minimum shifted so that they fire on the training
  walks' frames away from the goal view as often as the agent's own switch does; its own or the second's.
- **Scores** on the val frames and runs: the two logits' correlation; ROC-AUC of the combined logit for the goal view, the share of
  goal-view frames it fires on and its number of firing frames away from them, and SR, wrong STOPs and never
  STOPs of the replayed runs, with SR's paired difference from the agent's own (bootstrap over runs, 95%).

usage: python benchmarks/switch_ensemble.py --agent A.pt --second B.pt [--train-episodes 100]
           [--train-steps 300] [--seed 7] [--val-seed 101 ...] [--difficulty easy --difficulty medium]
           [--cache DIR] [--docs PAGE --snippet NAME]
"""

from __future__ import annotations

import argparse
import importlib.util
import math
import time
from pathlib import Path

import numpy as np
import torch

from rfsg.bench.docs import write_block
from rfsg.detect.encoder_eval import roc_auc
from rfsg.envs.task import STOP
from rfsg.eval.diagnose import PolicyAgent, sampled_move
from rfsg.eval.metrics import bootstrap_interval
from rfsg.models.supervision import STOP_SUCCESS
from rfsg.rl.checkpoint import load_policy

_spec = importlib.util.spec_from_file_location("switch_readouts", Path(__file__).with_name("switch_readouts.py"))
switch_readouts = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(switch_readouts)


class Switch:
    """One policy at batch 1 on its fast path; ``step`` -> (its action probabilities, its switch logit)."""

    def __init__(self, checkpoint: str):
        self.policy, self.cfg = load_policy(checkpoint, "cpu")
        self.agent = PolicyAgent(self.policy)
        self._embedding = None
        self.policy.encoder.visual_fc.register_forward_hook(lambda m, i, o: setattr(self, "_embedding", o))

    def reset(self):
        self.agent.reset()

    def step(self, obs, sim) -> tuple[np.ndarray, float]:
        p = self.agent.probs(obs, sim)
        with torch.inference_mode():
            return p, float(self.policy.supervision(self._embedding)[0, STOP_SUCCESS])


def walk(agent: Switch, second: Switch, env, runs: int, generator, episodes=None) -> dict[str, np.ndarray]:
    """``runs`` walks with STOP masked (of ``episodes`` in order, else the env's sampled ones), to the step limit."""
    sim = env.unwrapped
    rows = {k: [] for k in ("run", "z_agent", "z_second", "move_max", "own_stop", "view", "distance")}
    for i in range(runs):
        obs, info = env.reset(options=None if episodes is None else {"episode": episodes[i]})
        agent.reset()
        second.reset()
        while True:
            p, z = agent.step(obs, sim)
            _, z2 = second.step(obs, sim)
            rows["run"].append(i)
            rows["z_agent"].append(z)
            rows["z_second"].append(z2)
            rows["move_max"].append(float(p[1:].max() / max(1.0 - p[STOP], 1e-12)))
            rows["own_stop"].append(bool(p.argmax() == STOP))
            rows["view"].append(bool(info["goal_relative"][STOP_SUCCESS] > 0.5))
            rows["distance"].append(sim.geodesic_distance())
            masked = p.copy()
            masked[STOP] = 0.0
            action = sampled_move(masked, generator)
            obs, _, terminated, truncated, info = env.step(action)
            agent.agent.taken(action)
            second.agent.taken(action)
            if terminated or truncated:
                break
    return {k: np.asarray(v) for k, v in rows.items()}


def record(agent_ckpt: str, second_ckpt: str, kind: str, out: Path, *, seed: int, episodes: int = 0,
           steps: int = 0, difficulty: str = "") -> dict[str, np.ndarray]:
    """``kind`` "train": training-split walks of ``steps``; "val": the val episodes of ``difficulty`` to the
    eval's step limit, seeded as rfsg eval --seed. Cached in ``out`` (a .npz), which a later call reads."""
    if out.is_file():
        return dict(np.load(out))
    torch.set_num_threads(1)
    agent, second = Switch(agent_ckpt), Switch(second_ckpt)
    generator = torch.Generator().manual_seed(seed)
    t0 = time.time()
    env, env_cfg, eps = switch_readouts.walk_env(agent.cfg, kind, seed, steps, difficulty)
    rows = walk(agent, second, env, episodes if eps is None else len(eps), generator, episodes=eps)
    env.close()
    rows.update(success_distance=np.float64(env_cfg.success_distance), threshold=np.float64(agent.cfg.model.stop_threshold))
    out.parent.mkdir(parents=True, exist_ok=True)
    np.savez_compressed(out, **rows)
    print(f"{out}: {len(rows['run'])} frames in {time.time() - t0:.0f} s", flush=True)
    return rows


def margin(d: dict, z: np.ndarray) -> np.ndarray:
    """How far ``z``, as the agent's switch logit, is past its STOP at each frame (STOP at the argmax of its
    action distribution where this is > 0)."""
    t = float(d["threshold"])
    return z - math.log(t / (1.0 - t)) - np.log(d["move_max"])


def fires(d: dict, z: np.ndarray) -> np.ndarray:
    """Where the agent's STOP fires with ``z`` as its switch logit."""
    return margin(d, z) > 0


def shift_to_rate(d: dict, z: np.ndarray, rate: float) -> float:
    """The shift that makes ``z`` fire on a share ``rate`` of ``d``'s frames away from the goal view."""
    return -float(np.quantile(margin(d, z)[~d["view"]], 1.0 - rate))


def outcomes(d: dict, fire: np.ndarray) -> list[str]:
    """Per run of ``d``: "success", "wrong" or "never" when it STOPs at ``fire``'s first frame (the walks are
    STOP-masked, so only the rule STOPs them)."""
    sd = float(d["success_distance"])
    return [switch_readouts.stop_rules.outcome(d["distance"][m], False, fire[m], sd)
            for m in (d["run"] == r for r in np.unique(d["run"]))]


def rules(train: dict) -> dict[str, callable]:
    """Rule label -> (recording -> combined logit); the shifts are set on ``train``."""
    own_rate = float(fires(train, train["z_agent"])[~train["view"]].mean())
    mean = lambda d: (d["z_agent"] + d["z_second"]) / 2  # noqa: E731
    low = lambda d: np.minimum(d["z_agent"], d["z_second"])  # noqa: E731
    shift_mean, shift_low = shift_to_rate(train, mean(train), own_rate), shift_to_rate(train, low(train), own_rate)
    return {"its own switch": lambda d: d["z_agent"],
            "the second agent's switch alone": lambda d: d["z_second"],
            "mean of the two logits": mean,
            f"mean, shifted to its own rate ({shift_mean:+.2f})": lambda d: mean(d) + shift_mean,
            f"minimum, shifted to its own rate ({shift_low:+.2f})": lambda d: low(d) + shift_low,
            "its own or the second's": lambda d: np.maximum(d["z_agent"], d["z_second"])}


def table(train: dict, vals: list[dict], names: list[str]) -> str:
    lines = ["| STOP rule | ROC-AUC, goal view | goal-view frames it fires on | frames away from it it fires on | "
             "SR | SR − its own [95% CI] | wrong STOPs | never STOPs | " + " | ".join(f"SR {n}" for n in names) + " |",
             "|---|---|---|---|---|---|---|---|" + "---|" * len(names)]
    base = None
    for label, combined in rules(train).items():
        zs = [combined(v) for v in vals]
        fire = [fires(v, z) for v, z in zip(vals, zs)]
        y, z, f = (np.concatenate(x) for x in ([v["view"] for v in vals], zs, fire))
        per = [outcomes(v, fi) for v, fi in zip(vals, fire)]
        runs = [o for p in per for o in p]
        ok = np.asarray([o == "success" for o in runs], float)
        if base is None:
            base, diff = ok, "—"
        else:
            lo, hi = bootstrap_interval(ok - base)
            diff = f"{(ok - base).mean():+.3f} [{lo:+.3f}, {hi:+.3f}]"
        by = {n: np.mean([o == "success" for v, p in zip(vals, per) if v["name"] == n for o in p]) for n in names}
        lines.append(f"| {label} | {roc_auc(z[y], z[~y]):.3f} | {f[y].mean():.3f} | {int(f[~y].sum())} of {int((~y).sum()):,} | "
                     f"{ok.mean():.3f} | {diff} | {runs.count('wrong') / len(runs):.3f} | "
                     f"{runs.count('never') / len(runs):.3f} | " + " | ".join(f"{by[n]:.3f}" for n in names) + " |")
    return "\n".join(lines)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--agent", required=True, help="the shipped agent, whose walks and STOP these are")
    p.add_argument("--second", required=True, help="the agent whose switch is read beside it")
    p.add_argument("--train-episodes", type=int, default=100)
    p.add_argument("--train-steps", type=int, default=300)
    p.add_argument("--seed", type=int, default=7, help="the training walks' env and move seed")
    p.add_argument("--val-seed", type=int, action="append", help="the val runs' seeds, as rfsg eval --seed (default 101)")
    p.add_argument("--difficulty", action="append", help="val difficulties (default: easy, medium)")
    p.add_argument("--only", choices=("train", "val"), help="record these walks and stop (to record in parallel)")
    p.add_argument("--cache", help="folder of the recordings (default: runs/switch_ensemble/<agent>+<second>)")
    p.add_argument("--docs")
    p.add_argument("--snippet", default="ensemble")
    args = p.parse_args(argv)
    cache = Path(args.cache or f"runs/switch_ensemble/{Path(args.agent).stem}+{Path(args.second).stem}")
    diffs, seeds = args.difficulty or ["easy", "medium"], args.val_seed or [101]
    train = None if args.only == "val" else record(
        args.agent, args.second, "train", cache / f"train_{args.train_episodes}x{args.train_steps}_s{args.seed}.npz",
        seed=args.seed, episodes=args.train_episodes, steps=args.train_steps)
    vals = [] if args.only == "train" else [
        {**record(args.agent, args.second, "val", cache / f"val_{d}_s{s}.npz", seed=s, difficulty=d), "name": d}
        for s in seeds for d in diffs]
    if args.only:
        return 0
    z1, z2, y = (np.concatenate([v[k] for v in vals]) for k in ("z_agent", "z_second", "view"))
    text = (f"{args.agent}'s val {' + '.join(diffs)} runs (seed{'s' if len(seeds) > 1 else ''} {', '.join(map(str, seeds))}; "
            f"{sum(len(np.unique(v['run'])) for v in vals)} runs, {sum(len(v['run']) for v in vals):,} frames, STOP "
            f"masked and replayed) with {args.second}'s switch read on the same frames; shifts set on "
            f"{len(train['run']):,} frames of {args.train_episodes} training-split walks (seed {args.seed}); "
            f"the two logits correlate r = {np.corrcoef(z1, z2)[0, 1]:.2f} over the val frames, "
            f"{np.corrcoef(z1[y], z2[y])[0, 1]:.2f} at the goal views; written by benchmarks/switch_ensemble.py\n\n"
            + table(train, vals, diffs) + "\n")
    print(text)
    if args.docs:
        write_block(args.docs, f"<!-- switch_ensemble:{args.snippet} -->\n", "<!-- /switch_ensemble -->", text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
