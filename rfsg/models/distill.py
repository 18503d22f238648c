"""Parameter-free self-distillation between consecutive ResNet9 stages (Eqs. 8-10).

The shallow stage I (C/2, 2H, 2W) goes through space-to-depth(2) (Eq. 8) to I_s (2C, H, W) and is
split into two halves I_s^1, I_s^2 (C, H, W); with the official channel ordering the halves are the
pixels of even and of odd rows. SimAM weights M (Eq. 9) of each half are the student, the SimAM
weights of the deep stage I_d, computed from a detached copy, are the teacher, so the gradient reaches
only the shallow stage and what lies before it. Per pair ``L = 0.2 (L_C1 + L_C2)`` (Eq. 10).
"""

from __future__ import annotations

import torch
import torch.nn.functional as F
from torch import nn

from rfsg.models.resnet import space_to_depth

PAIRS = ((0, 1), (1, 2), (2, 3))
"""Stage pairs (1,2), (2,3), (3,4), 0-based."""


def simam(x: torch.Tensor, lam: float = 1e-4) -> torch.Tensor:
    """SimAM 3D weights (Eq. 9): ``sigmoid(D / (4 (sum D / (HW - 1) + lam)) + 0.5)``, ``D = (x - mean_hw x)^2``.

    Only the weights, not ``x`` times them, as in the official code.
    """
    h, w = x.shape[-2:]
    d = (x - x.mean((-2, -1), keepdim=True)).pow(2)
    n = 4 * (d.sum((-2, -1), keepdim=True) / (h * w - 1) + lam)
    return torch.sigmoid(d / n + 0.5)


class SelfDistillation(nn.Module):
    """Sum of the pair losses over (1,2), (2,3), (3,4) of one or more streams.

    ``loss="cosine"``: ``L_C = 1 - cos(M_S, M_D)`` over each sample's whole 3D weight tensor, averaged
    over the batch (the paper). ``loss="mse"``: MSE between the channel means of the SimAM weights
    (B, H, W), the official code.
    """

    def __init__(self, loss: str = "cosine", lam: float = 1e-4, weight: float = 0.2):
        super().__init__()
        if loss not in ("cosine", "mse"):
            raise ValueError(f"distillation loss must be 'cosine' or 'mse', got {loss!r}")
        self.loss, self.lam, self.weight = loss, lam, weight

    def _distance(self, student: torch.Tensor, teacher: torch.Tensor) -> torch.Tensor:
        if self.loss == "mse":
            return F.mse_loss(student.mean(1), teacher.mean(1))
        return (1 - F.cosine_similarity(student.flatten(1), teacher.flatten(1), dim=1)).mean()

    def pair(self, shallow: torch.Tensor, deep: torch.Tensor) -> torch.Tensor:
        """``0.2 (L_C1 + L_C2)`` for one (shallow, deep) pair; the deep map is the detached teacher."""
        teacher = simam(deep.detach(), self.lam)
        halves = space_to_depth(shallow, 2).chunk(2, dim=1)
        return self.weight * sum(self._distance(simam(h, self.lam), teacher) for h in halves)

    def forward(self, *streams: list[torch.Tensor]) -> torch.Tensor:
        """``streams``: each a list of the 4 stage outputs of one stream (pre-fusion for the observation)."""
        # float32 even under bf16 autocast: SimAM weights lie in [0.62, 1), where bf16 keeps ~2 digits
        # and 1 - cos would be mostly rounding noise.
        with torch.autocast(streams[0][0].device.type, enabled=False):
            return sum(self.pair(feats[a].float(), feats[b].float()) for feats in streams for a, b in PAIRS)
