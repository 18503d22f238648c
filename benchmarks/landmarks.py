"""Landmarks: how much of a goal picture can be seen from elsewhere, v0 against v1 (no learning).

On the 150 shipped ``test`` goals of each version (128 px, the stencil instance ids of the renderer):

1. **Goal views**: share with no object or painting (>= 2 px), median number of instances, median
   pixel share of instances, share passing v1's informative-goal rule (an instance >= 1% of the image).
2. **Landmarks**: per goal, ``--frames`` (200) random reachable poses in the goal's room and the rooms
   joined to it by a doorway, at least 2 m from the goal, random heading; the share of frames that
   see at least one instance (>= 2 px) that the goal image also shows. Mean over goals.
3. **Thumbnail retrieval**: for every ``--retrieval-every``-th goal (1: all 150), 20 frames within 1 m and
   45 degrees of the goal pose and 200 random reachable frames of the apartment; the goal's nearest neighbour among them by
   L2 distance on 16 x 16 grey thumbnails must be one of the 20 (or any frame meeting that rule).
   Repeated for ``--retrieval-draws`` independent draws of the frames (default 3), because one draw of
   150 goals moves by about 10 goals between draws; each draw has its own random stream.

usage: python benchmarks/landmarks.py [--frames 200] [--retrieval-every 1] [--retrieval-draws 3] [--json outputs/landmarks.json] [--docs]
  --docs  write the table into docs/envs.md between <!-- landmarks --> and <!-- /landmarks -->
"""

from __future__ import annotations

import argparse
import json
import math
import os
import time
from pathlib import Path

import numpy as np
from PIL import Image

from rfsg.bench.docs import write_block

REPO = Path(__file__).resolve().parent.parent


def thumb(rgb: np.ndarray) -> np.ndarray:
    grey = Image.fromarray(rgb).convert("L").resize((16, 16), Image.Resampling.BOX)
    return np.asarray(grey, np.float32).ravel()


def render(env, x, z, d):
    env.agent.pos, env.agent.dir = np.array([x, 0.0, z]), d
    rgb = env.render_obs()
    px = np.bincount(env.obs_fb.read_ids().ravel(), minlength=len(env._objects) + 1)[1:len(env._objects) + 1]
    return rgb, px


def retrieve(env, ep, goal_rgb, reach, rng) -> tuple[bool, float]:
    """One draw of the thumbnail check: is the goal's nearest neighbour within 1 m and 45 degrees?
    -> (that, the thumbnail distance to the nearest neighbour)."""
    gx, gz = ep.goal_xz
    g = thumb(goal_rgb)
    close = reach[np.hypot(reach[:, 0] - gx, reach[:, 1] - gz) <= 1.0]
    poses = [(*close[rng.integers(len(close))], ep.goal_dir + rng.uniform(-math.pi / 4, math.pi / 4)) for _ in range(20)]
    poses += [(*reach[rng.integers(len(reach))], rng.uniform(-math.pi, math.pi)) for _ in range(200)]
    dist = [np.linalg.norm(thumb(render(env, x, z, d)[0]) - g) for x, z, d in poses]
    x, z, d = poses[int(np.argmin(dist))]
    err = abs((d - ep.goal_dir + math.pi) % (2 * math.pi) - math.pi)
    return bool(math.hypot(x - gx, z - gz) <= 1.0 and err <= math.pi / 4), float(min(dist))


def retrieval_totals(ok: np.ndarray, blank: np.ndarray) -> dict:
    """The retrieval rows of the table from the (goals, draws) outcomes ``ok`` of the goals tried and
    ``blank`` (goals,), True where a goal view shows no object: totals over goals x draws, per draw,
    and over the blank goals."""
    ok, blank = np.asarray(ok, bool).reshape(len(blank), -1), np.asarray(blank, bool)
    draws = ok.shape[1]
    return {"retrieval": [int(ok.sum()), ok.size], "retrieval_by_draw": ok.sum(0).astype(int).tolist(),
            "retrieval_goals": len(blank), "retrieval_no_object": [int(ok[blank].sum()), int(blank.sum()) * draws]}


def measure(version: str, frames: int, seed: int = 0, retrieval_every: int = 1, retrieval_draws: int = 3,
            goals: int | None = None) -> dict:
    """The table's column for ``version`` (the first ``goals`` of the 150 test goals; None: all). Besides
    the table's rows it keeps, per goal tried, each draw's outcome (``retrieval_outcomes``) and
    nearest-neighbour thumbnail distance (``retrieval_nn_distance``)."""
    from rfsg.envs.episodes import episode_set_path, load_episodes, shipped_set_name
    from rfsg.envs.imagenav import ImageNavEnv

    env = ImageNavEnv(split="test", resolution=128, version=version)
    rng = np.random.default_rng(seed)
    draws = [np.random.default_rng([seed, 1, k]) for k in range(retrieval_draws)]
    area = 128 * 128
    eps = [e for d in ("easy", "medium", "hard") for e in load_episodes(episode_set_path(shipped_set_name(version, "test", d)))]
    eps = eps[:goals]
    counts, shares, informative, landmark = [], [], [], []
    outcomes, nn_distance, blank = [], [], []
    for k, ep in enumerate(eps):
        env.reset(options={"episode": ep})
        scene, field = env.scene, env.distance_field
        gx, gz = ep.goal_xz
        goal_rgb, goal_px = render(env, gx, gz, ep.goal_dir)
        shown = goal_px >= 2
        counts.append(int(shown.sum()))
        shares.append(float(goal_px.sum() / area))
        informative.append(bool(goal_px.max(initial=0) >= 0.01 * area))
        reach = field.space.centres[np.isfinite(field.dist)]
        room = scene.room_index(gx, gz)
        near_rooms = {room} | {d.b for d in scene.doors if d.a == room} | {d.a for d in scene.doors if d.b == room}
        rooms_of = np.array([scene.room_index(x, z) for x, z in reach])
        far = np.hypot(reach[:, 0] - gx, reach[:, 1] - gz) >= 2.0
        pool = reach[np.isin(rooms_of, list(near_rooms)) & far]
        hits = 0
        for i in rng.integers(len(pool), size=frames):
            _, px = render(env, *pool[i], rng.uniform(-math.pi, math.pi))
            hits += bool(np.any((px >= 2) & shown))
        landmark.append(hits / frames)
        if k % retrieval_every == 0:  # thumbnail nearest neighbour
            got = [retrieve(env, ep, goal_rgb, reach, r) for r in draws]
            outcomes.append([ok for ok, _ in got])
            nn_distance.append([d for _, d in got])
            blank.append(not shown.any())
    env.close()
    return {"version": version, "goals": len(eps), "frames_per_goal": frames,
            "no_object": float(np.mean(np.array(counts) == 0)), "median_objects": float(np.median(counts)),
            "median_share": float(np.median(shares)), "informative": float(np.mean(informative)),
            "landmark_frames": float(np.mean(landmark)), "landmark_goals_none": float(np.mean(np.array(landmark) == 0)),
            **retrieval_totals(np.array(outcomes, bool).reshape(len(blank), retrieval_draws), np.array(blank, bool)),
            "retrieval_outcomes": outcomes, "retrieval_nn_distance": nn_distance}


def table(rows: list[dict], meta: str) -> str:
    fmt = {"no_object": lambda r: f"{100 * r['no_object']:.1f}%", "median_objects": lambda r: f"{r['median_objects']:g}",
           "median_share": lambda r: f"{100 * r['median_share']:.1f}%", "informative": lambda r: f"{100 * r['informative']:.1f}%",
           "landmark_frames": lambda r: f"{100 * r['landmark_frames']:.1f}%",
           "landmark_goals_none": lambda r: f"{100 * r['landmark_goals_none']:.1f}%",
           "retrieval": lambda r: "{}/{} ({:.1f}%; by draw {})".format(
               *r["retrieval"], 100 * r["retrieval"][0] / max(r["retrieval"][1], 1), ", ".join(map(str, r["retrieval_by_draw"]))),
           "retrieval_no_object": lambda r: "{}/{}".format(*r["retrieval_no_object"])}
    names = {"no_object": "goal views with no object or painting", "median_objects": "median instances in a goal view",
             "median_share": "median pixel share of objects and paintings", "informative": "goal views passing the 1% rule",
             "landmark_frames": "frames (goal room + rooms through a door, >= 2 m) that see an instance of the goal view",
             "landmark_goals_none": "goals that no such frame ties to (0 of the frames)",
             "retrieval": "thumbnail NN retrieval (within 1 m, 45 deg), goals x draws",
             "retrieval_no_object": "  of those, goals showing no object"}
    lines = ["", f"| on the 150 shipped `test` goals, 128 px | {' | '.join(r['version'] for r in rows)} |",
             "|---|" + "---|" * len(rows)]
    lines += [f"| {names[k]} | {' | '.join(fmt[k](r) for r in rows)} |" for k in names]
    return "\n".join(lines + ["", meta, ""])


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--frames", type=int, default=200)
    ap.add_argument("--retrieval-draws", type=int, default=3, help="independent draws of the retrieval frames per goal")
    ap.add_argument("--retrieval-every", type=int, default=1,
                    help="thumbnail retrieval on every N-th goal (3 gives issue 12's 50 goals; 1 all 150)")
    ap.add_argument("--json", default=None)
    ap.add_argument("--docs", action="store_true")
    args = ap.parse_args(argv)
    t0 = time.time()
    rows = [measure(v, args.frames, retrieval_every=args.retrieval_every, retrieval_draws=args.retrieval_draws)
            for v in ("v0", "v1")]
    meta = (f"*Written by `benchmarks/landmarks.py` ({args.frames} frames per goal, {args.retrieval_draws} retrieval "
            f"draws, seed 0, "
            f"{time.time() - t0:.0f} s at load {os.getloadavg()[0]:.1f}).*")
    text = table(rows, meta)
    print(text)
    if args.json:
        Path(args.json).parent.mkdir(parents=True, exist_ok=True)
        Path(args.json).write_text(json.dumps(rows, indent=1))
    if args.docs:
        write_block(REPO / "docs" / "envs.md", "<!-- landmarks -->", "<!-- /landmarks -->", text)
        print("wrote docs/envs.md")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
