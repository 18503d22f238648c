"""A trained agent as the imitation term's teacher (``il.teacher``): kickstarting (Schmitt et al. 2018).

The shortest-path expert's turns point at goals the student has never seen, so its labels cannot be
inferred from the frames (issue 22). A trained agent's action distribution, computed on the same
frames, can: ``il.teacher`` names a checkpoint whose policy runs frozen beside the student in every
rollout, on the student's own observations and executed actions with its own recurrent state, and
the imitation term becomes KL(pi_teacher || pi_student) over the whole action distribution, STOP
included. It is how the RFSG agent inherits what PPO taught the FiLM agent, whose fusion tensors it
cannot load (docs/training.md, "Kickstarting from a trained agent").
"""

from __future__ import annotations

import torch
import torch.nn.functional as F

from rfsg.errors import ConfigError


def distillation_loss(logits: torch.Tensor, teacher_log_probs: torch.Tensor) -> torch.Tensor:
    """mean_t KL(pi_teacher(. | t) || pi_student(. | t)) over (T, N, A) logits and teacher log-probabilities."""
    student = F.log_softmax(logits.float(), dim=-1)
    teacher = teacher_log_probs.float()
    return (teacher.exp() * (teacher - student)).sum(-1).mean()


class Teacher:
    """The frozen policy of a checkpoint, stepped in lockstep with the rollout (inference fast path)."""

    def __init__(self, path: str, cfg, device):
        from rfsg.models.fast import FastPolicy
        from rfsg.rl.checkpoint import load_policy

        policy, teacher_cfg = load_policy(path, device)
        for name, own, theirs in (("env.resolution", cfg.env.resolution, teacher_cfg.env.resolution),
                                  ("env.num_actions", cfg.env.num_actions, teacher_cfg.env.num_actions)):
            if own != theirs:
                raise ConfigError(f"il.teacher {path} was trained with {name}={theirs}, this run has {own}: "
                                  f"the teacher must see the same frames and choose among the same actions")
        self.fast, self.device = FastPolicy(policy), device  # frozen: no optimiser holds its weights
        self.state = None

    def reset(self, num_envs: int) -> None:
        self.state = self.fast.initial_state(num_envs, self.device)

    @torch.no_grad()
    def log_probs(self, obs, prev_actions, masks) -> torch.Tensor:
        """(N, A) log-probabilities of the teacher at this step; advances its recurrent state."""
        logits, _, self.state = self.fast.forward_step(obs, self.state, prev_actions, masks)
        return F.log_softmax(logits.float(), dim=-1)
