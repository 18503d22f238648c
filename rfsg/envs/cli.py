"""``rfsg episodes generate|export|inspect`` and ``rfsg bench env``. Heavy modules are imported inside the handlers."""

from __future__ import annotations

import argparse

# The shipped evaluation sets: (split, difficulty, count); all generated with seed 0.
SHIPPED = [(s, d, 50) for s in ("val", "test", "test_unseen") for d in ("easy", "medium", "hard")]


def register(sub) -> None:
    p = sub.add_parser("episodes", help="generate, export or inspect ImageNav episode files (Habitat PointNav-v1 JSON.gz)")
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
    g.add_argument("--version", choices=("v0", "v1"), default="v1",
                   help="benchmark: v1 scenes, and goals checked by rendering them (shipped under rfsg/data/episodes/v1)")
    g.set_defaults(func=_generate)

    x = esub.add_parser("export", help="write episode sets in habitat's split layout ({split}/{split}.json.gz + content/)",
                        description="Write each set as DIR/{split}/{split}.json.gz plus one DIR/{split}/content/{scene}.json.gz "
                                    "per scene, the layout habitat-lab's PointNavDatasetV1 reads with content_scenes. "
                                    "The split is named after the set (test_easy) or the file (mine.json.gz -> mine).")
    x.add_argument("sets", nargs="*", help="shipped set names (test_hard) or rfsg .json.gz files; default: every shipped set")
    x.add_argument("--habitat", required=True, metavar="DIR", help="output folder")
    x.add_argument("--split", default=None, help="split name for a single set (default: the set's name)")
    x.set_defaults(func=_export)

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
    b.add_argument("--versions", action="store_true",
                   help="first compare v0, v1 (MSAA 4 and 1) and MiniWorld-FourRooms-v0 at 128 px, single process, side by side")
    b.set_defaults(func=lambda a: __import__("rfsg.envs.bench", fromlist=["run"]).run(
        a.resolutions, a.num_envs, a.steps, a.json, a.versions) and 0)


def _generate(args) -> int:
    from rfsg.envs.episodes import EPISODE_DIR, generate_episodes, save_episodes
    from rfsg.envs.scenes import check_split

    jobs = SHIPPED if args.shipped else [(args.split, args.difficulty, args.count)]
    checker = None
    if args.version == "v1":  # v1's goal rule renders the goal view (128 px, as the shipped sets)
        from rfsg.envs.imagenav import ImageNavEnv

        checker = ImageNavEnv(version="v1", resolution=128).goal_checker
    folder = EPISODE_DIR / "v1" if args.version == "v1" else EPISODE_DIR
    for split, difficulty, count in jobs:
        check_split(split)
        # v0's shipped sets are the reference for reported results: they stay as drawn on the grid before
        # passages were bridged (issue 15, section 4; docs/envs.md); any other set uses the fixed grid.
        legacy = args.shipped and args.version == "v0" and args.seed == 0
        eps = generate_episodes(split, args.seed, count, difficulty, version=args.version, goal_ok_for=checker,
                                open_necks=not legacy)
        out = args.out if (args.out and not args.shipped) else folder / f"{split}_{difficulty or 'all'}.json.gz"
        save_episodes(eps, out)
        print(f"{out}: {len(eps)} episodes in {len({e.scene_id for e in eps})} scenes")
    return 0


def _export(args) -> int:
    from dataclasses import asdict
    from pathlib import Path

    from rfsg.envs.episodes import episode_set_path, load_episodes, shipped_episode_sets
    from rfsg.envs.habitat.datasets import write_habitat_split

    sets = args.sets or shipped_episode_sets()
    if args.split and len(sets) != 1:
        print(f"rfsg episodes export: --split names one split, but {len(sets)} sets were given")
        return 2
    for name in sets:
        try:
            path = episode_set_path(name)
            split = args.split or path.name.removesuffix(".json.gz")
            eps = load_episodes(path)
            files = write_habitat_split([asdict(e) for e in eps], args.habitat, split)
        except (FileNotFoundError, ValueError) as e:  # unknown set, or a file that is not rfsg's layout
            print(f"rfsg episodes export: {e}")
            return 2
        print(f"{files[0]}: {len(eps)} episodes in {len(files) - 1} content/ scene files")
    print(f"habitat: dataset.type=PointNav-v1 dataset.data_path={Path(args.habitat) / '{split}' / '{split}.json.gz'}")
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
