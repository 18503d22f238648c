"""DD-PPO (Wijmans et al. 2020) plumbing over ``torch.distributed``.

Every worker runs its own environments and rollouts; the PPO update is data-parallel
(DistributedDataParallel averages gradients), so all workers keep bit-identical weights. The
observation normaliser's statistics are all-reduced by the policy's RunningMeanAndVar itself.

Started by ``torchrun``, which sets ``RANK``, ``WORLD_SIZE``, ``LOCAL_RANK``, ``MASTER_ADDR`` and
``MASTER_PORT``; without them this is a plain single-process run.

Straggler preemption: each worker increments a counter in a TCPStore (on ``MASTER_PORT + 1``, as in
habitat) when its rollout is complete; a worker that has done at least 25% of its steps stops early
once ``sync_frac * world_size`` workers are done.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from datetime import timedelta

import torch
import torch.distributed as dist
from torch import nn

PREEMPT_MIN_FRACTION = 0.25


@dataclass
class DistInfo:
    rank: int = 0
    world_size: int = 1
    local_rank: int = 0

    @property
    def is_main(self) -> bool:
        return self.rank == 0

    @property
    def distributed(self) -> bool:
        return self.world_size > 1


def init_distributed(backend: str, device: torch.device) -> DistInfo:
    """Join the torchrun process group if there is one; ``backend`` auto = nccl on CUDA, gloo on CPU."""
    world = int(os.environ.get("WORLD_SIZE", "1"))
    info = DistInfo(int(os.environ.get("RANK", "0")), world, int(os.environ.get("LOCAL_RANK", "0")))
    if world > 1 and not dist.is_initialized():
        if backend == "auto":
            backend = "nccl" if device.type == "cuda" else "gloo"
        dist.init_process_group(backend, timeout=timedelta(minutes=30))
    return info


def worker_device(device: torch.device, info: DistInfo) -> torch.device:
    """One GPU per local rank; a bare ``cuda`` means ``cuda:<LOCAL_RANK>``."""
    if device.type == "cuda" and device.index is None:
        device = torch.device("cuda", info.local_rank)
    if device.type == "cuda":
        torch.cuda.set_device(device)
    return device


def wrap_ddp(module: nn.Module, device: torch.device) -> nn.Module:
    from torch.nn.parallel import DistributedDataParallel

    ids = [device.index] if device.type == "cuda" else None
    # Not every parameter gets a gradient on every step (e.g. branches switched off by config).
    return DistributedDataParallel(module, device_ids=ids, output_device=ids[0] if ids else None,
                                   find_unused_parameters=True)


def all_gather_objects(obj, info: DistInfo) -> list:
    if not info.distributed:
        return [obj]
    out = [None] * info.world_size
    dist.all_gather_object(out, obj)
    return out


class StragglerCounter:
    """Counts workers whose rollout is complete, to preempt the stragglers (``train.sync_frac``)."""

    def __init__(self, info: DistInfo, sync_frac: float):
        self.info, self.sync_frac, self.store = info, sync_frac, None
        if info.distributed and sync_frac < 1.0:
            host = os.environ.get("MASTER_ADDR", "127.0.0.1")
            port = int(os.environ.get("MASTER_PORT", "29500")) + 1
            self.store = dist.TCPStore(host, port, info.world_size, info.is_main, timeout=timedelta(minutes=30))
        self._round = 0

    @property
    def _key(self) -> str:
        return f"num_done_{self._round}"

    def should_stop(self, step: int, num_steps: int) -> bool:
        if self.store is None or step < PREEMPT_MIN_FRACTION * num_steps:
            return False
        return int(self.store.add(self._key, 0)) >= self.sync_frac * self.info.world_size

    def mark_done(self) -> None:
        """Call once per rollout, after the last step (complete or preempted)."""
        if self.store is not None:
            self.store.add(self._key, 1)
        self._round += 1


def barrier(info: DistInfo) -> None:
    if info.distributed:
        dist.barrier()


def shutdown(info: DistInfo) -> None:
    if info.distributed and dist.is_initialized():
        dist.destroy_process_group()
