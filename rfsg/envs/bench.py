"""Environment throughput: steps per second of ImageNav, one process and vectorised, at 64 and 128 px.

Every step renders the RGB frame and the detection id pass and looks up the geodesic distance;
episode resets (new scenes every ``scene_repeat`` episodes) are included as they occur.
"""

from __future__ import annotations

import json
import os
import platform
import time
from pathlib import Path

import numpy as np

from rfsg.envs.config import EnvConfig

# FORWARD, LEFT, RIGHT with a bias to move, as an exploring agent would; no STOP so episodes run long.
_ACTIONS = np.array([1, 1, 1, 2, 3])


def bench_single(resolution: int, steps: int, seed: int = 0, version: str = "v1", msaa: int = 0,
                 detections: bool = True) -> dict:
    from rfsg.envs.imagenav import ImageNavEnv

    env = ImageNavEnv(config=EnvConfig(resolution=resolution, version=version, msaa=msaa, detections=detections), seed=seed)
    env.reset()
    actions = np.random.default_rng(seed).choice(_ACTIONS, size=steps + 50)
    for a in actions[:50]:  # warm up caches
        env.step(a)
    resets = 0
    t0, c0 = time.perf_counter(), time.process_time()
    for a in actions[50:]:
        _, _, term, trunc, _ = env.step(a)
        if term or trunc:
            env.reset()
            resets += 1
    dt, cpu = time.perf_counter() - t0, time.process_time() - c0
    t1 = time.perf_counter()
    for _ in range(20):
        env.reset()
    reset_ms = (time.perf_counter() - t1) / 20 * 1e3
    env.close()
    return {"mode": "single", "version": version, "msaa": msaa, "detections": detections, "resolution": resolution,
            "num_envs": 1, "steps": steps,
            "steps_per_s": round(steps / dt, 1), "ms_per_step": round(dt / steps * 1e3, 3),
            # CPU time of all the process's threads (llvmpipe renders in its own): the speed an idle
            # core would give, when other work shares the machine.
            "cpu_ms_per_step": round(cpu / steps * 1e3, 3), "steps_per_cpu_s": round(steps / cpu, 1),
            "reset_ms": round(reset_ms, 1), "resets": resets}


def bench_fourrooms(resolution: int, steps: int, seed: int = 0) -> dict:
    """MiniWorld's own ``MiniWorld-FourRooms-v0`` at the same resolution (its step renders the observation)."""
    import contextlib
    import io

    import gymnasium as gym

    from rfsg.envs._gl import import_miniworld

    import_miniworld()
    with contextlib.redirect_stdout(io.StringIO()):
        env = gym.make("MiniWorld-FourRooms-v0", obs_width=resolution, obs_height=resolution).unwrapped
    env.reset(seed=seed)
    actions = np.random.default_rng(seed).choice([2, 2, 2, 0, 1], size=steps + 50)  # forward-biased, as above
    for a in actions[:50]:
        env.step(a)
    t0, c0 = time.perf_counter(), time.process_time()
    for a in actions[50:]:
        _, _, term, trunc, _ = env.step(a)
        if term or trunc:
            env.reset()
    dt, cpu = time.perf_counter() - t0, time.process_time() - c0
    env.close()
    return {"mode": "fourrooms", "resolution": resolution, "steps": steps, "steps_per_s": round(steps / dt, 1),
            "ms_per_step": round(dt / steps * 1e3, 3), "cpu_ms_per_step": round(cpu / steps * 1e3, 3)}


def compare(resolution: int = 128, steps: int = 500, rounds: int = 3) -> list[dict]:
    """v0, v1 (MSAA 4 and 1, v1 also without detections) and MiniWorld-FourRooms-v0 side by side:
    ``rounds`` interleaved rounds in one process, fresh envs each time (they share the display lists),
    best round of each reported."""
    settings = [("fourrooms", None, None, True), ("v0", "v0", 4, True), ("v1 msaa4", "v1", 4, True),
                ("v0 msaa1", "v0", 1, True), ("v1", "v1", 1, True), ("v1 no det", "v1", 1, False)]
    best: dict[str, dict] = {}
    for _ in range(rounds):
        for name, version, msaa, det in settings:
            rec = (bench_fourrooms(resolution, steps) if version is None
                   else bench_single(resolution, steps, 0, version, msaa, det))
            if name not in best or rec["steps_per_s"] > best[name]["steps_per_s"]:
                best[name] = dict(rec, setting=name)
    base = best["fourrooms"]["steps_per_s"]
    for name, rec in best.items():
        rec["ratio_to_fourrooms"] = round(rec["steps_per_s"] / base, 3)
        print(f"{name:10s} {resolution}px: {rec['steps_per_s']:7.1f} steps/s  {rec['ms_per_step']:.2f} ms/step "
              f"{rec['cpu_ms_per_step']:.2f} ms CPU/step  x{rec['ratio_to_fourrooms']:.2f} FourRooms", flush=True)
    return list(best.values())


def bench_vector(resolution: int, num_envs: int, steps: int, seed: int = 0) -> dict:
    from rfsg.envs.vector import make_vector_env

    envs = make_vector_env(EnvConfig(resolution=resolution), num_envs, seed)
    envs.reset()
    rng = np.random.default_rng(seed)
    for _ in range(20):
        envs.step(rng.choice(_ACTIONS, size=num_envs))
    t0 = time.perf_counter()
    for _ in range(steps):
        envs.step(rng.choice(_ACTIONS, size=num_envs))
    dt = time.perf_counter() - t0
    envs.close()
    return {"mode": "vector", "resolution": resolution, "num_envs": num_envs, "steps": steps * num_envs,
            "steps_per_s": round(steps * num_envs / dt, 1), "ms_per_step": round(dt / (steps * num_envs) * 1e3, 3)}


def run(resolutions=(64, 128), num_envs=(1, 2, 4), steps: int = 1000, json_path: str | None = None,
        versions: bool = False) -> list[dict]:
    records = compare(128, max(steps // 2, 100)) if versions else []
    for res in resolutions:
        rec = bench_single(res, steps)
        print(f"single  {res:4d}px  1 env : {rec['steps_per_s']:7.1f} steps/s  ({rec['ms_per_step']:.2f} ms/step, "
              f"{rec['cpu_ms_per_step']:.2f} ms CPU/step, reset {rec['reset_ms']} ms)", flush=True)
        records.append(rec)
        for n in num_envs:
            if n < 2:
                continue
            rec = bench_vector(res, n, max(steps // n, 50))
            print(f"vector  {res:4d}px  {n} envs: {rec['steps_per_s']:7.1f} steps/s", flush=True)
            records.append(rec)
    if json_path:
        meta = {"machine": platform.machine(), "cpus": os.cpu_count(), "load_avg_1min": round(os.getloadavg()[0], 2),
                "python": platform.python_version()}
        for r in records:
            r.update(meta)
        Path(json_path).parent.mkdir(parents=True, exist_ok=True)
        Path(json_path).write_text(json.dumps(records, indent=1))
        print(f"wrote {json_path}")
    return records
