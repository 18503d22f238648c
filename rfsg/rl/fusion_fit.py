"""``pretrain.trainable: fusion``: a model's goal-guided fusions (Eq. 1) fitted to the fused maps of
the model that ``train.init_from`` loads, everything else loaded from it and frozen.

RFSG fine-tunes from FGPrompt, but its SCA + WDM blocks start from random weights, so on the first
step the trained streams, compression, GRU and heads read fused maps they have never seen; on the
CPU budget the RFSG agents never recovered the FiLM agent's navigation (docs/results.md). Here the
fusions first learn to compute what the teacher's FiLM computes, on the same inputs: after each stage
i, the student's fused map ``Y_i = W1(g_i) * u_i + W2 g_i`` is regressed on the teacher's, as are the
visual embedding and the goal-relative head's outputs, and so is the goal contrast of each (:func:`fusion_losses`). The
student runs its own chain (its stage i + 1 reads its own ``Y_i``), so a stage's error is what the
next stage sees. Each term is the mean squared error over the target's variance over the batch
(1 - R^2), so that the 32-channel and 256-channel stages weigh alike.
"""

from __future__ import annotations

import torch
import torch.nn.functional as F

from rfsg.models import submodules
from rfsg.models.supervision import STOP_SUCCESS


def normalized_mse(pred: torch.Tensor, target: torch.Tensor) -> torch.Tensor:
    """``mean((pred - target)^2) / var(target)``, the variance over the batch per element, averaged
    (1 - R^2 of ``pred`` as a predictor of ``target``); 0 for a perfect fit, 1 for the batch mean."""
    var = target.float().var(0, unbiased=False).mean().clamp_min(1e-12)
    return (pred.float() - target.float()).pow(2).mean() / var


def fused_maps(policy, obs: dict, goal_index: torch.Tensor) -> tuple[list[torch.Tensor], torch.Tensor]:
    """The policy's fused map after each stage and its visual embedding, each pair as an episode's first
    step (``goal_index`` as in :meth:`rfsg.models.encoder.GoalFusionEncoder.forward`)."""
    n, device = len(goal_index), goal_index.device
    graph_state = policy.encoder.initial_state(n, device)
    with policy.encoder.capture_stages() as maps:
        visual, _, _ = policy.encoder(obs, graph_state, torch.zeros(n, 1, device=device), False, goal_index)
    return list(maps), visual


def switch_kl(student_logit: torch.Tensor, teacher_logit: torch.Tensor) -> torch.Tensor:
    """mean KL(Bernoulli(sigmoid(teacher)) || Bernoulli(sigmoid(student))) over STOP-switch logits: 0 where they
    agree, and unlike a squared error on the logits it weighs a frame by how much its STOP probability moves."""
    p = torch.sigmoid(teacher_logit.float())
    return (F.binary_cross_entropy_with_logits(student_logit.float(), p, reduction="none")
            - F.binary_cross_entropy_with_logits(teacher_logit.float(), p, reduction="none")).mean()


def fusion_losses(student, teacher, obs: dict, goal_index: torch.Tensor, switch_coef: float = 0.0) -> dict[str, torch.Tensor]:
    """``{"stage1".."stage4", "embedding", "supervision"}`` and the same with ``_goal``: normalized MSE of
    the student's fused maps, visual embedding and goal-relative head (whose STOP logit is the switch of
    ``model.stop_switch``) against the teacher's (the teacher without gradients), and of their goal
    contrast, each observation's output under its own goal minus under another goal of the batch.
    The head's outputs are a few directions of the embedding that decide STOP, which an R^2 of 0.95
    on the whole embedding left with twice the teacher's wrong STOPs.

    The contrast is the part of the teacher's maps that the goal decides. It is a few percent of their
    variance, which the observation dominates: a student that ignores the goal and predicts the
    teacher's map averaged over goals has R^2 0.92 on the embedding but a STOP AUC of 0.47, against
    the teacher's 0.95 (docs/results.md, "RFSG's fusion taught by FiLM's").

    ``switch_coef`` > 0 adds ``"switch"``: that weight x :func:`switch_kl` of the head's STOP logits (``pretrain.fusion_switch_coef``),
    on both halves of the batch. The head's normalized MSE weighs the STOP logit as one of six outputs, and
    every frame alike, while a wrong STOP is decided on the few frames near the threshold (on the FiLM
    agent's val frames, at FiLM's rate of firing away from the goal's view, the fitted RFSG switch fires on
    0.12 of the frames at it, FiLM's on 0.19; docs/results.md, "The STOP switch on the same frames")."""
    m = int(goal_index.max()) + 1
    if m < 2:
        raise ValueError("the goal contrast needs at least two goals in the batch")
    both = torch.cat([goal_index, (goal_index + 1) % m])  # each row under its own goal, then the next goal
    obs = {**obs, "rgb": torch.cat([obs["rgb"], obs["rgb"]])}
    with torch.no_grad():
        t_maps, t_visual = fused_maps(teacher, obs, both)
        t_head = None if student.supervision is None else teacher.supervision(t_visual)
    s_maps, s_visual = fused_maps(student, obs, both)
    n = len(goal_index)
    terms = [*((f"stage{i + 1}", s, t) for i, (s, t) in enumerate(zip(s_maps, t_maps))), ("embedding", s_visual, t_visual)]
    if t_head is not None:
        s_head = student.supervision(s_visual)
        terms.append(("supervision", s_head, t_head))
    losses = {}
    for name, s, t in terms:
        losses[name] = normalized_mse(s[:n], t[:n])
        losses[f"{name}_goal"] = normalized_mse(s[:n] - s[n:], t[:n] - t[n:])
    if switch_coef > 0:
        if t_head is None:
            raise ValueError("pretrain.fusion_switch_coef needs the goal-relative head (model.supervision) on both models")
        losses["switch"] = switch_coef * switch_kl(s_head[:, STOP_SUCCESS], t_head[:, STOP_SUCCESS])
    return losses


def freeze_all_but_fusions(policy, also: list[str] = ()) -> None:
    """Only ``encoder.fusions`` learn, and the submodules named in ``also`` (``pretrain.fusion_also``, e.g.
    ``encoder.compression``, which then learns to map the student's stage-4 map to the teacher's
    embedding); eval mode keeps the loaded input statistics."""
    learning = submodules(policy, ["encoder.fusions", *also], "pretrain.fusion_also")
    policy.requires_grad_(False)
    for m in learning:
        m.requires_grad_(True)
    policy.eval()
