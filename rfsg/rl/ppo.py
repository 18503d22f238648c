"""The PPO update (Schulman et al. 2017), as habitat-baselines runs it for RFSG.

Per minibatch::

    L = L_clip + c_v * L_value - c_e * H + sum(aux_losses)

- ``L_clip = -mean(min(r A, clip(r, 1 - eps, 1 + eps) A))``, ``r = exp(log pi - log pi_old)`` (PPO Eq. 7);
- ``L_value = 0.5 * mean((V' - R)^2)`` where, with the clipped value loss, ``V'`` is ``V`` while
  ``|V - V_old| < eps`` and the constant ``V_old +- eps`` beyond (habitat's form: samples that moved
  too far give no value gradient);
- ``aux_losses`` are the policy's already weighted auxiliary terms (the self-distillation, Eqs. 8-10).

A minibatch whose loss or gradient norm is NaN/Inf aborts the whole update: the weights, the
normaliser statistics and the optimizer state go back to what they were before it, and a warning says
so. Under DD-PPO every worker takes the same decision (the flag is all-reduced), so none is left
waiting in a gradient all-reduce.
"""

from __future__ import annotations

import copy
import itertools
import warnings
from collections import defaultdict
from contextlib import nullcontext
from typing import Iterable

import torch
import torch.distributed as dist
from torch import nn
from torch.distributions import Categorical

from rfsg.models.policy import move_log_probs
from rfsg.rl.config import PPOConfig
from rfsg.rl.rollout import RolloutStorage


class EvaluateSequence(nn.Module):
    """``forward`` = ``policy.evaluate_sequence``, so that DistributedDataParallel can wrap it."""

    def __init__(self, policy: nn.Module):
        super().__init__()
        self.policy = policy

    def forward(self, obs, states, prev_actions, masks):
        return self.policy.evaluate_sequence(obs, states, prev_actions, masks)


def supervision_terms(out: dict, batch: dict, coef: float, stop_coef: float = 1.0) -> dict[str, torch.Tensor]:
    """The goal-relative supervision losses (rfsg.models.supervision), weighted by ``coef`` (the STOP-success
    term by ``coef * stop_coef``), when both the head's predictions and the stored targets are there; else nothing."""
    if "supervision" not in out or "goal_relative" not in batch.get("labels", {}):
        return {}
    from rfsg.models.supervision import supervision_loss

    return {f"supervision_{k}": coef * (stop_coef if k == "stop" else 1.0) * v for k, v in
            supervision_loss(out["supervision"], batch["labels"]["goal_relative"]).items()}


def ppo_loss(out, batch, clip: float, cfg: PPOConfig) -> tuple[torch.Tensor, dict[str, torch.Tensor]]:
    """Total loss and its parts for one minibatch; ``out`` is ``evaluate_actions``' 4-tuple."""
    values, log_probs, entropy, aux_losses = out
    values, log_probs = values.float(), log_probs.float()
    adv = batch["advantages"]
    if cfg.normalize_advantage:
        adv = (adv - adv.mean()) / (adv.std() + 1e-8)
    ratio = torch.exp(log_probs - batch["log_probs"])
    action_loss = -torch.min(ratio * adv, ratio.clamp(1.0 - clip, 1.0 + clip) * adv).mean()
    old_values = batch["values"]
    if cfg.use_clipped_value_loss:
        delta = values.detach() - old_values
        clipped = old_values + delta.clamp(-clip, clip)
        values = torch.where(delta.abs() < clip, values, clipped)
    value_loss = 0.5 * (values - batch["returns"]).pow(2).mean()
    entropy = entropy.float().mean()
    total = action_loss + cfg.value_loss_coef * value_loss - cfg.entropy_coef * entropy
    parts = {"action_loss": action_loss, "value_loss": value_loss, "entropy": entropy}
    for name, loss in aux_losses.items():
        total = total + loss.float()
        parts[f"aux/{name}"] = loss.float()
    with torch.no_grad():
        parts["clip_fraction"] = ((ratio - 1.0).abs() > clip).float().mean()
        parts["approx_kl"] = ((ratio - 1.0) - torch.log(ratio)).mean()
    return total, parts


def _all_agree(ok: bool, device) -> bool:
    """True only if every DD-PPO worker says ``ok``."""
    if not (dist.is_available() and dist.is_initialized()):
        return ok
    flag = torch.tensor([0.0 if ok else 1.0], device=device)
    dist.all_reduce(flag)
    return flag.item() == 0.0


def _param_groups(policy: nn.Module, params: list[nn.Parameter], lr: float, encoder_scale: float) -> list[dict]:
    """Adam's groups: everything at scale 1, or with ``ppo.encoder_lr_scale`` < 1 the core and heads
    (first, so that ``Learner.lr`` is theirs) and the encoder at that scale."""
    if encoder_scale == 1.0:
        return [{"params": params, "scale": 1.0}]
    encoder = {id(p) for p in policy.encoder.parameters()}
    groups = [{"params": [p for p in params if id(p) not in encoder], "scale": 1.0},
              {"params": [p for p in params if id(p) in encoder], "scale": encoder_scale, "lr": lr * encoder_scale}]
    return [g for g in groups if g["params"]]  # an encoder in train.frozen leaves its group empty


class Learner:
    """The update loop shared by PPO and imitation (``rfsg.rl.il``): ``epochs`` x ``num_mini_batch``
    gradient steps over the rollout, a global grad-norm clip, the NaN/Inf guard. Subclasses define
    ``loss(out, batch) -> (total, parts)``; ``out`` is ``policy.evaluate_sequence``'s dict."""

    def __init__(self, policy: nn.Module, cfg: PPOConfig, evaluate: nn.Module | None = None, bf16: bool = False,
                 supervision_coef: float = 0.0, stop_coef: float = 1.0, frozen_modules: Iterable[nn.Module] = ()):
        """``evaluate``: the module whose forward is ``evaluate_sequence`` (a DDP wrapper under DD-PPO);
        ``frozen_modules`` (``train.frozen``, their parameters already without gradients) stay in eval mode."""
        self.policy, self.cfg = policy, cfg
        self.evaluate = evaluate if evaluate is not None else EvaluateSequence(policy)
        self.params = [p for p in policy.parameters() if p.requires_grad]
        self.optimizer = torch.optim.Adam(_param_groups(policy, self.params, cfg.lr, cfg.encoder_lr_scale), lr=cfg.lr,
                                          eps=cfg.eps)
        self.clip = cfg.clip
        self.bf16 = bf16
        self.supervision_coef, self.stop_coef = supervision_coef, stop_coef
        self.frozen: list[nn.Parameter] = []  # parameters whose gradients this update drops
        self.frozen_modules = list(frozen_modules)

    def set_progress(self, fraction_done: float, update: int = 0) -> None:
        """Linear lr / clip decay to 0 over the run, when enabled; PPO's warm-ups by ``update``."""
        left = max(0.0, 1.0 - fraction_done)
        lr = self.cfg.lr * (left if self.cfg.linear_lr_decay else 1.0)
        for group in self.optimizer.param_groups:
            group["lr"] = lr * group.get("scale", 1.0)  # a run saved before the groups had a scale: 1
        self.clip = self.cfg.clip * (left if self.cfg.linear_clip_decay else 1.0)

    @property
    def lr(self) -> float:
        """The core's and heads' learning rate (``ppo.encoder_lr_scale`` x this is the encoder's)."""
        return self.optimizer.param_groups[0]["lr"]

    def _autocast(self, device):
        return torch.autocast(device.type, dtype=torch.bfloat16) if self.bf16 else nullcontext()

    def loss(self, out: dict, batch: dict) -> tuple[torch.Tensor, dict[str, torch.Tensor]]:
        raise NotImplementedError

    def update(self, storage: RolloutStorage, extra: Iterable[dict] = ()) -> dict[str, float]:
        """Run ``ppo_epochs`` x ``num_mini_batch`` gradient steps, then one per batch of ``extra`` (the
        aggregation buffer's, rfsg.rl.aggregate); return averaged statistics.

        The returned dict has ``skipped`` = 1.0 when a non-finite loss aborted the update, and
        ``samples``, the (observation, goal) steps that went through forward and backward (a sum).
        """
        cfg, device = self.cfg, storage.device
        backup = (copy.deepcopy(self.policy.state_dict()), copy.deepcopy(self.optimizer.state_dict()))
        sums: dict[str, float] = defaultdict(float)
        count = samples = 0
        self.policy.train()
        for m in self.frozen_modules:
            m.eval()
        rollout = (b for _ in range(cfg.ppo_epochs) for b in storage.minibatches(cfg.num_mini_batch))
        for batch in itertools.chain(rollout, extra):
            with self._autocast(device):
                out = self.evaluate(batch["obs"], batch["states"], batch["prev_actions"], batch["masks"])
            loss, parts = self.loss(out, batch)
            for name, term in supervision_terms(out, batch, self.supervision_coef, self.stop_coef).items():
                loss = loss + term
                parts[f"aux/{name}"] = term
            if not _all_agree(bool(torch.isfinite(loss)), device):
                return self._abort(backup, f"loss is {loss.item()}")
            self.optimizer.zero_grad(set_to_none=True)
            loss.backward()
            for p in self.frozen:
                p.grad = None
            grad_norm = nn.utils.clip_grad_norm_(self.params, cfg.max_grad_norm)
            if not _all_agree(bool(torch.isfinite(grad_norm)), device):
                return self._abort(backup, f"gradient norm is {grad_norm.item()}")
            self.optimizer.step()
            for k, v in parts.items():
                sums[k] += float(v.detach())
            sums["grad_norm"] += float(grad_norm.detach())
            sums["loss"] += float(loss.detach())
            count += 1
            samples += batch["actions"].shape[0] * batch["actions"].shape[1]
        self.policy.eval()
        stats = {k: v / count for k, v in sums.items()}
        stats.update(skipped=0.0, samples=float(samples))
        return stats

    def _abort(self, backup, why: str) -> dict[str, float]:
        self.policy.load_state_dict(backup[0])
        self.optimizer.load_state_dict(backup[1])
        self.optimizer.zero_grad(set_to_none=True)
        self.policy.eval()
        warnings.warn(f"{type(self).__name__} update skipped: {why} (non-finite); the last good weights are kept", RuntimeWarning,
                      stacklevel=3)
        return {"skipped": 1.0}


class PPO(Learner):
    """PPO with PIRLNav's fine-tuning warm-ups (Ramrakhya et al. 2023), both off by default: for the
    first ``ppo.critic_warmup_updates`` updates only the critic learns (the loss is the value loss
    and every other parameter's gradient is dropped); then the learning rate ramps linearly from 0
    over ``ppo.lr_warmup_updates`` updates."""

    def set_progress(self, fraction_done: float, update: int = 0) -> None:
        super().set_progress(fraction_done, update)
        cfg = self.cfg
        warm = update - cfg.critic_warmup_updates
        if cfg.lr_warmup_updates and 0 <= warm < cfg.lr_warmup_updates:
            for group in self.optimizer.param_groups:
                group["lr"] *= (warm + 1) / (cfg.lr_warmup_updates + 1)
        critic = {id(p) for p in self.policy.critic.parameters()}
        self.frozen = [p for p in self.params if id(p) not in critic] if update < cfg.critic_warmup_updates else []

    def loss(self, out, batch):
        a = batch["actions"].view(*batch["actions"].shape[:2])
        if self.cfg.sample_moves:
            log_prob, entropy = move_log_probs(out["logits"], a)
        else:
            dist = Categorical(logits=out["logits"].float())
            log_prob, entropy = dist.log_prob(a), dist.entropy()
        evaluated = (out["value"], log_prob.unsqueeze(-1), entropy.unsqueeze(-1), out["aux_losses"])
        total, parts = ppo_loss(evaluated, batch, self.clip, self.cfg)
        if self.frozen:  # critic warm-up: the actor's terms would move nothing but the frozen weights
            total = self.cfg.value_loss_coef * parts["value_loss"]
        return total, parts
