"""Imitation of the shortest-path expert: DAgger (Ross et al. 2011) inside the PPO trainer.

Every stored step carries the expert's action for its observation (``env.supervision``). The
executed action is the expert's with probability beta and the policy's own sample otherwise, so the
learner sees the states its own mistakes lead to, labelled with how to recover. beta decays linearly
from ``il.beta_start`` to ``il.beta_end`` over ``il.beta_frames`` frames (beta = 1 throughout is
plain behaviour cloning with noise-free demonstrations).

The loss per minibatch of whole recurrent sequences is::

    L = sum_t w_t CE_ls(pi(. | o_<=t), a*_t) / sum_t w_t  +  c_v L_value  +  aux losses

with label smoothing ``ls`` (``il.label_smoothing``) and inflection weighting (Wijmans et al.
2019): ``w_t = il.inflection_weight`` where the expert's action differs from its previous one in the
same episode (or the episode starts), else 1, so long runs of FORWARD do not drown the turns. The
step at t = 0 of a rollout that continues an episode has no stored previous label and counts as no
inflection. With ``il.near_goal_weight`` the steps within ``il.near_goal_distance`` of the goal
(geodesic, ``goal_relative``'s distance) weigh that much more again: there the expert turns to the goal
view and STOPs, a few steps of each episode that the long walks otherwise outweigh. ``il.near_goal_moves_coef``
adds, on those steps where the expert moves, the cross-entropy of the moves alone (the distribution given no
STOP, ``near_goal_moves_loss``): it teaches the turn toward the goal view and leaves the STOP switch to its
own label. ``L_value`` fits the critic to the rollout's GAE returns under the executed (mixed)
policy, so that a PPO fine-tune starts from a critic that knows the task.
"""

from __future__ import annotations

import torch
import torch.nn.functional as F

from rfsg.errors import ConfigError
from rfsg.rl.config import ILConfig
from rfsg.rl.ppo import PPO, Learner
from rfsg.rl.teacher import distillation_loss


def beta(cfg: ILConfig, frames: int) -> float:
    """The expert-execution probability after ``frames`` frames."""
    if cfg.beta_frames == 0 or frames >= cfg.beta_frames:
        return cfg.beta_end
    return cfg.beta_start + (cfg.beta_end - cfg.beta_start) * frames / cfg.beta_frames


def inflection_weights(expert: torch.Tensor, masks: torch.Tensor, weight: float) -> torch.Tensor:
    """(T, N, 1) weights: ``weight`` where the expert's action changed since the previous step of the
    same episode or the episode starts (``masks == 0``), else 1."""
    changed = torch.zeros_like(expert, dtype=torch.bool)
    changed[1:] = expert[1:] != expert[:-1]
    changed |= masks < 0.5
    return torch.where(changed, torch.full_like(masks, weight), torch.ones_like(masks))


def near_goal_weights(labels: dict, cfg: ILConfig) -> torch.Tensor | float:
    """(T, N, 1) weights: ``il.near_goal_weight`` where the goal is nearer than ``il.near_goal_distance``,
    else 1 (the float 1.0 when the weight is 1, so runs without it read no ``goal_relative``)."""
    if cfg.near_goal_weight == 1.0:
        return 1.0
    distance = labels["goal_relative"][..., :1]
    return torch.where(distance < cfg.near_goal_distance, torch.full_like(distance, cfg.near_goal_weight),
                       torch.ones_like(distance))


def imitation_loss(logits: torch.Tensor, expert: torch.Tensor, masks: torch.Tensor, cfg: ILConfig,
                   near: torch.Tensor | float = 1.0) -> torch.Tensor:
    """sum_t w_t CE_ls(pi(. | o_<=t), a*_t) / sum_t w_t over (T, N) steps: the imitation term, ``w_t`` the
    inflection weight times ``near`` (``near_goal_weights``)."""
    w = inflection_weights(expert, masks, cfg.inflection_weight) * near
    ce = F.cross_entropy(logits.float().flatten(0, 1), expert.view(-1), label_smoothing=cfg.label_smoothing,
                         reduction="none").view_as(w)
    return (w * ce).sum() / w.sum()


def near_goal_moves_loss(logits: torch.Tensor, expert: torch.Tensor, distance: torch.Tensor,
                         cfg: ILConfig) -> torch.Tensor:
    """Mean over the steps nearer than ``il.near_goal_distance`` where the expert's action is a move of
    -log softmax(logits[1:])[a*]: the moves given no STOP (with ``model.stop_switch`` exactly the moves'
    softmax, the switch's (1 - s) cancels), so no gradient reaches the STOP logit. 0 without such steps."""
    moves = F.log_softmax(logits.float()[..., 1:], -1)
    mask = (distance < cfg.near_goal_distance) & (expert > 0)
    ce = -moves.gather(-1, (expert - 1).clamp(min=0)) * mask
    return ce.sum() / mask.sum().clamp(min=1)


def imitation_term(out: dict, batch: dict, cfg: ILConfig) -> torch.Tensor:
    """The imitation term: the expert's weighted cross-entropy (plus ``il.near_goal_moves_coef`` x
    ``near_goal_moves_loss``), or with ``il.teacher`` the teacher's KL
    (rfsg.rl.teacher), whose labels the trainer stores as ``teacher_log_probs``."""
    if cfg.teacher:
        return distillation_loss(out["logits"], batch["labels"]["teacher_log_probs"])
    labels = batch["labels"]
    term = imitation_loss(out["logits"], labels["expert_action"], batch["masks"], cfg, near_goal_weights(labels, cfg))
    if cfg.near_goal_moves_coef:
        term = term + cfg.near_goal_moves_coef * near_goal_moves_loss(
            out["logits"], labels["expert_action"], labels["goal_relative"][..., :1], cfg)
    return term


def il_loss(out: dict, batch: dict, cfg: ILConfig) -> tuple[torch.Tensor, dict[str, torch.Tensor]]:
    """The DAgger loss of the module docstring, and its parts (``accuracy``: greedy action = expert's)."""
    logits = out["logits"].float()
    expert = batch["labels"]["expert_action"]
    action_loss = imitation_term(out, batch, cfg)
    value_loss = 0.5 * (out["value"].float() - batch["returns"]).pow(2).mean()
    total = action_loss + cfg.value_loss_coef * value_loss
    parts = {"action_loss": action_loss, "value_loss": value_loss}
    for name, loss in out["aux_losses"].items():
        total = total + loss.float()
        parts[f"aux/{name}"] = loss.float()
    with torch.no_grad():
        parts["accuracy"] = (logits.argmax(-1, keepdim=True) == expert).float().mean()
        logp = F.log_softmax(logits, -1)  # not Categorical: it raises on NaN before the update's guard can
        parts["entropy"] = -(logp.exp() * logp).sum(-1).mean()
    return total, parts


class DAgger(Learner):
    """The imitation learner: the shared update loop (rfsg.rl.ppo.Learner) with ``il_loss``."""

    def __init__(self, policy, ppo_cfg, il_cfg: ILConfig, **kwargs):
        super().__init__(policy, ppo_cfg, **kwargs)
        self.il_cfg = il_cfg

    def loss(self, out, batch):
        return il_loss(out, batch, self.il_cfg)


class ImitationPPO(PPO):
    """PPO with ``ppo.il_coef`` x the imitation term on the rollout's own states, labelled by the expert
    or the teacher (DAgger with beta = 0 as a regulariser; with ``il.teacher``, kickstarting), so that a
    policy fine-tuned from imitation stays near it: without the term, the moves' entropy fell from 0.92 to
    0.60 within 75 updates (docs/results.md, "PPO fine-tuning on the agent's own states"). Nothing is
    added during the critic warm-up."""

    def __init__(self, policy, ppo_cfg, il_cfg: ILConfig, **kwargs):
        super().__init__(policy, ppo_cfg, **kwargs)
        self.il_cfg = il_cfg

    def loss(self, out, batch):
        total, parts = super().loss(out, batch)
        imitation = imitation_term(out, batch, self.il_cfg)
        parts["imitation"] = imitation
        if self.frozen:
            return total, parts
        return total + self.cfg.il_coef * imitation, parts


def stores_labels(cfg) -> bool:
    """Whether a run stores the env's privileged labels (rfsg.envs.supervision) with its rollouts: DAgger,
    the supervision head and the imitation term read them (the trainer and ``rfsg bench train`` ask here)."""
    return cfg.train.algo == "il" or cfg.model.supervision or cfg.ppo.il_coef > 0


def make_learner(policy, cfg, **kwargs):
    """The learner ``train.algo`` and ``ppo.il_coef`` name: DAgger, ImitationPPO or PPO (the trainer and
    ``rfsg bench train`` build the same one)."""
    if cfg.train.algo == "il" and cfg.ppo.il_coef > 0:
        raise ConfigError(f"ppo.il_coef ({cfg.ppo.il_coef}) weights the imitation term inside PPO; train.algo=il "
                          f"is imitation alone: set ppo.il_coef=0, or train.algo=ppo")
    if cfg.il.teacher and cfg.train.algo != "il" and cfg.ppo.il_coef == 0:
        raise ConfigError(f"il.teacher ({cfg.il.teacher}) labels the imitation term, which this run does not "
                          f"have: set ppo.il_coef > 0 (kickstarting) or train.algo=il")
    if cfg.train.algo == "il":
        return DAgger(policy, cfg.ppo, cfg.il, **kwargs)
    if cfg.ppo.il_coef > 0:
        return ImitationPPO(policy, cfg.ppo, cfg.il, **kwargs)
    return PPO(policy, cfg.ppo, **kwargs)
