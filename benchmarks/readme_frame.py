"""The README's opening picture: a mid-episode frame of a video that `rfsg eval --video` or `rfsg demo`
wrote (observation, goal image, detections, scene-graph adjacency, top-down map with the path so far).

usage: python benchmarks/readme_frame.py outputs/demo/video.mp4 --at 0.5 --out docs/images/overview.png

The frame is taken ``--at`` of the way through the episode's frames; a video repeats its last frame,
so ``--at`` counts over the distinct frames only. An MP4 does not decode a held frame exactly (x264
leaves up to a few grey levels of noise on the copies, where two steps of an episode differ by more
than 200 somewhere: the step counter and the map change), so frames within ``REPEAT_TOLERANCE`` of the
previous one count as repeats.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np
from PIL import Image

from rfsg.eval.video import read_video


REPEAT_TOLERANCE = 16
"""Largest per-pixel difference (grey levels) between a frame and the previous one that still counts as
a repeat: MP4 copies of a held frame differ by at most 3 (measured on oracle episodes)."""


def distinct(frames: np.ndarray, tolerance: int = REPEAT_TOLERANCE) -> np.ndarray:
    """Consecutive repeats dropped (a held last frame, a GIF merge), up to ``tolerance`` of codec noise."""
    keep = [0]
    for i in range(1, len(frames)):
        if np.abs(frames[i].astype(np.int16) - frames[keep[-1]].astype(np.int16)).max() > tolerance:
            keep.append(i)
    return frames[keep]


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("video", help="an episode video (.mp4 or .gif)")
    p.add_argument("--at", type=float, default=0.5, help="where in the episode, 0 = first frame, 1 = last")
    p.add_argument("--out", default="docs/images/overview.png")
    args = p.parse_args(argv)
    if not 0.0 <= args.at <= 1.0:
        p.error(f"--at must lie in [0, 1], got {args.at}")
    frames = distinct(read_video(args.video))
    index = round(args.at * (len(frames) - 1))
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    Image.fromarray(frames[index]).save(args.out)
    print(f"wrote frame {index} of {len(frames)} of {args.video} to {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
