"""The goal-relative supervision head: a training-only auxiliary task (an addition to the paper).

From the fused visual embedding alone (the observation seen through the goal, before the GRU), a
small MLP predicts the simulator's ``goal_relative`` vector (``rfsg.envs.supervision``): the geodesic
distance, the goal's position in the agent frame, the relative heading, and whether STOP would
succeed now, a success classifier on (observation, goal) pairs. The encoder is what learns slowly on
a CPU budget, and a head on the GRU output can be satisfied from the recurrent state (the step count
predicts "close to the goal" well), so the signal enters the encoder only: NRNS-style "how far,
which way" supervision (Hahn et al. 2021) in the spirit of the auxiliary-task literature
(Jaderberg et al. 2017; Ye et al. 2021).

The loss is a Huber loss (linear beyond 1) on the regression targets (metres / ``DISTANCE_SCALE``,
cos and sin as they are), plus binary cross-entropy on the STOP-success bit. The deployed policy
never reads the targets; the head only adds parameters that ``act`` does not use.
"""

from __future__ import annotations

import torch
import torch.nn.functional as F
from torch import nn

from rfsg.envs.supervision import GOAL_RELATIVE

STOP_SUCCESS = GOAL_RELATIVE.index("stop_success")
DISTANCE_SCALE = 1.0
"""Metres per unit of the distance and position targets: errors of more than 1 m get a constant gradient."""


class GoalRelativeHead(nn.Module):
    def __init__(self, visual_dim: int, hidden: int = 128):
        super().__init__()
        self.mlp = nn.Sequential(nn.Linear(visual_dim, hidden), nn.ReLU(inplace=True),
                                 nn.Linear(hidden, len(GOAL_RELATIVE)))

    def forward(self, visual: torch.Tensor) -> torch.Tensor:
        """-> (..., 6): [distance, forward, left] / DISTANCE_SCALE, cos, sin, STOP-success logit."""
        return self.mlp(visual)


def supervision_loss(pred: torch.Tensor, target: torch.Tensor,
                     direction_mask: torch.Tensor | None = None) -> dict[str, torch.Tensor]:
    """Per-part losses averaged over all steps; ``target`` is ``goal_relative``. With a boolean
    ``direction_mask`` (pred's shape without the last axis) the position and heading parts average
    over the masked-in pairs only: where the goal position is not in view, nothing in the two images
    says which way it lies, and such targets only teach the mean."""
    pred, target = pred.float(), target.float()
    scale = target.new_tensor([DISTANCE_SCALE, DISTANCE_SCALE, DISTANCE_SCALE, 1.0, 1.0])
    reg = F.smooth_l1_loss(pred[..., :5], target[..., :5] / scale, reduction="none")
    stop = F.binary_cross_entropy_with_logits(pred[..., 5:], target[..., 5:])
    if direction_mask is None:
        position, heading = reg[..., 1:3].mean(), reg[..., 3:5].mean()
    else:
        w = direction_mask.float().unsqueeze(-1)
        n = w.sum().clamp(min=1.0)
        position, heading = (reg[..., 1:3] * w).sum() / (2 * n), (reg[..., 3:5] * w).sum() / (2 * n)
    return {"distance": reg[..., :1].mean(), "position": position, "heading": heading, "stop": stop}
