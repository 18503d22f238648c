"""Can the goal's view be found by turning on the spot? The episodes of ``rfsg diagnose`` traces split by
what a full turn at the start shows, beside what the agent did, written into a docs block.

    python benchmarks/view_funnel.py --row "FiLM v2=docs/data/diagnose/film_grounded_64_v2.val_easy.json.gz,..." \\
        [--row ...] [--docs docs/results.md --snippet view_funnel]

For every episode of the traces, the start pose is turned through the 12 headings that 30-degree turns
reach. At each the goal *position* is tested for being in view (field of view and line of sight,
``rfsg.envs.visibility``) and the goal's *view* for being shared (the position in view with the heading
within ``SHARED_VIEW_DEG`` of the goal view's, ``rfsg.eval.diagnose``). Episodes whose view a turn at the
start shares can be solved by recognising the goal image; the others need the agent to walk before any
frame looks like it. Per group the table gives how many episodes the agent's own frames shared the view
in from beyond the success distance (``rfsg.eval.diagnose.view_shared``, from the trace) and how many it
solved.
"""

from __future__ import annotations

import argparse
import math

import numpy as np

from rfsg.bench.docs import labelled, write_block

END = "<!-- /view_funnel -->"


def start_scan(episode_ids: list[str], split: str, version: str = "v1") -> dict[str, tuple[bool, bool]]:
    """episode id -> (a turn at the start has the goal position in view, ... shares the goal's view)."""
    from rfsg.envs.episodes import episode_set_path, load_episodes
    from rfsg.envs.imagenav import ImageNavEnv
    from rfsg.envs.visibility import sees
    from rfsg.eval.diagnose import SHARED_VIEW_DEG

    wanted = set(episode_ids)
    env = ImageNavEnv(split=split, version=version, resolution=16, seed=0, num_actions=4, detections=False)
    out = {}
    try:
        env.reset(seed=0)
        for difficulty in ("easy", "medium", "hard"):
            for ep in load_episodes(episode_set_path(f"{version}/{split}_{difficulty}")):
                if ep.episode_id not in wanted:
                    continue
                env.reset(options={"episode": ep})
                x, z, h0 = float(env.agent.pos[0]), float(env.agent.pos[2]), float(env.agent.dir)
                headings = h0 + np.radians(env.cfg.turn_angle) * np.arange(round(360 / env.cfg.turn_angle))
                in_view = np.array([sees(env._scene_walls(), (x, z), h, np.array([ep.goal_xz]), env.cfg.hfov)[0]
                                    for h in headings])
                yaw = np.abs((ep.goal_dir - headings + math.pi) % (2 * math.pi) - math.pi)
                out[ep.episode_id] = (bool(in_view.any()), bool((in_view & (yaw <= math.radians(SHARED_VIEW_DEG))).any()))
    finally:
        env.close()
    missing = wanted - set(out)
    if missing:
        raise ValueError(f"episodes not in the shipped {version} {split} sets: {sorted(missing)[:5]}")
    return out


def traces(paths: list[str]) -> tuple[str, float, list[dict]]:
    """(split, success distance, the per-episode traces of all ``paths``)."""
    from rfsg.eval.diagnose import read_report

    eps, split, success_distance = [], None, 1.0
    for p in paths:
        data = read_report(p)
        split, success_distance = data["split"], data.get("success_distance", 1.0)
        eps += data["episodes"]
    if any("heading_error" not in e or not e["heading_error"] for e in eps):
        raise ValueError(f"{paths}: traces without per-step headings (rfsg diagnose before session 8); rerun it")
    return split, success_distance, eps


def groups(eps: list[dict], scan: dict[str, tuple[bool, bool]], success_distance: float) -> list[dict]:
    from rfsg.eval.diagnose import view_shared

    def shared(e):
        return view_shared(e["in_view"], e["heading_error"], e["distance"], success_distance)

    sets = [("a turn at the start shares the goal's view", lambda e: scan[e["episode_id"]][1]),
            ("a turn at the start has only the goal position in view",
             lambda e: scan[e["episode_id"]][0] and not scan[e["episode_id"]][1]),
            ("a turn at the start has neither", lambda e: not scan[e["episode_id"]][0]),
            ("all", lambda e: True)]
    rows = []
    for name, keep in sets:
        sel = [e for e in eps if keep(e)]
        rows.append({"episodes": name, "n": len(sel), "view_shared": sum(shared(e) for e in sel),
                     "success": sum(bool(e["success"]) for e in sel)})
    return rows


def table(rows_by_agent: list[tuple[str, list[dict]]]) -> str:
    lines = ["| agent | episodes | n | the agent's frames share the goal's view from beyond the success distance | successes |",
             "|---|---|---|---|---|"]
    for label, rows in rows_by_agent:
        lines += [f"| {label} | {r['episodes']} | {r['n']} | {r['view_shared']} | {r['success']} |" for r in rows]
    return "\n".join(lines)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--row", action="append", required=True, metavar="LABEL=JSON[,JSON...]")
    p.add_argument("--docs")
    p.add_argument("--snippet", default="view_funnel")
    args = p.parse_args(argv)
    rows_by_agent = []
    for spec in args.row:
        label, paths = labelled(spec, "JSON[,JSON...]")
        split, success_distance, eps = traces(paths.split(","))
        rows_by_agent.append((label, groups(eps, start_scan([e["episode_id"] for e in eps], split), success_distance)))
    text = table(rows_by_agent)
    print(text)
    if args.docs:
        write_block(args.docs, f"<!-- view_funnel:{args.snippet} -->\n", END, text + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
