"""Where a student's action distribution differs from its ``il.teacher``'s, on the student's own rollouts.

    python benchmarks/teacher_gap.py --config configs/ppo/rfsg_kickstart_film.yaml --student LABEL=CKPT \
        [--student ...] [--rollouts 3] [--docs docs/results.md --snippet NAME]

Each student (CKPT, loaded whole) rolls out in the config's training envs as it is trained (greedy STOP and
sampled moves with ``ppo.sample_moves``), with the config's teacher stepped beside it (rfsg.rl.teacher).
Over the stored steps it prints the KL(teacher || student) per step and its two parts: the STOP decision's
binary KL and the moves' KL weighted by the teacher's P(not STOP) (they add up to the whole), how often the
two pick the same most likely move, and each one's move entropy: one row per student, written between
``<!-- teacher_gap:NAME -->`` and ``<!-- /teacher_gap -->`` with ``--docs``.
"""

from __future__ import annotations

import argparse
import json

import torch
import torch.nn.functional as F

from rfsg.bench.docs import labelled, write_block

END = "<!-- /teacher_gap -->"
HEADER = ("| student | steps | KL(teacher ‖ student) per step | STOP part | moves part | same most likely move | "
          "move entropy: student / teacher |\n|---|---|---|---|---|---|---|")


def split_kl(student: torch.Tensor, teacher: torch.Tensor) -> dict[str, float]:
    """(S, A) log-probabilities, action 0 = STOP -> the KL per step and its STOP and move parts (means over S).

    KL(p || q) = KL_bin(p_0 || q_0) + (1 - p_0) KL(p_moves || q_moves), with p_moves the distribution over the
    moves renormalised without STOP: the chain rule of the KL for the two-stage choice (stop?, then which move)."""
    p0, q0 = teacher[:, 0].exp(), student[:, 0].exp()
    stop = p0 * (teacher[:, 0] - student[:, 0]) + (1 - p0) * (torch.log1p(-p0) - torch.log1p(-q0))
    pm, qm = F.log_softmax(teacher[:, 1:], -1), F.log_softmax(student[:, 1:], -1)
    moves = (pm.exp() * (pm - qm)).sum(-1)
    kl = (teacher.exp() * (teacher - student)).sum(-1)
    return {"steps": int(len(kl)), "kl": float(kl.mean()), "stop_kl": float(stop.mean()),
            "moves_kl": float(((1 - p0) * moves).mean()),
            "same_move": float((pm.argmax(-1) == qm.argmax(-1)).float().mean()),
            "student_move_entropy": float(-(qm.exp() * qm).sum(-1).mean()),
            "teacher_move_entropy": float(-(pm.exp() * pm).sum(-1).mean())}


def gap(config: str, checkpoint: str, rollouts: int, run_dir: str) -> dict[str, float]:
    """``split_kl`` over ``rollouts`` rollouts of the student ``checkpoint`` in ``config``'s training envs."""
    from rfsg.config import ConfigError, load_config
    from rfsg.rl.trainer import Trainer

    cfg = load_config(config, [f"train.init_from={checkpoint}", "train.init_keep_actions=true",
                               "train.init_reset_critic=false", f"train.run_dir={run_dir}", "train.progress=false"])
    if not cfg.il.teacher:
        raise ConfigError(f"{config} names no il.teacher: nothing to compare the student with")
    trainer = Trainer(cfg)
    student, teacher = [], []
    try:
        for _ in range(rollouts):
            trainer.collect_rollout()
            batch = next(trainer.storage.minibatches(1))
            with torch.no_grad():
                out = trainer.policy.evaluate_sequence(batch["obs"], batch["states"], batch["prev_actions"], batch["masks"])
            student.append(F.log_softmax(out["logits"].float(), -1).flatten(0, 1))
            teacher.append(batch["labels"]["teacher_log_probs"].flatten(0, 1))
            trainer.storage.after_update()
    finally:
        trainer.close()
    return split_kl(torch.cat(student), torch.cat(teacher))


def row(label: str, r: dict) -> str:
    return (f"| {label} | {r['steps']} | {r['kl']:.3f} | {r['stop_kl']:.3f} | {r['moves_kl']:.3f} | {r['same_move']:.2f} | "
            f"{r['student_move_entropy']:.2f} / {r['teacher_move_entropy']:.2f} |")


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--config", required=True, help="a training config with il.teacher")
    p.add_argument("--student", action="append", required=True, help="LABEL=CKPT (repeatable)")
    p.add_argument("--rollouts", type=int, default=3)
    p.add_argument("--run-dir", default="outputs/teacher_gap")
    p.add_argument("--docs", help="markdown page with a <!-- teacher_gap:NAME --> block")
    p.add_argument("--snippet", default="teacher_gap")
    args = p.parse_args(argv)
    rows = []
    for label, ckpt in (labelled(s, "CKPT") for s in args.student):
        r = gap(args.config, ckpt, args.rollouts, args.run_dir)
        print(json.dumps({"student": label, **r}), flush=True)
        rows.append(row(label, r))
    text = (f"{args.rollouts} rollouts in the training envs of `{args.config}`, teacher "
            f"its il.teacher (written by benchmarks/teacher_gap.py)\n\n" + "\n".join([HEADER] + rows))
    print(text)
    if args.docs:
        write_block(args.docs, f"<!-- teacher_gap:{args.snippet} -->\n", END, text + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
