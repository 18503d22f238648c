"""Per-episode results, their aggregation into SR and SPL, and 95% confidence intervals.

SR is a mean of 0/1 outcomes, so its interval is the Wilson score interval (it stays inside [0, 1]
and keeps its coverage at small n and at SR near 0 or 1, where the normal interval collapses).
SPL is a mean of values in [0, 1] with a point mass at 0 (every failure), so its default interval is
the Student-t interval of the mean, clipped to [0, 1]; a seeded percentile bootstrap is the
alternative (``eval.spl_interval=bootstrap``). Both are undefined for fewer than two episodes and
are then reported as ``null``.
"""

from __future__ import annotations

import csv
import dataclasses
import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Iterable, Literal, Sequence

import numpy as np

Z_95 = 1.959963984540054
"""Two-sided 95% quantile of the standard normal."""

DIFFICULTIES = ("easy", "medium", "hard")


@dataclass
class EpisodeResult:
    """What one finished episode reports (the env's final ``info``, see docs/architecture.md)."""

    episode_id: str
    scene_id: str
    difficulty: str
    success: bool
    spl: float
    soft_spl: float
    distance_to_goal: float
    """Geodesic distance to the goal when the episode ended (m)."""
    geodesic_distance: float
    """Shortest-path length from the start (m): the l* of SPL."""
    path_length: float
    """Length of the path the agent walked (m)."""
    steps: int
    collisions: int
    stopped: bool
    """True when the agent called STOP, False when the step limit ended the episode."""

    @classmethod
    def from_info(cls, info: dict, stopped: bool) -> "EpisodeResult":
        """``info`` is the env's final info; ``stopped`` its ``terminated`` flag."""
        return cls(
            episode_id=str(info["episode_id"]),
            scene_id=str(info["scene_id"]),
            difficulty=str(info["difficulty"]),
            success=bool(info["success"]),
            spl=float(info["spl"]),
            soft_spl=float(info["soft_spl"]),
            distance_to_goal=float(info["distance_to_goal"]),
            geodesic_distance=float(info["geodesic_distance"]),
            path_length=float(info["path_length"]),
            steps=int(info["steps"]),
            collisions=int(info["collisions"]),
            stopped=bool(stopped),
        )


CSV_COLUMNS = tuple(f.name for f in dataclasses.fields(EpisodeResult))


def wilson_interval(successes: int, n: int, z: float = Z_95) -> tuple[float, float] | None:
    """Wilson score interval for a binomial proportion: centre ``(p + z²/2n) / (1 + z²/n)``,
    half-width ``z·sqrt(p(1-p)/n + z²/4n²) / (1 + z²/n)``."""
    if n < 2:
        return None
    p = successes / n
    denom = 1.0 + z * z / n
    centre = (p + z * z / (2 * n)) / denom
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / denom
    # At p = 0 or 1 one bound is exactly 0 or 1; say so rather than print float round-off.
    low = 0.0 if successes == 0 else max(0.0, centre - half)
    high = 1.0 if successes == n else min(1.0, centre + half)
    return (low, high)


def t_interval(values: Sequence[float], confidence: float = 0.95) -> tuple[float, float] | None:
    """Student-t interval of the mean, ``x̄ ± t_{n-1} · s / sqrt(n)``, clipped to [0, 1]."""
    from scipy.stats import t

    x = np.asarray(values, dtype=np.float64)
    n = len(x)
    if n < 2:
        return None
    half = t.ppf(0.5 + confidence / 2, n - 1) * x.std(ddof=1) / math.sqrt(n)
    return (max(0.0, float(x.mean() - half)), min(1.0, float(x.mean() + half)))


def bootstrap_interval(values: Sequence[float], confidence: float = 0.95, resamples: int = 10_000,
                       seed: int = 0) -> tuple[float, float] | None:
    """Percentile bootstrap of the mean: ``resamples`` draws of n values with replacement from a
    ``numpy.random.default_rng(seed)``, then the (1-c)/2 and (1+c)/2 quantiles of their means."""
    x = np.asarray(values, dtype=np.float64)
    n = len(x)
    if n < 2:
        return None
    idx = np.random.default_rng(seed).integers(0, n, size=(resamples, n))
    means = x[idx].mean(axis=1)
    lo, hi = np.quantile(means, [(1 - confidence) / 2, (1 + confidence) / 2])
    return (float(lo), float(hi))


def aggregate(results: Sequence[EpisodeResult], spl_interval: Literal["t", "bootstrap"] = "t",
              seed: int = 0) -> dict:
    """SR, SPL (and SoftSPL, steps) over ``results`` with their 95% intervals."""
    n = len(results)
    if n == 0:
        return {"n": 0, "sr": None, "sr_ci95": None, "spl": None, "spl_ci95": None,
                "soft_spl": None, "mean_steps": None}
    succ = sum(r.success for r in results)
    spl = [r.spl for r in results]
    ci = t_interval(spl) if spl_interval == "t" else bootstrap_interval(spl, seed=seed)
    return {
        "n": n,
        "sr": succ / n,
        "sr_ci95": _as_list(wilson_interval(succ, n)),
        "spl": float(np.mean(spl)),
        "spl_ci95": _as_list(ci),
        "soft_spl": float(np.mean([r.soft_spl for r in results])),
        "mean_steps": float(np.mean([r.steps for r in results])),
    }


def _as_list(ci):
    return None if ci is None else [float(ci[0]), float(ci[1])]


def summarize(results: Sequence[EpisodeResult], settings: dict, meta: dict,
              spl_interval: Literal["t", "bootstrap"] = "t", seed: int = 0) -> dict:
    """The summary JSON: ``overall``, ``by_difficulty`` (only the difficulties present), ``settings``
    (everything that changes the numbers) and ``meta`` (agent, checkpoint, split, ...)."""
    present = [d for d in DIFFICULTIES if any(r.difficulty == d for r in results)]
    present += sorted({r.difficulty for r in results} - set(DIFFICULTIES))
    return {
        "format": "rfsg-eval-summary-v1",
        **meta,
        "overall": aggregate(results, spl_interval, seed),
        "by_difficulty": {d: aggregate([r for r in results if r.difficulty == d], spl_interval, seed)
                          for d in present},
        "settings": {**settings, "sr_interval": "wilson", "spl_interval": spl_interval},
    }


def write_csv(results: Iterable[EpisodeResult], path: str | Path) -> None:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with path.open("w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=CSV_COLUMNS)
        w.writeheader()
        for r in results:
            w.writerow(dataclasses.asdict(r))


def read_csv(path: str | Path) -> list[EpisodeResult]:
    types = {f.name: f.type for f in dataclasses.fields(EpisodeResult)}
    conv = {"bool": lambda s: s == "True", "int": int, "float": float, "str": str}
    with Path(path).open(newline="") as f:
        return [EpisodeResult(**{k: conv[types[k]](v) for k, v in row.items()}) for row in csv.DictReader(f)]


def write_json(summary: dict, path: str | Path) -> None:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(summary, indent=2) + "\n")


def _pct(x) -> str:
    return "  -  " if x is None else f"{100 * x:5.1f}"


def _cell(value, ci) -> str:
    if value is None:
        return f"{'-':>19}"
    band = "[  -  ,  -  ]" if ci is None else f"[{_pct(ci[0])}, {_pct(ci[1])}]"
    return f"{_pct(value)} {band}"


def sampled_moves_mode(seed: int, temperature: float = 1.0) -> str:
    """How ``eval.sample_moves`` acts, as the eval table and ``rfsg diagnose`` both print it."""
    draws = [f"seed {seed}"] + ([f"temperature {temperature:g}"] if temperature != 1.0 else [])
    return f"greedy STOP, sampled moves ({', '.join(draws)})"


def format_settings(settings: dict) -> str:
    mode = "greedy" if settings["deterministic"] else f"sampled (seed {settings['seed']})"
    if settings.get("sample_moves"):
        mode = sampled_moves_mode(settings["seed"], settings.get("move_temperature", 1.0))
    if "stop_threshold" in settings:
        mode += f" | STOP switch threshold {settings['stop_threshold']:g}"
    return (f"success distance {settings['success_distance']:g} m | step limit {settings['max_steps']} | "
            f"actions {settings['num_actions']} ({' '.join(settings['action_set'])}) | "
            f"turn {settings['turn_angle']:g} deg | forward {settings['forward_step']:g} m | "
            f"{settings['resolution']}x{settings['resolution']} px, hfov {settings['hfov']:g} | {mode}")


def format_table(summary: dict, title: str | None = None) -> str:
    """The printed SR/SPL table (percent, with 95% intervals) plus the settings line."""
    lines = [title] if title else []
    lines.append("settings: " + format_settings(summary["settings"]))
    lines.append(f"{'difficulty':<11}{'n':>5}   {'SR % [95% CI]':<21}  {'SPL % [95% CI]':<21}")
    rows = list(summary["by_difficulty"].items()) + [("overall", summary["overall"])]
    for name, agg in rows:
        lines.append(f"{name:<11}{agg['n']:>5}   {_cell(agg['sr'], agg['sr_ci95'])}  "
                     f"{_cell(agg['spl'], agg['spl_ci95'])}")
    return "\n".join(lines)
