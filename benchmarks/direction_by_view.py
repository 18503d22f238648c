"""Which "goal in view" pairs share a view: the direction target of ``rfsg pretrain`` broken down by what
the two images have in common (issue 22 item 4's target of 0.8).

    python benchmarks/direction_by_view.py --pairs runs/pairs_v1_64_shared_view/pairs_val_40_b421908fa7.npz \\
        --checkpoint "in view=runs/pretrain_film_64_dense_snapshot/ckpt/latest.pt" [--checkpoint LABEL=CKPT ...] \\
        [--json OUT.json] [--docs docs/results.md --snippet direction_by_view]

The direction target (left / ahead / right of the goal *position*, ``rfsg.rl.pretrain.direction_class``)
is asked for on the pairs whose goal position is in the observation's field of view with a clear line of
sight (``ViewPairs.visible``). That is where the goal camera stands, not what it shows: the goal image
may look back at the observer, or across the room. For every such pair of a rendered cache this reports

- how much the two images share: the relative yaw |Δyaw| between the two cameras, and whether an
  object in view in the goal image covers a cell of the observation (the co-visibility target);
- for each ``--checkpoint``, the held-out direction accuracy of its supervision head, beside the
  wrong-goal-image control (another scene's goal, as ``evaluate_pairs`` swaps) and the majority rate,
  per |Δyaw| bucket and for the pairs with a co-visible object.

Where the images share nothing, nothing in them says where the goal position lies, so the accuracy
there bounds what any encoder can reach on that share of the pairs.
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

import numpy as np

from rfsg.bench.docs import labelled, write_block

END = "<!-- /direction_by_view -->"
BUCKETS = ((0, 30), (30, 60), (60, 90), (90, 180))
"""|Δyaw| bins, degrees."""


def visible_pairs(pairs, success_distance: float = 1.0) -> dict[str, np.ndarray]:
    """Every (goal, observation) pair with the goal position in view: goal id, observation row, the
    true direction class, |Δyaw| in degrees and whether an object of the goal view is co-visible."""
    import torch

    from rfsg.rl.pretrain import direction_class

    out = {k: [] for k in ("goal", "row", "cls", "dyaw", "covis")}
    for g in range(len(pairs.goals)):
        s = pairs.goal_scene[g]
        d = pairs.distances(g)
        seen = pairs.visible[pairs.dist_start[g]:pairs.dist_start[g + 1]] & np.isfinite(d)
        rows = np.flatnonzero(seen) + pairs.obs_start[s]
        if not len(rows):
            continue
        lab = pairs.labels(g, rows, success_distance)
        yaw = pairs.goal_pose[g, 2] - pairs.obs_pose[rows, 2]
        cells = pairs.obs_cells[rows]
        out["goal"].append(np.full(len(rows), g))
        out["row"].append(rows)
        out["cls"].append(direction_class(torch.from_numpy(lab[:, 1]), torch.from_numpy(lab[:, 2])).numpy())
        out["dyaw"].append(np.degrees(np.abs(np.arctan2(np.sin(yaw), np.cos(yaw)))))
        out["covis"].append(((cells > 0) & pairs.goal_objects[g][cells]).any(axis=(1, 2)))
    return {k: np.concatenate(v) for k, v in out.items()}


def predicted_classes(policy, pairs, v: dict[str, np.ndarray], device, wrong: bool) -> np.ndarray:
    """The direction class of the supervision head's position estimate for every pair of ``v``; with
    ``wrong`` each goal image is swapped for another scene's (``_wrong_goals``)."""
    import torch

    from rfsg.rl.pretrain import _wrong_goals, direction_class, pair_predictions

    out = np.empty(len(v["row"]), np.int64)
    with torch.no_grad():
        for g in np.unique(v["goal"]):
            idx = np.flatnonzero(v["goal"] == g)
            shown = _wrong_goals(pairs, np.array([g])) if wrong else np.array([g])
            sup, *_ = pair_predictions(policy, pairs, shown, v["row"][idx], device)
            sup = sup.float().cpu()
            out[idx] = direction_class(sup[:, 1], sup[:, 2]).numpy()
    return out


def breakdown(v: dict[str, np.ndarray], guesses: dict[str, tuple[np.ndarray, np.ndarray]]) -> list[dict]:
    """Per group of pairs: its size and share, its co-visible share, the majority rate, and for each
    ``label: (guess, wrong-goal guess)`` the two accuracies."""
    groups = [(f"relative yaw {lo}–{hi}°", (v["dyaw"] >= lo) & (v["dyaw"] < hi if hi < 180 else v["dyaw"] <= hi))
              for lo, hi in BUCKETS]
    groups += [("an object of the goal view co-visible", v["covis"]), ("all pairs with the goal position in view",
                                                                       np.ones(len(v["cls"]), bool))]
    rows = []
    for name, sel in groups:
        n = int(sel.sum())
        r = {"pairs": name, "n": n, "share": n / len(sel),
             "majority": float(np.bincount(v["cls"][sel], minlength=3).max() / max(n, 1)),
             "covis_share": float(v["covis"][sel].mean()) if n else math.nan}
        r["accuracy"] = {label: [float((g[sel] == v["cls"][sel]).mean()) if n else math.nan,
                                 float((w[sel] == v["cls"][sel]).mean()) if n else math.nan]
                         for label, (g, w) in guesses.items()}
        rows.append(r)
    return rows


def table(rows: list[dict], source: str) -> str:
    labels = list(rows[0]["accuracy"])
    head = "| pairs | n | share | an object co-visible | majority rate |" + "".join(
        f" direction accuracy (wrong goal): {label} |" for label in labels)
    lines = [f"{source}\n", head, "|---" * (head.count("|") - 1) + "|"]
    for r in rows:
        cells = f"| {r['pairs']} | {r['n']} | {r['share']:.2f} | {r['covis_share']:.2f} | {r['majority']:.3f} |"
        cells += "".join(f" {a:.3f} ({w:.3f}) |" for a, w in (r["accuracy"][label] for label in labels))
        lines.append(cells)
    return "\n".join(lines)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--pairs", required=True, help="a ViewPairs cache (.npz) written by rfsg pretrain")
    p.add_argument("--checkpoint", action="append", default=[], metavar="LABEL=CKPT",
                   help="a checkpoint with the supervision head: its direction accuracy per group (repeatable)")
    p.add_argument("--success-distance", type=float, default=1.0)
    p.add_argument("--json")
    p.add_argument("--docs")
    p.add_argument("--snippet", default="direction_by_view")
    args = p.parse_args(argv)

    from rfsg.rl.pretrain import ViewPairs

    pairs = ViewPairs.load(args.pairs)
    v = visible_pairs(pairs, args.success_distance)
    guesses = {}
    source = f"`{Path(args.pairs).name}`: the pairs with the goal position in view"
    for spec in args.checkpoint:
        import torch

        from rfsg.rl.checkpoint import load_policy

        label, path = labelled(spec, "CKPT")
        torch.set_num_threads(1)
        policy, _ = load_policy(path, "cpu")
        guesses[label] = (predicted_classes(policy, pairs, v, "cpu", wrong=False),
                          predicted_classes(policy, pairs, v, "cpu", wrong=True))
        source += f"; {label}: the supervision head of `{path}`"
    rows = breakdown(v, guesses)
    text = table(rows, source + " (written by benchmarks/direction_by_view.py)")
    print(text)
    print(f"|Δyaw| quartiles: {np.percentile(v['dyaw'], [25, 50, 75]).round(1).tolist()} degrees")
    if args.json:
        Path(args.json).write_text(json.dumps({"pairs": args.pairs, "checkpoints": args.checkpoint, "rows": rows,
                                               "dyaw_quartiles": np.percentile(v["dyaw"], [25, 50, 75]).tolist()},
                                              indent=1))
    if args.docs:
        write_block(args.docs, f"<!-- direction_by_view:{args.snippet} -->\n", END, text + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
