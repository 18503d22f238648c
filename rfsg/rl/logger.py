"""Training logs on rank 0: TensorBoard scalars, ``metrics.jsonl``, and a tqdm progress bar.

The JSONL file has one object per logged update with ``update``, ``frames``, ``time`` and every
scalar under the same name as in TensorBoard (``episode/success``, ``loss/value_loss``, ``perf/fps``,
...), so a run can be plotted without TensorBoard. Appending means a resumed run continues the file.
"""

from __future__ import annotations

import json
import math
import time
from collections import deque
from pathlib import Path


class EpisodeWindow:
    """Rolling means over the last ``size`` finished episodes (reward, success, SPL, ...)."""

    def __init__(self, size: int):
        self.size = size
        self.data: dict[str, deque] = {}
        self.count = 0

    def add(self, episode: dict[str, float]) -> None:
        self.count += 1
        for k, v in episode.items():
            self.data.setdefault(k, deque(maxlen=self.size)).append(float(v))

    def means(self) -> dict[str, float]:
        return {k: sum(v) / len(v) for k, v in self.data.items() if v}

    def state_dict(self) -> dict:
        return {"count": self.count, "data": {k: list(v) for k, v in self.data.items()}}

    def load_state_dict(self, state: dict) -> None:
        self.count = state["count"]
        self.data = {k: deque(v, maxlen=self.size) for k, v in state["data"].items()}


class RunLogger:
    def __init__(self, run_dir: str | Path, total_frames: int, start_frames: int, enabled: bool, progress: bool):
        self.enabled = enabled
        self.writer = self.jsonl = self.bar = None
        if not enabled:
            return
        run_dir = Path(run_dir)
        from torch.utils.tensorboard import SummaryWriter

        self.writer = SummaryWriter(str(run_dir / "tb"))
        self.jsonl = open(run_dir / "metrics.jsonl", "a")
        if progress:
            from tqdm import tqdm

            self.bar = tqdm(total=total_frames, initial=start_frames, unit="frame", unit_scale=True,
                            dynamic_ncols=True, smoothing=0.1)

    def progress(self, frames: int, window: dict[str, float], fps: float) -> None:
        if self.bar is None:
            return
        self.bar.n = frames
        self.bar.set_postfix({"fps": f"{fps:.0f}", "SR": f"{window.get('success', math.nan):.3f}",
                              "SPL": f"{window.get('spl', math.nan):.3f}"}, refresh=False)
        self.bar.refresh()

    def scalars(self, update: int, frames: int, values: dict[str, float]) -> None:
        if not self.enabled:
            return
        for k, v in values.items():
            self.writer.add_scalar(k, v, frames)
        record = {"update": update, "frames": frames, "time": time.time(), **values}
        self.jsonl.write(json.dumps(record) + "\n")
        self.jsonl.flush()

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()
        if self.writer is not None:
            self.writer.close()
        if self.jsonl is not None:
            self.jsonl.close()
