"""Episode videos. Each frame shows the observation, the goal, the detection boxes and a heat-map
of the scene-graph adjacency (a 2 x 2 block of ``PANEL``-pixel panels) beside a double-size
top-down map with the path so far, under a header with the step, the action and the distance to
the goal, and above the map legend.

The frame size is a multiple of 16, so MP4 (H.264, yuv420p) needs no resizing.
"""

from __future__ import annotations

from pathlib import Path
from typing import Sequence

import numpy as np
from PIL import Image, ImageDraw

from rfsg.eval.pathmaps import EpisodePath, font, legend, render_path

PANEL = 224
MAP = 2 * PANEL
HEADER = 40
FOOTER = 24
FRAME_SIZE = (HEADER + MAP + FOOTER, 2 * PANEL + MAP)
"""(height, width) of every frame: 512 x 896."""

ACTION_NAMES = ("STOP", "FORWARD", "LEFT", "RIGHT", "BACKWARD")

# Viridis at five stops; linear interpolation between them is close enough for a heat-map.
_VIRIDIS = np.array([[68, 1, 84], [59, 82, 139], [33, 145, 140], [94, 201, 98], [253, 231, 37]], np.float64)

_BOX_COLORS = [(255, 80, 80), (80, 200, 255), (255, 200, 40), (120, 255, 120), (255, 120, 255),
               (255, 255, 255), (255, 150, 60), (150, 150, 255)]


def viridis(x: np.ndarray) -> np.ndarray:
    """Map values in [0, 1] to uint8 RGB."""
    x = np.clip(np.asarray(x, np.float64), 0.0, 1.0) * (len(_VIRIDIS) - 1)
    i = np.minimum(x.astype(int), len(_VIRIDIS) - 2)
    t = (x - i)[..., None]
    return ((1 - t) * _VIRIDIS[i] + t * _VIRIDIS[i + 1]).round().astype(np.uint8)


def _panel(image: np.ndarray) -> Image.Image:
    return Image.fromarray(np.ascontiguousarray(image)).resize((PANEL, PANEL), Image.BILINEAR)


def detections_panel(rgb: np.ndarray, detections: np.ndarray | None, count: int,
                     class_names: Sequence[str] | None = None) -> Image.Image:
    """The observation with the boxes ``(x1, y1, x2, y2, conf, class)`` (normalised) drawn on it."""
    img = _panel(rgb)
    d = ImageDraw.Draw(img)
    f = font(11)
    for x1, y1, x2, y2, conf, cls in ([] if detections is None else detections[:count]):
        color = _BOX_COLORS[int(cls) % len(_BOX_COLORS)]
        box = [x1 * PANEL, y1 * PANEL, x2 * PANEL, y2 * PANEL]
        d.rectangle(box, outline=color, width=2)
        name = class_names[int(cls)] if class_names and int(cls) < len(class_names) else f"class {int(cls)}"
        label = f"{name} {conf:.2f}"
        tx, ty = box[0] + 1, max(0.0, box[1] - 13)
        d.rectangle([tx - 1, ty, tx + f.getlength(label) + 2, ty + 12], fill=(0, 0, 0))
        d.text((tx, ty), label, fill=color, font=f)
    return img


def adjacency_panel(adjacency: np.ndarray | None, capacity: int = 16) -> Image.Image:
    """Heat-map of the N x N scene-graph adjacency (edge weight = cosine similarity, 1 on the
    diagonal) in a ``capacity`` x ``capacity`` grid; unfilled node slots are grey. The colour scale
    runs from the smallest weight (rounded down to 0.1, at most 0) to 1: node features are often
    all alike (cosines above 0.9), and a fixed 0-1 scale would paint them one colour."""
    img = Image.new("RGB", (PANEL, PANEL), (40, 40, 40))
    d = ImageDraw.Draw(img)
    if adjacency is None:
        d.text((PANEL / 2, PANEL / 2), "no scene graph", fill=(200, 200, 200), font=font(14), anchor="mm")
        return img
    n = adjacency.shape[0]
    capacity = max(capacity, n)
    lo = np.floor(adjacency.min() * 10) / 10 if n and adjacency.min() < 1 else 0.0
    bar = 14
    side = PANEL - bar - 10
    cell = side / capacity
    grid = np.full((capacity, capacity, 3), 90, np.uint8)
    grid[:n, :n] = viridis((adjacency - lo) / (1.0 - lo))
    heat = Image.fromarray(grid).resize((round(cell * capacity),) * 2, Image.NEAREST)
    img.paste(heat, (2, 2))
    ramp = viridis(np.linspace(1, 0, side))[:, None].repeat(bar, 1)
    img.paste(Image.fromarray(ramp), (side + 6, 2))
    d.text((side + 4, side), f"{lo:.1f}", fill=(230, 230, 230), font=font(10), anchor="rb")
    d.text((side + 4, 2), "1", fill=(230, 230, 230), font=font(10), anchor="rt")
    return img


class EpisodeVideo:
    """Composes the frames of one episode. The goal and the map are fixed; ``frame`` is called
    once per observation with the path walked so far."""

    def __init__(self, goal: np.ndarray, path: EpisodePath | None, title: str, max_steps: int,
                 class_names: Sequence[str] | None = None, graph_capacity: int = 16):
        self.goal = _panel(goal)
        self.path = path
        self.title = title
        self.max_steps = max_steps
        self.class_names = class_names
        self.graph_capacity = graph_capacity
        self._legend = legend(MAP, dark=True)

    def frame(self, step: int, rgb: np.ndarray, distance: float, action: int | None,
              detections: np.ndarray | None = None, num_detections: int = 0,
              adjacency: np.ndarray | None = None, outcome: str | None = None) -> np.ndarray:
        """Add the frame for observation ``step`` (the path has ``step + 1`` points). ``action``
        is the one taken from this observation (None on the final frame); ``outcome`` a last word
        such as "SUCCESS"."""
        h, w = FRAME_SIZE
        img = Image.new("RGB", (w, h), (20, 20, 20))
        d = ImageDraw.Draw(img)
        d.text((10, 11), self.title, fill=(255, 255, 255), font=font(16))
        status = f"step {step}/{self.max_steps}   distance to goal {distance:5.2f} m"
        if action is not None:
            status += f"   action {ACTION_NAMES[action]}"
        if outcome:
            status += f"   {outcome}"
        color = (120, 255, 120) if outcome == "SUCCESS" else (255, 120, 120) if outcome else (230, 230, 230)
        d.text((w - 10, 11), status, fill=color, font=font(16), anchor="ra")
        n_graph = 0 if adjacency is None else adjacency.shape[0]
        panels = [(_panel(rgb), "observation", 0, 0), (self.goal, "goal image", PANEL, 0),
                  (detections_panel(rgb, detections, num_detections, self.class_names),
                   f"detections ({num_detections})", 0, PANEL),
                  (adjacency_panel(adjacency, self.graph_capacity), f"scene graph ({n_graph} nodes)", PANEL, PANEL),
                  (self._map(step), "top-down map", 2 * PANEL, 0)]
        for p, caption, x, y in panels:
            img.paste(p, (x, HEADER + y))
            tw = font(13).getlength(caption)
            d.rectangle([x, HEADER + y, x + tw + 8, HEADER + y + 18], fill=(0, 0, 0))
            d.text((x + 4, HEADER + y + 2), caption, fill=(255, 255, 255), font=font(13))
        d.line([(2 * PANEL, HEADER), (2 * PANEL, HEADER + MAP)], fill=(20, 20, 20), width=2)
        d.line([(0, HEADER + PANEL), (2 * PANEL, HEADER + PANEL)], fill=(20, 20, 20), width=2)
        d.line([(PANEL, HEADER), (PANEL, HEADER + MAP)], fill=(20, 20, 20), width=2)
        img.paste(self._legend, (w - self._legend.width, HEADER + MAP))
        return np.asarray(img)

    def _map(self, step: int) -> Image.Image:
        if self.path is None:
            img = Image.new("RGB", (MAP, MAP), (255, 255, 255))
            ImageDraw.Draw(img).text((MAP / 2, MAP / 2), "no map", fill=(0, 0, 0), font=font(14), anchor="mm")
            return img
        return render_path(self.path, MAP, MAP, upto=min(step + 1, len(self.path.path)))


class VideoWriter:
    """Writes frames to an MP4 (H.264 via imageio-ffmpeg, streamed to disk) or a looping GIF
    (Pillow; frames are kept, palette-quantised, until ``close``), chosen by the suffix.

    ``append(frame, repeat=n)`` shows a frame for n frame times: n copies in an MP4, one GIF frame
    with n times the duration (GIF writers merge identical frames anyway)."""

    def __init__(self, path: str | Path, fps: int = 6):
        import imageio.v2 as imageio

        self.path = Path(path)
        self.fps = fps
        if self.path.suffix not in (".mp4", ".gif"):
            raise ValueError(f"video path must end in .mp4 or .gif, got {self.path}")
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._gif: list[tuple[Image.Image, int]] | None = None
        if self.path.suffix == ".gif":
            self._gif = []
        else:
            self._w = imageio.get_writer(self.path, format="FFMPEG", fps=fps, codec="libx264", quality=8,
                                         pixelformat="yuv420p", macro_block_size=16)

    def append(self, frame: np.ndarray, repeat: int = 1) -> None:
        if self._gif is not None:
            img = Image.fromarray(frame).quantize(256, method=Image.Quantize.FASTOCTREE)
            self._gif.append((img, repeat))
            return
        for _ in range(repeat):
            self._w.append_data(frame)

    def close(self) -> Path:
        if self._gif is None:
            self._w.close()
            return self.path
        if not self._gif:
            raise ValueError(f"no frames to write to {self.path}")
        frames = [f for f, _ in self._gif]
        durations = [round(1000 * n / self.fps) for _, n in self._gif]
        frames[0].save(self.path, save_all=True, append_images=frames[1:], duration=durations, loop=0,
                       disposal=1)
        self._gif = []
        return self.path


def read_video(path: str | Path) -> np.ndarray:
    """All frames of a video written by :class:`VideoWriter`, as (T, H, W, 3) uint8."""
    import imageio.v2 as imageio

    path = Path(path)
    if path.suffix == ".gif":
        return np.stack([f[..., :3] for f in imageio.mimread(path, format="GIF")])
    with imageio.get_reader(path, format="FFMPEG") as r:
        return np.stack([f for f in r])
