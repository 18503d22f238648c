"""Agents' STOP switches (``model.stop_switch``) on the same frames: is one agent's switch worse, or only
where its walk takes it?

The frames are those of one agent's own *val* episodes (``--frames-of``; greedy STOP at its threshold,
sampled moves, as evaluated; ``rfsg.rl.rollout_pairs``), each scored under its episode's goal as an
episode's first step. Frames without the detections the scene graph reads are given none: the graph then
holds the frame and the goal alone (F_env is about 2% of F_backbone in the shipped RFSG agent,
``benchmarks/graph_effect.py``). The label is the view-visible STOP: within ``env.stop_label_radius`` and
``env.stop_label_angle`` of the goal pose (``rfsg.envs.supervision``). For each switch: ROC-AUC, the share
of label-positive frames where it fires (TP) and of negative ones (FP) at its threshold, and its TP at the
first switch's FP rate, which compares discrimination at an equal rate of wrong STOPs per frame.

``--refit-on CACHE`` adds, for each agent, its switch head refitted (from its weights, the rest frozen) to
the STOP label on the frames of a cache of training-episode frames (``pretrain.rollout_policy``'s
``rollouts_*.npz``): if the refitted head does no better at the reference's FP rate, the embedding it reads,
not the head, is what limits the switch.

usage: python benchmarks/switch_frames.py --frames-of C.pt --agent LABEL=A.pt --agent LABEL=B.pt ...
           [--frames 8000] [--envs 4] [--seed 0] [--near 2.5] [--refit-on CACHE.npz] [--docs PAGE --snippet NAME]
"""

from __future__ import annotations

import argparse
import copy
import math
import sys

import numpy as np
import torch

from rfsg.bench.docs import labelled, write_block
from rfsg.detect.encoder_eval import roc_auc
from rfsg.models.supervision import STOP_SUCCESS
from rfsg.rl.checkpoint import load_policy
from rfsg.rl.fusion_fit import fused_maps
from rfsg.rl.rollout_pairs import record_checkpoint_pairs
from rfsg.rl.view_pairs import ViewPairs


def frame_labels(pairs: ViewPairs, radius: float, angle_deg: float, near: float = math.inf):
    """(rows, goal of each row, view-visible STOP bit, geodesic distance) of the recorded frames closer than
    ``near`` (m) to their goal; one goal per episode."""
    rows, goals, labels, dist = [], [], [], []
    for g in range(len(pairs.goals)):
        s = pairs.goal_scene[g]
        r = np.arange(pairs.obs_start[s], pairs.obs_start[s + 1])
        rows.append(r)
        goals.append(np.full(len(r), g))
        labels.append(pairs.labels(g, r, radius, math.radians(angle_deg))[:, STOP_SUCCESS] > 0.5)
        dist.append(pairs.distances(g))
    rows, goals, labels, dist = (np.concatenate(a) for a in (rows, goals, labels, dist))
    keep = dist < near
    return rows[keep], goals[keep], labels[keep], dist[keep]


@torch.no_grad()
def embeddings(policy, pairs: ViewPairs, rows: np.ndarray, goals: np.ndarray, batch: int = 256) -> torch.Tensor:
    """The visual embedding (what the switch head reads) of each frame under its goal, as an episode's first step."""
    out = []
    for i in range(0, len(rows), batch):
        r, g = rows[i:i + batch], goals[i:i + batch]
        distinct, goal_index = np.unique(g, return_inverse=True)
        obs = {"rgb": torch.from_numpy(pairs.obs[r]), "imagegoal": torch.from_numpy(pairs.goals[distinct])}
        if policy.encoder.scene_graph is not None:
            obs.update(detections=torch.zeros(len(r), 1, 6), num_detections=torch.zeros(len(r), 1))
        out.append(fused_maps(policy, obs, torch.from_numpy(goal_index))[1].float())
    return torch.cat(out)


@torch.no_grad()
def margins_of(policy, head, visual: torch.Tensor) -> np.ndarray:
    """The switch logit of ``head`` minus logit(``policy.stop_threshold``): > 0 where the switch fires."""
    offset = math.log(policy.stop_threshold / (1 - policy.stop_threshold))
    return head(visual)[:, STOP_SUCCESS].float().numpy() - offset


def refit_head(head, visual: torch.Tensor, label: np.ndarray, steps: int = 4000, seed: int = 0):
    """A copy of ``head`` trained on its STOP output alone (BCE on the STOP bit, Adam 1e-3, 512 frames a step)."""
    head = copy.deepcopy(head).float().train().requires_grad_(True)
    optimizer = torch.optim.Adam(head.parameters(), 1e-3)
    target, rng = torch.as_tensor(label, dtype=torch.float32), np.random.default_rng(seed)
    for _ in range(steps):
        b = torch.from_numpy(rng.choice(len(visual), 512))
        loss = torch.nn.functional.binary_cross_entropy_with_logits(head(visual[b])[:, STOP_SUCCESS], target[b])
        optimizer.zero_grad()
        loss.backward()
        optimizer.step()
    return head.eval()


def rates(margin: np.ndarray, label: np.ndarray) -> tuple[float, float]:
    """(TP, FP): the share of positive and of negative frames where the switch fires."""
    fires = margin > 0
    return float(fires[label].mean()), float(fires[~label].mean())


def tp_at_fp(margin: np.ndarray, label: np.ndarray, fp: float) -> float:
    """The TP of the switch with its threshold moved to fire on ``round(fp * negatives)`` negatives: the cut is
    the next negative down, so that at its own FP rate a switch scores at least its own TP."""
    negatives = np.sort(margin[~label])[::-1]
    k = min(int(round(fp * len(negatives))), len(negatives) - 1)
    return float((margin[label] > negatives[k]).mean())


def figures_of(margin: np.ndarray, label: np.ndarray, reference_fp: float | None) -> dict:
    """ROC-AUC, TP and FP at the threshold, and TP at ``reference_fp`` (None: at its own FP)."""
    tp, fp = rates(margin, label)
    return {"auc": roc_auc(margin[label], margin[~label]), "tp": tp, "fp": fp,
            "tp_at_reference_fp": tp_at_fp(margin, label, fp if reference_fp is None else reference_fp)}


def table(rows: list[tuple[str, dict]], frames: int, positives: int, episodes: int, source: str) -> str:
    lines = [f"Switches on {frames:,} frames ({positives} at the goal's view) of {episodes} val episodes of {source}, "
             f"each under its episode's goal (written by benchmarks/switch_frames.py)", "",
             f"| switch | ROC-AUC | TP at its threshold | FP at its threshold | TP at {rows[0][0]}'s FP rate |",
             "|---|---|---|---|---|"]
    for label, f in rows:
        lines.append(f"| {label} | {f['auc']:.3f} | {f['tp']:.3f} | {f['fp']:.4f} | {f['tp_at_reference_fp']:.3f} |")
    return "\n".join(lines) + "\n"


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--frames-of", required=True, help="the checkpoint whose val episodes give the frames")
    p.add_argument("--agent", action="append", required=True,
                   help="LABEL=CHECKPOINT (repeatable); the first is the reference of the last column")
    p.add_argument("--frames", type=int, default=8000)
    p.add_argument("--envs", type=int, default=4)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--near", type=float, default=math.inf,
                   help="score only frames within this geodesic distance (m) of the goal, where STOP is decided")
    p.add_argument("--refit-on", help="a rollouts_*.npz cache of training-episode frames to refit each head on")
    p.add_argument("--docs")
    p.add_argument("--snippet")
    args = p.parse_args(argv)
    torch.set_num_threads(1)
    pairs, _, cfg = record_checkpoint_pairs(args.frames_of, "val", args.frames, args.envs, args.seed)
    env = cfg.env
    rows, goals, label, _ = frame_labels(pairs, env.stop_label_radius, env.stop_label_angle, args.near)
    if label.all() or not label.any():
        raise SystemExit(f"{len(rows)} frames, {int(label.sum())} at the goal's view: record more (--frames)")
    if args.refit_on:
        train = ViewPairs.load(args.refit_on)
        t_rows, t_goals, t_label, t_dist = frame_labels(train, env.stop_label_radius, env.stop_label_angle)
        # the frames within 2.5 m, where STOP is decided, and a tenth of the others
        t_keep = (t_dist < 2.5) | (np.random.default_rng(args.seed).random(len(t_dist)) < 0.1)
        t_rows, t_goals, t_label = t_rows[t_keep], t_goals[t_keep], t_label[t_keep]
    figures = []
    for spec in args.agent:
        name, path = labelled(spec, "CHECKPOINT")
        policy = load_policy(path, "cpu")[0]
        visual = embeddings(policy, pairs, rows, goals)
        heads = [(name, policy.supervision)]
        if args.refit_on:
            refitted = refit_head(policy.supervision, embeddings(policy, train, t_rows, t_goals), t_label)
            heads.append((f"{name}, head refitted", refitted))
        for label_, head in heads:
            margin = margins_of(policy, head, visual)
            figures.append((label_, figures_of(margin, label, figures[0][1]["fp"] if figures else None)))
    text = table(figures, len(rows), int(label.sum()), len(pairs.goals), args.frames_of)
    print(text)
    if args.docs:
        write_block(args.docs, f"<!-- switch_frames:{args.snippet} -->\n", "<!-- /switch_frames -->", text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
