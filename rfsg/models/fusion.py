"""Goal-guided fusion at the end of each ResNet9 stage (Eq. 1) and every ablation row of the paper.

Eq. 1 is ``Y = W1 . X_observe + W2 . X_goal``. Every variant here is that sum, built from three parts:

- ``focus``: an optional feature-focus module applied to the goal feature before W1 is generated
  (SCA, Eqs. 2-4, or the CBAM / serial / parallel / one-branch rows of the SCA table);
- ``weight1``: the generator of W1, a map multiplied element-wise with X_observe (FiLM's Conv1x1, or
  WDM, Eqs. 5-7); ``None`` drops W1 (``Y = X_observe + ...``);
- ``term2``: the whole second term, ``W2 . X_goal`` (FiLM's Conv1x1 of the goal, or WDM(X_goal) * X_goal);
  ``None`` drops W2 (``... + X_goal``).

The full method (``rfsg``) is ``WDM_1(SCA(g)) * u + WDM_2(g) * g``, the official code's arrangement.
"""

from __future__ import annotations

import math

import torch
from torch import nn


class SpatialChannelAttention(nn.Module):
    """SCA (Eqs. 2-4) on the goal feature X (B, C, H, W).

    Spatial: ``Q, K = split(Conv1x1(X))`` along channels, ``V = X``; each channel is one head whose
    tokens are the H rows (of length W): ``S_W = softmax(Q K^T / sqrt(d_k)) V``.
    Channel: ``F_loc = f1D(GAP(Conv1x1 X))`` with a 3-tap Conv1d across channels, ``C_W = Conv1x1(F_loc)``.
    ``mode`` combines them: ``sca`` = ``C_W * S_W`` (Eq. 4); ``serial`` = spatial attention of ``C_W * X``;
    ``parallel_add`` = ``S_W + C_W * X``; ``wo_channel`` = ``S_W``; ``wo_spatial`` = ``C_W * X``.
    """

    MODES = ("sca", "serial", "parallel_add", "wo_channel", "wo_spatial")

    def __init__(self, channels: int, mode: str = "sca", scale: str = "width"):
        super().__init__()
        if mode not in self.MODES:
            raise ValueError(f"SCA mode must be one of {self.MODES}, got {mode!r}")
        self.mode, self.scale = mode, scale
        if mode != "wo_spatial":
            self.qk = nn.Conv2d(channels, 2 * channels, 1)
        if mode != "wo_channel":
            self.channel_in = nn.Conv2d(channels, 2 * channels, 1)
            self.local = nn.Conv1d(1, 1, 3, padding=1, bias=False)
            self.channel_out = nn.Conv2d(2 * channels, channels, 1)

    def spatial(self, x: torch.Tensor) -> torch.Tensor:
        q, k = self.qk(x).chunk(2, dim=1)
        d_k = x.shape[-1] if self.scale == "width" else x.shape[1]
        attn = torch.softmax(q @ k.transpose(-1, -2) / math.sqrt(d_k), dim=-1)  # (B, C, H, H)
        return attn @ x

    def channel(self, x: torch.Tensor) -> torch.Tensor:
        # GAP before the 1x1 conv: they commute (both linear), and pooling first is H*W times cheaper.
        z = self.channel_in(x.mean((2, 3), keepdim=True))  # (B, 2C, 1, 1)
        z = self.local(z.flatten(1).unsqueeze(1)).view_as(z)  # f1D across channels (Eq. 3)
        return self.channel_out(z)  # C_W, (B, C, 1, 1); no sigmoid, as in the official code

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        if self.mode == "sca":
            return self.channel(x) * self.spatial(x)
        if self.mode == "serial":
            return self.spatial(self.channel(x) * x)
        if self.mode == "parallel_add":
            return self.spatial(x) + self.channel(x) * x
        if self.mode == "wo_channel":
            return self.spatial(x)
        return self.channel(x) * x


class WeightDecoupling(nn.Module):
    """WDM (Eqs. 5-7): ``W = A * x + b`` with
    ``A = Conv1x1(ReLU(Conv1x1(GAP z)))`` (channel), ``x = sigmoid(DWConv3x3(Conv1x1 z))`` (spatial) and
    ``b = DWConv3x3(Conv1x1 z)`` (bias; its own convolutions, as in the official code).
    ``drop`` removes one branch for the WDM table: ``A`` -> ``x + b``, ``x`` -> ``A + b``, ``b`` -> ``A * x``.
    """

    def __init__(self, channels: int, drop: str | None = None):
        super().__init__()
        if drop not in (None, "A", "x", "b"):
            raise ValueError(f"WDM drop must be None, 'A', 'x' or 'b', got {drop!r}")
        self.drop = drop
        c = channels
        if drop != "A":
            self.channel = nn.Sequential(nn.Conv2d(c, c, 1), nn.ReLU(inplace=True), nn.Conv2d(c, c, 1))
        if drop != "x":
            self.spatial = nn.Sequential(nn.Conv2d(c, c, 1), nn.Conv2d(c, c, 3, padding=1, groups=c))
        if drop != "b":
            self.bias = nn.Sequential(nn.Conv2d(c, c, 1), nn.Conv2d(c, c, 3, padding=1, groups=c))

    def forward(self, z: torch.Tensor) -> torch.Tensor:
        if self.drop == "A":
            return torch.sigmoid(self.spatial(z)) + self.bias(z)
        a = self.channel(z.mean((2, 3), keepdim=True))
        if self.drop == "x":
            return a + self.bias(z)
        ax = a * torch.sigmoid(self.spatial(z))
        return ax if self.drop == "b" else ax + self.bias(z)


class ChannelAttentionCBAM(nn.Module):
    """CBAM's channel attention (CAM): ``X * sigmoid(MLP(AvgPool X) + MLP(MaxPool X))``, reduction 16."""

    def __init__(self, channels: int, reduction: int = 16):
        super().__init__()
        hidden = max(channels // reduction, 1)
        self.mlp = nn.Sequential(nn.Conv2d(channels, hidden, 1, bias=False), nn.ReLU(inplace=True),
                                 nn.Conv2d(hidden, channels, 1, bias=False))

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        att = self.mlp(x.mean((2, 3), keepdim=True)) + self.mlp(x.amax((2, 3), keepdim=True))
        return x * torch.sigmoid(att)


class SpatialAttentionCBAM(nn.Module):
    """CBAM's spatial attention (SAM): ``X * sigmoid(Conv7x7([mean_c X; max_c X]))``."""

    def __init__(self, kernel_size: int = 7):
        super().__init__()
        self.conv = nn.Conv2d(2, 1, kernel_size, padding=kernel_size // 2, bias=False)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        pooled = torch.cat([x.mean(1, keepdim=True), x.amax(1, keepdim=True)], dim=1)
        return x * torch.sigmoid(self.conv(pooled))


class Modulated(nn.Module):
    """``W(z) * z``: the second term of Eq. 1 when W2 is a generated weight map (WDM)."""

    def __init__(self, weight: nn.Module):
        super().__init__()
        self.weight = weight

    def forward(self, z: torch.Tensor) -> torch.Tensor:
        return self.weight(z) * z


class GoalFusion(nn.Module):
    """Eq. 1: ``Y = weight1(focus(g)) * u + term2(g)`` (see the module docstring for the parts)."""

    def __init__(self, focus: nn.Module | None, weight1: nn.Module | None, term2: nn.Module | None):
        super().__init__()
        self.focus, self.weight1, self.term2 = focus, weight1, term2

    def forward(self, u: torch.Tensor, g: torch.Tensor) -> torch.Tensor:
        return self.apply_terms(u, *self.goal_terms(g))

    def goal_terms(self, g: torch.Tensor) -> tuple[torch.Tensor | None, torch.Tensor]:
        """The goal side of Eq. 1, ``(W1, W2 . X_goal)``: fixed for an episode, so it can be computed once."""
        w1 = None if self.weight1 is None else self.weight1(g if self.focus is None else self.focus(g))
        return w1, (g if self.term2 is None else self.term2(g))

    @staticmethod
    def apply_terms(u: torch.Tensor, w1: torch.Tensor | None, t2: torch.Tensor) -> torch.Tensor:
        return (u if w1 is None else w1 * u) + t2


def _conv1x1(c: int) -> nn.Conv2d:
    return nn.Conv2d(c, c, 1)


def make_fusion(name: str, channels: int, sca_scale: str = "width") -> GoalFusion:
    """The fusion of one stage with ``channels`` channels for the ``model.fusion`` setting ``name``."""
    c = channels
    film = {
        "film": (_conv1x1(c), _conv1x1(c)),
        "film_wo_w1": (None, _conv1x1(c)),
        "film_wo_w2": (_conv1x1(c), None),
        "film_wo_w1_w2": (None, None),
    }
    if name in film:
        return GoalFusion(None, *film[name])
    focus = {
        "cam": lambda: ChannelAttentionCBAM(c),
        "sam": lambda: SpatialAttentionCBAM(),
        "sca_serial": lambda: SpatialChannelAttention(c, "serial", sca_scale),
        "sca_parallel_add": lambda: SpatialChannelAttention(c, "parallel_add", sca_scale),
        "sca_wo_channel": lambda: SpatialChannelAttention(c, "wo_channel", sca_scale),
        "sca_wo_spatial": lambda: SpatialChannelAttention(c, "wo_spatial", sca_scale),
        "sca": lambda: SpatialChannelAttention(c, "sca", sca_scale),
    }
    if name in focus:
        return GoalFusion(focus[name](), _conv1x1(c), _conv1x1(c))
    wdm_drop = {"wdm": None, "wdm_wo_a": "A", "wdm_wo_x": "x", "wdm_wo_b": "b"}
    if name in wdm_drop:
        drop = wdm_drop[name]
        return GoalFusion(None, WeightDecoupling(c, drop), Modulated(WeightDecoupling(c, drop)))
    if name == "rfsg":
        return GoalFusion(SpatialChannelAttention(c, "sca", sca_scale), WeightDecoupling(c),
                          Modulated(WeightDecoupling(c)))
    raise ValueError(f"unknown fusion {name!r}")
