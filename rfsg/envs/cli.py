"""``rfsg episodes generate|inspect`` and ``rfsg bench env``. Heavy modules are imported inside the handlers."""

from __future__ import annotations

import argparse

# The shipped evaluation sets: (split, difficulty, count); all generated with seed 0.
SHIPPED = [(s, d, 50) for s in ("val", "test", "test_unseen") for d in ("easy", "medium", "hard")]


def register(sub) -> None:
    p = sub.add_parser("episodes", help="generate or inspect ImageNav episode files (Habitat-style JSON.gz)")
    esub = p.add_subparsers(dest="episodes_cmd", metavar="CMD")
    p.set_defaults(func=lambda args: p.print_help() or 2)

    g = esub.add_parser("generate", help="deterministic episodes from (split, seed)",
                        formatter_class=argparse.ArgumentDefaultsHelpFormatter,
                        description="Write episodes that are a pure function of (split, seed, difficulty, count). "
                                    "--shipped regenerates every set shipped in rfsg/data/episodes.")
    g.add_argument("--split", default="test", help="train, val, test or test_unseen")
    g.add_argument("--difficulty", default=None, help="easy [1.5,3) m, medium [3,5) m, hard [5,10] m; default all (1.5-10 m)")
    g.add_argument("--count", type=int, default=50)
    g.add_argument("--seed", type=int, default=0)
    g.add_argument("--out", help="output .json.gz (default rfsg/data/episodes/<split>_<difficulty>.json.gz)")
    g.add_argument("--shipped", action="store_true", help="regenerate all shipped sets (val/test/test_unseen x easy/medium/hard)")
    g.set_defaults(func=_generate)

    i = esub.add_parser("inspect", help="summarise an episode file; optionally draw one episode's map")
    i.add_argument("path", help="a .json.gz file or a shipped set name such as test_hard")
    i.add_argument("--map", help="write the top-down map of episode --index to this PNG")
    i.add_argument("--index", type=int, default=0)
    i.set_defaults(func=_inspect)


def register_bench(bench_sub) -> None:
    b = bench_sub.add_parser("env", help="env steps/s, single-process and vectorised, at 64 and 128 px",
                             formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    b.add_argument("--json", help="write one record per setting (resolution, num_envs, steps_per_s)")
    b.add_argument("--steps", type=int, default=1000)
    b.add_argument("--resolutions", type=int, nargs="+", default=[64, 128])
    b.add_argument("--num-envs", type=int, nargs="+", default=[1, 2, 4])
    b.set_defaults(func=lambda a: __import__("rfsg.envs.bench", fromlist=["run"]).run(
        a.resolutions, a.num_envs, a.steps, a.json) and 0)


def _generate(args) -> int:
    from rfsg.envs.episodes import EPISODE_DIR, generate_episodes, save_episodes
    from rfsg.envs.scenes import check_split

    jobs = SHIPPED if args.shipped else [(args.split, args.difficulty, args.count)]
    for split, difficulty, count in jobs:
        check_split(split)
        eps = generate_episodes(split, args.seed, count, difficulty)
        out = args.out if (args.out and not args.shipped) else EPISODE_DIR / f"{split}_{difficulty or 'all'}.json.gz"
        save_episodes(eps, out)
        print(f"{out}: {len(eps)} episodes in {len({e.scene_id for e in eps})} scenes")
    return 0


def _inspect(args) -> int:
    import numpy as np

    from rfsg.envs.episodes import episode_set_path, load_episodes
    from rfsg.envs.habitat.datasets import is_official_episode_file

    if is_official_episode_file(args.path):  # Habitat PointNav-v1 / ImageNav-v1 (docs/habitat.md)
        from rfsg.envs.habitat.cli import inspect_official

        return inspect_official(args.path)
    path = episode_set_path(args.path)
    eps = load_episodes(path)
    d = np.array([e.info["geodesic_distance"] for e in eps])
    print(f"{path}: {len(eps)} episodes, {len({e.scene_id for e in eps})} scenes")
    for name in sorted({e.info.get("difficulty", "none") for e in eps}):
        sel = np.array([e.info.get("difficulty", "none") == name for e in eps])
        print(f"  {name:7s} {sel.sum():4d} episodes, geodesic {d[sel].min():.2f}-{d[sel].max():.2f} m (mean {d[sel].mean():.2f})")
    if args.map:
        from rfsg.envs.maps import render_topdown, save_png

        ep = eps[args.index]
        print(f"map of {ep.episode_id} ({ep.scene_id}) -> {save_png(render_topdown(ep.scene_id, episode=ep), args.map)}")
    return 0
