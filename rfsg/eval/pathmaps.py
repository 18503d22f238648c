"""Paths drawn on top-down maps, and the PNG grid of them (the paper's "ground-truth map" figure).

A map is an RGB image of the scene seen from above plus the pixel coordinates of the walked path
(``rfsg.envs.maps`` renders the image and converts world positions to its pixels). Drawing happens
after scaling, so line widths and markers look the same on every map.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from typing import Sequence

import numpy as np
from PIL import Image, ImageDraw, ImageFont

PATH_COLOR = (30, 90, 255)
"""The walked path is blue, as in the paper's figure."""
START_COLOR = (20, 170, 60)
GOAL_COLOR = (230, 40, 40)
SUCCESS_COLOR = (20, 150, 50)
FAIL_COLOR = (200, 40, 40)


@lru_cache(maxsize=8)
def font(size: int) -> ImageFont.FreeTypeFont:
    return ImageFont.load_default(size=size)


@dataclass
class EpisodePath:
    """One episode on its map: ``path`` is (T, 2) map pixels (u right, v down), ``headings`` (T,)
    radians in the same frame (0 = +u, positive towards +v)."""

    map_image: np.ndarray
    path: np.ndarray
    headings: np.ndarray
    goal: tuple[float, float]
    title: str = ""
    success: bool | None = None


def window(points: np.ndarray, image_shape, margin: float, min_side: float) -> tuple[int, int, int, int]:
    """A square crop ``(u0, v0, u1, v1)`` of an image of ``image_shape`` around ``points`` (N, 2)
    with ``margin`` pixels on each side and at least ``min_side`` wide, clipped to the image."""
    h, w = image_shape[:2]
    lo, hi = points.min(0) - margin, points.max(0) + margin
    centre, side = (lo + hi) / 2, max(min_side, float((hi - lo).max()))
    u0, v0 = np.clip(centre - side / 2, 0, None)
    u1, v1 = min(w, u0 + side), min(h, v0 + side)
    u0, v0 = max(0, u1 - side), max(0, v1 - side)
    return int(u0), int(v0), int(np.ceil(u1)), int(np.ceil(v1))


def crop(ep: EpisodePath, win: tuple[int, int, int, int]) -> EpisodePath:
    """``ep`` seen through the crop ``win`` of its map."""
    u0, v0, u1, v1 = win
    return EpisodePath(ep.map_image[v0:v1, u0:u1], ep.path - (u0, v0), ep.headings,
                       (ep.goal[0] - u0, ep.goal[1] - v0), ep.title, ep.success)


def fit(image: np.ndarray, width: int, height: int,
        background=(255, 255, 255)) -> tuple[Image.Image, float, tuple[int, int]]:
    """Scale ``image`` to fit ``width`` x ``height`` keeping its aspect; returns the letterboxed
    image, the scale and the (u, v) offset of the scaled image inside it."""
    h, w = image.shape[:2]
    s = min(width / w, height / h)
    nw, nh = max(1, round(w * s)), max(1, round(h * s))
    canvas = Image.new("RGB", (width, height), background)
    off = ((width - nw) // 2, (height - nh) // 2)
    canvas.paste(Image.fromarray(image).resize((nw, nh), Image.BILINEAR), off)
    return canvas, s, off


def draw_path(draw: ImageDraw.ImageDraw, path_px: np.ndarray, goal_px, heading: float | None,
              width: int = 3) -> None:
    """Path (blue), start (green disc), goal (white disc, red ring and dot) and, if given, the agent as a
    triangle pointing along ``heading``; all coordinates already in canvas pixels."""
    gx, gy = goal_px
    r = max(4, width + 3)
    draw.ellipse([gx - r - 3, gy - r - 3, gx + r + 3, gy + r + 3], fill=(255, 255, 255), outline=GOAL_COLOR, width=3)
    draw.ellipse([gx - 3, gy - 3, gx + 3, gy + 3], fill=GOAL_COLOR)
    if len(path_px) == 0:
        return
    pts = [tuple(map(float, p)) for p in path_px]
    if len(pts) > 1:
        draw.line(pts, fill=PATH_COLOR, width=width, joint="curve")
    sx, sy = pts[0]
    draw.ellipse([sx - r, sy - r, sx + r, sy + r], fill=START_COLOR, outline=(255, 255, 255))
    if heading is not None:
        ax, ay = pts[-1]
        L = r + 5
        tip = (ax + L * np.cos(heading), ay + L * np.sin(heading))
        left = (ax + 0.6 * L * np.cos(heading + 2.4), ay + 0.6 * L * np.sin(heading + 2.4))
        right = (ax + 0.6 * L * np.cos(heading - 2.4), ay + 0.6 * L * np.sin(heading - 2.4))
        draw.polygon([tip, left, right], fill=(255, 160, 0), outline=(0, 0, 0))


def render_path(ep: EpisodePath, width: int, height: int, upto: int | None = None,
                agent: bool = True) -> Image.Image:
    """``ep`` drawn on its map scaled into ``width`` x ``height`` (the first ``upto`` points)."""
    canvas, s, (ou, ov) = fit(ep.map_image, width, height)
    n = len(ep.path) if upto is None else upto
    pts = np.asarray(ep.path[:n], dtype=np.float64) * s + (ou, ov)
    goal = (ep.goal[0] * s + ou, ep.goal[1] * s + ov)
    heading = float(ep.headings[n - 1]) if agent and n > 0 else None
    draw_path(ImageDraw.Draw(canvas), pts, goal, heading, width=max(2, round(width / 110)))
    return canvas


def legend(width: int, dark: bool = False) -> Image.Image:
    """One line explaining the path markers, on white (or on the video's dark background)."""
    bg, fg = ((20, 20, 20), (230, 230, 230)) if dark else ((255, 255, 255), (0, 0, 0))
    img = Image.new("RGB", (width, 24), bg)
    d = ImageDraw.Draw(img)
    f = font(13)
    x = 8
    d.line([(x, 12), (x + 24, 12)], fill=PATH_COLOR, width=3)
    d.text((x + 30, 5), "path walked", fill=fg, font=f)
    x += 130
    d.ellipse([x, 6, x + 12, 18], fill=START_COLOR)
    d.text((x + 18, 5), "start", fill=fg, font=f)
    x += 70
    d.ellipse([x, 4, x + 16, 20], fill=(255, 255, 255), outline=GOAL_COLOR, width=2)
    d.ellipse([x + 5, 9, x + 11, 15], fill=GOAL_COLOR)
    d.text((x + 22, 5), "goal", fill=fg, font=f)
    x += 65
    d.polygon([(x + 14, 12), (x, 5), (x, 19)], fill=(255, 160, 0), outline=(0, 0, 0))
    d.text((x + 20, 5), "agent", fill=fg, font=f)
    return img


def path_grid(episodes: Sequence[EpisodePath], cols: int = 4, cell: int = 300) -> np.ndarray:
    """A grid of maps, one per episode, each titled and framed green (success) or red (failure)."""
    if not episodes:
        raise ValueError("path_grid needs at least one episode")
    cols = min(cols, len(episodes))
    rows = -(-len(episodes) // cols)
    title_h, pad = 22, 8
    W = cols * (cell + pad) + pad
    H = rows * (cell + title_h + pad) + pad + 30
    grid = Image.new("RGB", (W, H), (255, 255, 255))
    d = ImageDraw.Draw(grid)
    for i, ep in enumerate(episodes):
        r, c = divmod(i, cols)
        x, y = pad + c * (cell + pad), pad + r * (cell + title_h + pad)
        color = (0, 0, 0) if ep.success is None else (SUCCESS_COLOR if ep.success else FAIL_COLOR)
        d.text((x + 2, y + 3), ep.title, fill=color, font=font(14))
        grid.paste(render_path(ep, cell, cell), (x, y + title_h))
        d.rectangle([x - 1, y + title_h - 1, x + cell, y + title_h + cell], outline=color, width=2)
    grid.paste(legend(min(W, 400)), (pad, H - 28))
    return np.asarray(grid)
