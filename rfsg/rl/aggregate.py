"""DAgger that aggregates (issue 22 item 5): a buffer of the most recent whole episodes.

Plain DAgger trains on each rollout for ``ppo.ppo_epochs`` passes and throws it away, so the learner
sees each rendered frame a couple of times. On a CPU the learner, not the renderer, bounds how fast
the encoder learns, but on a GPU (or with detections and 128 px renders) the frames are what is
dear. The buffer keeps the last ``il.buffer_episodes`` finished episodes of the rollouts, and each
update takes ``il.buffer_passes`` extra minibatches from it.

A minibatch has the rollout's layout, ``(T, B, ...)`` sequences of ``ppo.num_steps`` steps: each
column is filled with randomly drawn whole episodes laid end to end, the last one cut at T, with
``masks = 0`` at every episode start. Every episode starts from a zero recurrent state, so no stored
state goes stale, and every step is a real step (no padding). The buffer is emptied at every
checkpoint, so that a resumed run continues exactly like an uninterrupted one.
"""

from __future__ import annotations

from collections import deque

import torch

FIELDS = ("obs", "labels", "states")
"""The dict-valued per-step buffers of RolloutStorage kept per episode ("rnn" is not: it restarts at 0)."""
TENSORS = ("prev_actions", "masks", "actions", "returns")


class EpisodeBuffer:
    def __init__(self, capacity: int, num_envs: int):
        self.episodes: deque[dict] = deque(maxlen=capacity)
        self.open: list[list[dict] | None] = [None] * num_envs
        self.rnn_shape: tuple[int, ...] = ()

    def __len__(self) -> int:
        return len(self.episodes)

    def clear(self) -> None:
        self.episodes.clear()
        self.open = [None] * len(self.open)

    def add_rollout(self, storage) -> None:
        """Take in the ``storage.step`` steps of a rollout (after ``compute_returns``): the episodes that
        end in it and started in it or in an earlier rollout since the last ``clear``. A rollout splits
        into segments at the episode starts (``masks = 0``), and every segment but an env's last ends
        its episode (the storage sets ``masks[t + 1] = 1 - ended[t]``)."""
        n = storage.step
        self.rnn_shape = tuple(storage.states["rnn"].shape[2:])
        masks, ended = storage.masks[:n, :, 0].cpu(), storage.ended[:n, :, 0].cpu()
        for i in range(storage.num_envs):
            starts = torch.nonzero(masks[:, i] < 0.5).flatten().tolist()
            bounds = sorted({0, n, *starts})
            for a, b in zip(bounds, bounds[1:]):
                if masks[a, i] < 0.5:  # an episode starts here
                    self.open[i] = []
                if self.open[i] is None:  # the episode began before the buffer: not whole
                    continue
                self.open[i].append(_segment(storage, a, b, i))
                if ended[b - 1, i] > 0.5:
                    self.episodes.append(_cat(self.open[i]))
                    self.open[i] = None

    def minibatches(self, count: int, num_steps: int, columns: int, device="cpu",
                    generator: torch.Generator | None = None):
        """Yield ``count`` batches of ``columns`` sequences of ``num_steps`` steps (see the module doc),
        on ``device``, with a zero GRU state; none while the buffer is empty."""
        for _ in range(count if self.episodes else 0):
            cols = [self._column(num_steps, generator) for _ in range(columns)]
            batch = _map(_join(cols), lambda _, v: v.to(device))
            batch["states"]["rnn"] = torch.zeros(num_steps, columns, *self.rnn_shape, device=device)
            yield batch

    def _column(self, length: int, generator) -> dict:
        parts, left = [], length
        while left > 0:
            ep = self.episodes[int(torch.randint(len(self.episodes), (1,), generator=generator))]
            take = min(left, len(ep["masks"]))
            parts.append(_slice(ep, take))
            left -= take
        return _cat(parts)


def _segment(storage, a: int, b: int, i: int) -> dict:
    """Steps a..b-1 of env ``i`` as (L, ...) tensors, copied: the storage is overwritten by the next rollout."""
    out = {f: {k: v[a:b, i].detach().cpu().clone() for k, v in getattr(storage, f).items() if k != "rnn"}
           for f in FIELDS}
    out.update({k: getattr(storage, k)[a:b, i].detach().cpu().clone() for k in TENSORS})
    return out


def _map(d, fn):
    return {k: _map(v, fn) if isinstance(v, dict) else fn(k, v) for k, v in d.items()}


def _slice(ep: dict, n: int) -> dict:
    return _map(ep, lambda _, v: v[:n])


def _cat(parts: list[dict]) -> dict:
    first = parts[0]
    return {k: ({kk: torch.cat([p[k][kk] for p in parts]) for kk in v} if isinstance(v, dict)
                else torch.cat([p[k] for p in parts])) for k, v in first.items()}


def _join(cols: list[dict]) -> dict:
    """Columns of (T, ...) -> (T, B, ...)."""
    first = cols[0]
    return {k: ({kk: torch.stack([c[k][kk] for c in cols], 1) for kk in v} if isinstance(v, dict)
                else torch.stack([c[k] for c in cols], 1)) for k, v in first.items()}
