"""The goal-relative supervision head: a training-only auxiliary task (an addition to the paper).

From the fused visual embedding (the observation seen through the goal, before the GRU) and the GRU
output, a small MLP predicts the simulator's ``goal_relative`` vector (``rfsg.envs.supervision``):
the geodesic distance, the goal's position in the agent frame, the relative heading, and whether
STOP would succeed now. The encoder is what learns slowly on a CPU budget, so the signal enters it
directly as well as through the recurrent core: NRNS-style "how far, which way" supervision
(Hahn et al. 2021) in the spirit of the auxiliary-task literature (Jaderberg et al. 2017; Ye et al. 2021).

The loss is a Huber loss on the regression targets, scaled to O(1) (metres / ``DISTANCE_SCALE``,
cos and sin as they are), plus binary cross-entropy on the STOP-success bit. The deployed policy
never reads the targets; the head only adds parameters that ``act`` does not use.
"""

from __future__ import annotations

import torch
import torch.nn.functional as F
from torch import nn

from rfsg.envs.supervision import GOAL_RELATIVE

DISTANCE_SCALE = 5.0
"""Metres per unit of the distance and position targets (the benchmark's goals lie within 10 m)."""


class GoalRelativeHead(nn.Module):
    def __init__(self, visual_dim: int, core_dim: int, hidden: int = 128):
        super().__init__()
        self.mlp = nn.Sequential(nn.Linear(visual_dim + core_dim, hidden), nn.ReLU(inplace=True),
                                 nn.Linear(hidden, len(GOAL_RELATIVE)))

    def forward(self, visual: torch.Tensor, core: torch.Tensor) -> torch.Tensor:
        """-> (..., 6): [distance, forward, left] / DISTANCE_SCALE, cos, sin, STOP-success logit."""
        return self.mlp(torch.cat([visual, core], dim=-1))


def supervision_loss(pred: torch.Tensor, target: torch.Tensor, valid: torch.Tensor) -> dict[str, torch.Tensor]:
    """Per-part losses averaged over the ``valid`` (..., 1) steps; ``target`` is ``goal_relative``."""
    pred, target = pred.float(), target.float()
    w = valid.float().expand_as(pred[..., :1])
    n = w.sum().clamp_min(1.0)
    scale = target.new_tensor([DISTANCE_SCALE, DISTANCE_SCALE, DISTANCE_SCALE, 1.0, 1.0])
    reg = F.smooth_l1_loss(pred[..., :5], target[..., :5] / scale, reduction="none")
    stop = F.binary_cross_entropy_with_logits(pred[..., 5:], target[..., 5:], reduction="none")
    return {"distance": (reg[..., :1] * w).sum() / n, "position": (reg[..., 1:3] * w).sum() / (2 * n),
            "heading": (reg[..., 3:5] * w).sum() / (2 * n), "stop": (stop * w).sum() / n}
