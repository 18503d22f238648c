"""ResNet9, the habitat / FGPrompt "fast" variant used for both image streams, and its input normaliser.

Stem: SpaceToDepth(4) -> Conv1x1 (48 -> 32) -> GroupNorm(16) -> ReLU. Then four single-BasicBlock
stages of 32, 64, 128 and 256 channels with strides 1, 2, 2, 2; shortcuts are AvgPool -> Conv1x1 ->
GroupNorm. At 128 x 128 the stage outputs are 32x32, 16x16, 8x8 and 4x4. Init is PyTorch's default,
as in the official code.
"""

from __future__ import annotations

import torch
import torch.distributed as dist
from torch import nn

GROUPS = 16
STAGE_CHANNELS = (32, 64, 128, 256)
STAGE_STRIDES = (1, 2, 2, 2)


def space_to_depth(x: torch.Tensor, block: int) -> torch.Tensor:
    """(N, C, H, W) -> (N, block^2 C, H / block, W / block); output channel ``dy * block * C + dx * C + c``
    holds pixel ``(block * i + dy, block * j + dx)`` of input channel c (the official ordering, which the
    FGPrompt stem weights assume)."""
    n, c, h, w = x.shape
    x = x.view(n, c, h // block, block, w // block, block)
    return x.permute(0, 3, 5, 1, 2, 4).reshape(n, c * block * block, h // block, w // block)


class SpaceToDepth(nn.Module):
    def __init__(self, block: int):
        super().__init__()
        self.block = block

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return space_to_depth(x, self.block)


def _gn(channels: int) -> nn.GroupNorm:
    return nn.GroupNorm(GROUPS, channels)


class BasicBlock(nn.Module):
    def __init__(self, in_channels: int, channels: int, stride: int):
        super().__init__()
        self.convs = nn.Sequential(
            nn.Conv2d(in_channels, channels, 3, stride, 1, bias=False),
            _gn(channels),
            nn.ReLU(inplace=True),
            nn.Conv2d(channels, channels, 3, 1, 1, bias=False),
            _gn(channels),
        )
        self.downsample = None
        if stride != 1 or in_channels != channels:
            # AvgPool before the 1x1 conv: the shortcut sees every pixel, not one in stride^2.
            pool = [nn.AvgPool2d(3, stride, padding=1)] if stride != 1 else []
            self.downsample = nn.Sequential(*pool, nn.Conv2d(in_channels, channels, 1, bias=False), _gn(channels))

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        identity = x if self.downsample is None else self.downsample(x)
        return torch.relu(self.convs(x) + identity)


class ResNet9(nn.Module):
    """One image stream. ``stages[i]`` is stage i + 1; callers that fuse between stages run them one by one."""

    def __init__(self, in_channels: int = 3):
        super().__init__()
        self.stem = nn.Sequential(
            SpaceToDepth(4),
            nn.Conv2d(in_channels * 16, STAGE_CHANNELS[0], 1, bias=False),
            _gn(STAGE_CHANNELS[0]),
            nn.ReLU(inplace=True),
        )
        chans = (STAGE_CHANNELS[0], *STAGE_CHANNELS)
        self.stages = nn.ModuleList(
            BasicBlock(chans[i], chans[i + 1], STAGE_STRIDES[i]) for i in range(len(STAGE_CHANNELS))
        )

    def forward(self, x: torch.Tensor) -> list[torch.Tensor]:
        """The four stage outputs."""
        outs = []
        x = self.stem(x)
        for stage in self.stages:
            x = stage(x)
            outs.append(x)
        return outs


class RunningMeanAndVar(nn.Module):
    """Per-channel input normaliser ``(x - mean) / sqrt(max(var, 1e-2))`` (habitat-baselines).

    In train mode each batch's mean and variance (over N, H, W; averaged over DD-PPO workers when
    torch.distributed is initialised) are merged into the running statistics with Chan's parallel
    formula before normalising; in eval mode the stored statistics are only applied. The buffer names
    match habitat's, so FGPrompt checkpoints load as they are.
    """

    def __init__(self, channels: int):
        super().__init__()
        self.register_buffer("_mean", torch.zeros(1, channels, 1, 1))
        self.register_buffer("_var", torch.zeros(1, channels, 1, 1))
        self.register_buffer("_count", torch.zeros(()))

    @torch.no_grad()
    def _update(self, x: torch.Tensor) -> None:
        c = x.shape[1]
        # contiguous: a reduction's rounding depends on the memory layout, and callers pass both layouts
        flat = x.transpose(0, 1).reshape(c, -1).float().contiguous()
        new_mean = flat.mean(1)
        new_count = torch.full_like(self._count, x.shape[0])
        distributed = dist.is_available() and dist.is_initialized()
        if distributed:
            world = dist.get_world_size()
            dist.all_reduce(new_mean)
            dist.all_reduce(new_count)
            new_mean /= world
        new_var = (flat - new_mean[:, None]).pow(2).mean(1)
        if distributed:
            dist.all_reduce(new_var)
            new_var /= world
        new_mean, new_var = new_mean.view_as(self._mean), new_var.view_as(self._var)
        total = self._count + new_count
        m2 = (self._var * self._count + new_var * new_count
              + (new_mean - self._mean).pow(2) * self._count * new_count / total)
        self._var.copy_(m2 / total)
        self._mean.copy_((self._count * self._mean + new_count * new_mean) / total)
        self._count.copy_(total)

    def update(self, x: torch.Tensor) -> None:
        """Merge the batch statistics of ``x`` into the running ones (what train-mode forward does first)."""
        self._update(x)

    def normalize(self, x: torch.Tensor, channels: slice = slice(None)) -> torch.Tensor:
        """Apply the stored statistics of ``channels`` to ``x`` (no update)."""
        mean, var = self._mean[:, channels], self._var[:, channels]
        return (x - mean) * torch.rsqrt(var.clamp_min(1e-2))

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        if self.training:
            self._update(x)
        return self.normalize(x)
