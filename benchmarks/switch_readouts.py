"""What else a frozen agent's STOP switch could read: readouts of its GRU state and of its fused maps, fitted
on its own training-split walks and scored on its own val runs. Is the embedding the switch reads the limit,
or what the switch does with it?

A switch head (``model.stop_switch``) reads the 128-wide fused embedding of one frame. Three things it does
not read are there in the trained agent, at no cost: the GRU's output (the walk so far, the scene graph's
memory included), the fused maps before the compression conv (``u``, 288 x 2 x 2 at 64 px: the backbone's
last stage and F_env), and both. Each is read out here, frozen, by a linear head and by an MLP (one hidden
layer of 128, dropout), for two labels: the switch's own (``stop_success`` of ``env.supervision``: within
``env.stop_label_distance`` and ``env.stop_label_angle`` of the goal view) and "within the success distance"
at any heading (the success bit, which the GRU may know from where it has been).

- **Fit** on ``--train-episodes`` walks of the training split (the agent's own sampled episodes and near
  starts), at most ``--train-steps`` steps each, its moves drawn from its policy with STOP masked: the
  walks go on past the goal, so the frames at and around it are many.
- **Score** on the agent's val runs exactly as ``rfsg eval --sample-moves --seed S`` plays them (greedy STOP
  at its threshold, moves drawn from the seeded generator): ROC-AUC over all their frames; the readout's
  true-positive rate at the switch's own false-positive rate on these frames (discrimination at an equal rate
  of wrong STOPs per frame); and SR when the agent STOPs where it did *or* where the readout passes that
  same operating point. The moves are drawn at every step whatever the STOP, so that "or" replays exactly
  (benchmarks/stop_rules.py).

usage: python benchmarks/switch_readouts.py --checkpoint C.pt [--train-episodes 150] [--train-steps 300]
           [--seed 7] [--val-seed 101] [--difficulty easy --difficulty medium] [--cache DIR]
           [--docs PAGE --snippet NAME]
"""

from __future__ import annotations

import argparse
import dataclasses
import importlib.util
import math
import time
from pathlib import Path

import numpy as np
import torch

from rfsg.bench.docs import write_block
from rfsg.detect.encoder_eval import roc_auc
from rfsg.envs.episodes import episode_set_path, load_episodes, shipped_set_name
from rfsg.envs.task import STOP
from rfsg.envs.vector import _make_env
from rfsg.eval.diagnose import PolicyAgent, sampled_move
from rfsg.models.supervision import STOP_SUCCESS
from rfsg.rl.checkpoint import load_policy

_spec = importlib.util.spec_from_file_location("stop_rules", Path(__file__).with_name("stop_rules.py"))
stop_rules = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(stop_rules)

INPUTS = {"embedding (refit)": "embedding", "GRU state": "core", "embedding + GRU state": "embedding,core",
          "fused maps u": "fused", "fused maps u + GRU state": "fused,core"}
"""Row label -> the recorded features it reads."""
LABELS = ("view", "within success distance")


class Recorder:
    """The agent at batch 1 (its fast path), recording per step what the switch reads, the GRU's output and
    the fused maps, through forward hooks on the frozen policy."""

    def __init__(self, policy):
        self.policy, self.agent, self._cap = policy, PolicyAgent(policy), {}
        enc = policy.encoder
        enc.compression.register_forward_hook(lambda m, i, o: self._cap.__setitem__("fused", i[0]))
        enc.visual_fc.register_forward_hook(lambda m, i, o: self._cap.__setitem__("embedding", o))
        policy.core.rnn.register_forward_hook(self._core_hook)
        self.rows: dict[str, list] = {k: [] for k in ("embedding", "core", "fused", "switch", "view",
                                                     "distance", "run")}

    def _core_hook(self, module, inputs, output):
        self._cap["core"] = output[0][0]  # the GRU's (1, B, H) output at the step

    def reset(self):
        self.agent.reset()

    def probs(self, obs, info, sim, run: int) -> np.ndarray:
        p = self.agent.probs(obs, sim)
        with torch.inference_mode():
            switch = self.policy.supervision(self._cap["embedding"])[0, STOP_SUCCESS]
        for k in ("embedding", "core", "fused"):
            self.rows[k].append(self._cap[k][0].flatten().float().numpy().astype(np.float16))
        self.rows["switch"].append(float(switch))
        self.rows["view"].append(bool(info["goal_relative"][STOP_SUCCESS] > 0.5))
        self.rows["distance"].append(sim.geodesic_distance())
        self.rows["run"].append(run)
        return p

    def arrays(self, **extra) -> dict[str, np.ndarray]:
        return {**{k: np.asarray(v) for k, v in self.rows.items()}, **extra}


def _play(rec: Recorder, env, n: int, generator, episodes=None, mask_stop: bool = False) -> list[bool]:
    """``n`` runs (of ``episodes`` in order, else the env's own sampled ones); -> whether each STOPped."""
    sim = env.unwrapped
    stopped = []
    for i in range(n):
        obs, info = env.reset(options=None if episodes is None else {"episode": episodes[i]})
        rec.reset()
        while True:
            p = rec.probs(obs, info, sim, i)
            if mask_stop:
                p = p.copy()
                p[STOP] = 0.0
            action = sampled_move(p, generator)
            obs, _, terminated, truncated, info = env.step(action)
            rec.agent.taken(action)
            if terminated or truncated:
                stopped.append(bool(terminated))
                break
    return stopped


def walk_env(cfg, kind: str, seed: int, steps: int = 0, difficulty: str = ""):
    """The env of ``kind`` "train" (the training split's sampled episodes, at most ``steps`` each) or "val" (the
    val episodes of ``difficulty`` in order, to the eval's step limit), with the privileged supervision and
    seeded as rfsg eval --seed seeds it; -> (env, its config, the episodes or None)."""
    if kind == "train":
        env_cfg, eps = dataclasses.replace(cfg.env, split="train", supervision=True, max_steps=steps), None
    else:
        eps = load_episodes(episode_set_path(shipped_set_name(cfg.env.version, "val", difficulty)))
        env_cfg = dataclasses.replace(cfg.env, split="val", supervision=True, max_steps=cfg.eval.max_steps)
    env = _make_env(env_cfg, eps, seed, cfg.detector)
    env.reset(seed=seed)
    return env, env_cfg, eps


def record(checkpoint: str, kind: str, out: Path, *, seed: int, episodes: int = 0, steps: int = 0,
           difficulty: str = "") -> dict[str, np.ndarray]:
    """``kind`` "train": walks with STOP masked; "val": the val runs of ``difficulty`` as rfsg eval plays them.
    Cached in ``out`` (a .npz), which a later call reads instead."""
    if out.is_file():
        return dict(np.load(out))
    torch.set_num_threads(1)
    policy, cfg = load_policy(checkpoint, "cpu")
    rec = Recorder(policy)
    generator = torch.Generator().manual_seed(seed)
    t0 = time.time()
    env, env_cfg, eps = walk_env(cfg, kind, seed, steps, difficulty)
    stopped = (_play(rec, env, episodes, generator, mask_stop=True) if eps is None else
               _play(rec, env, len(eps), generator, episodes=eps))
    env.close()
    arrays = rec.arrays(stopped=np.asarray(stopped), success_distance=np.float64(env_cfg.success_distance))
    out.parent.mkdir(parents=True, exist_ok=True)
    np.savez_compressed(out, **arrays)
    print(f"{out}: {len(arrays['run'])} frames in {time.time() - t0:.0f} s", flush=True)
    return arrays


def features(d: dict, what: str) -> np.ndarray:
    return np.concatenate([d[k].astype(np.float32).reshape(len(d["switch"]), -1) for k in what.split(",")], axis=1)


def label(d: dict, which: str) -> np.ndarray:
    return d["view"] if which == "view" else d["distance"] < float(d["success_distance"])  # as is_success


def fit(x: np.ndarray, y: np.ndarray, hidden: int, seed: int = 0, epochs: int = 20):
    """A logistic (``hidden`` 0) or one-hidden-layer head on standardised ``x``, by Adam on the BCE; -> scorer."""
    torch.manual_seed(seed)
    x, y = torch.as_tensor(x), torch.as_tensor(y, dtype=torch.float32)
    mu, sd = x.mean(0), x.std(0) + 1e-3
    head = (torch.nn.Linear(x.shape[1], 1) if hidden == 0 else
            torch.nn.Sequential(torch.nn.Dropout(0.2), torch.nn.Linear(x.shape[1], hidden), torch.nn.ReLU(),
                                torch.nn.Dropout(0.2), torch.nn.Linear(hidden, 1)))
    opt = torch.optim.AdamW(head.parameters(), 1e-3, weight_decay=1e-3)
    for _ in range(epochs):
        head.train()
        for b in torch.randperm(len(y)).split(256):
            loss = torch.nn.functional.binary_cross_entropy_with_logits(head((x[b] - mu) / sd).squeeze(-1), y[b])
            opt.zero_grad()
            loss.backward()
            opt.step()
    head.eval()

    def score(z: np.ndarray) -> np.ndarray:
        with torch.no_grad():
            return head((torch.as_tensor(z) - mu) / sd).squeeze(-1).numpy()
    return score


def operating_point(negatives: np.ndarray, rate: float) -> float:
    """The score above which a share ``rate`` of ``negatives`` lies."""
    return float(np.quantile(negatives, 1.0 - rate)) if rate > 0 else float(negatives.max())


def replay_sr(vals: list[dict], fires: list[np.ndarray] | None) -> float:
    """SR over the runs of ``vals`` (val recordings) when each STOPs where the agent did or where its frames'
    ``fires`` (one bool array per recording, None: the agent's own STOP) first holds."""
    out = []
    for i, v in enumerate(vals):
        for r in np.unique(v["run"]):
            m = v["run"] == r
            out.append(stop_rules.outcome(v["distance"][m], bool(v["stopped"][r]), None if fires is None else fires[i][m],
                                          float(v["success_distance"])) == "success")
    return float(np.mean(out))


def table(train: dict, vals: list[dict], threshold: float) -> str:
    val = {k: np.concatenate([v[k] for v in vals]) for k in ("switch", "view", "distance")}
    val["success_distance"] = vals[0]["success_distance"]
    z0 = math.log(threshold / (1.0 - threshold))
    own = replay_sr(vals, None)
    lines = [f"| readout | label | head | val ROC-AUC | TP at the switch's FP rate | SR, own STOP or the readout |",
             "|---|---|---|---|---|---|"]
    for which in LABELS:
        y = label(val, which)
        fp = int((val["switch"][~y] > z0).sum())
        neg_rate = fp / int((~y).sum())
        tp = float((val["switch"][y] > z0).mean())
        lines.append(f"| the agent's switch | {which} | as trained | {roc_auc(val['switch'][y], val['switch'][~y]):.3f} | "
                     f"{tp:.3f} (FP: {fp} of {int((~y).sum()):,} frames) | {own:.3f} (own STOP alone) |")
        for name, what in INPUTS.items():
            for hidden in (0, 128):
                score = fit(features(train, what), label(train, which), hidden)
                parts = [score(features(v, what)) for v in vals]
                s = np.concatenate(parts)
                cut = operating_point(s[~y], neg_rate)
                sr = replay_sr(vals, [part > cut for part in parts])
                lines.append(f"| {name} | {which} | {'linear' if hidden == 0 else 'MLP 128'} | "
                             f"{roc_auc(s[y], s[~y]):.3f} | {(s[y] > cut).mean():.3f} | {sr:.3f} |")
    return "\n".join(lines)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--checkpoint", required=True)
    p.add_argument("--train-episodes", type=int, default=150)
    p.add_argument("--train-steps", type=int, default=300)
    p.add_argument("--seed", type=int, default=7, help="the training walks' env and move seed")
    p.add_argument("--val-seed", type=int, default=101, help="the val runs' seed, as rfsg eval --seed")
    p.add_argument("--difficulty", action="append", help="val difficulties (default: easy, medium)")
    p.add_argument("--cache", help="folder of the recorded frames (default: runs/switch_readouts/<checkpoint stem>)")
    p.add_argument("--docs")
    p.add_argument("--snippet", default="readouts")
    args = p.parse_args(argv)
    cache = Path(args.cache or f"runs/switch_readouts/{Path(args.checkpoint).stem}")
    diffs = args.difficulty or ["easy", "medium"]
    train = record(args.checkpoint, "train", cache / f"train_{args.train_episodes}x{args.train_steps}_s{args.seed}.npz",
                   seed=args.seed, episodes=args.train_episodes, steps=args.train_steps)
    vals = [record(args.checkpoint, "val", cache / f"val_{d}_s{args.val_seed}.npz", seed=args.val_seed, difficulty=d)
            for d in diffs]
    threshold = load_policy(args.checkpoint, "cpu")[1].model.stop_threshold
    text = (f"{args.checkpoint}, frozen: readouts fitted on {len(train['run']):,} frames of {args.train_episodes} "
            f"training-split walks (STOP masked, seed {args.seed}), scored on the {sum(len(np.unique(v['run'])) for v in vals)} "
            f"val {' + '.join(diffs)} runs (seed {args.val_seed}, {sum(len(v['run']) for v in vals):,} frames; "
            f"written by benchmarks/switch_readouts.py)\n\n" + table(train, vals, threshold) + "\n")
    print(text)
    if args.docs:
        write_block(args.docs, f"<!-- switch_readouts:{args.snippet} -->\n", "<!-- /switch_readouts -->", text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
