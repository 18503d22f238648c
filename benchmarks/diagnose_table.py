"""The ``rfsg diagnose`` figures of several agents as one markdown table, optionally written into a
docs block (``rfsg.bench.docs.write_block``), so that docs/results.md quotes the command's output.

    python benchmarks/diagnose_table.py --row "FiLM snapshot=runs/d/film_val_easy.json,runs/d/film_val_medium.json" \\
        --docs docs/results.md --snippet diagnose

Each row is LABEL=JSON[,JSON...]: the ``--json`` files of ``rfsg diagnose`` (or gzipped, ``.json.gz``:
docs/data/diagnose/ keeps the ones the docs quote). Several files of one agent
(e.g. easy and medium) are pooled by recomputing the figures from their per-episode traces, so a
pooled row equals one run over all those episodes.
"""

from __future__ import annotations

import argparse
import math

from rfsg.bench.docs import labelled, write_block
from rfsg.eval.diagnose import EpisodeTrace, read_report, summarize, verdict

HEADER = ("| agent | episodes | SR [95% CI] | SPL | funnel: in view (view shared) → ≤ 1 m → stopped | wrong STOPs (median m) | at step limit | "
          "AUC of P(STOP) for ≤ 1 m | "
          "STOPs after FORWARD | R² P(STOP): FORWARD count / FORWARDs in a row / turns in a row / distance | P(STOP) goal pose, 1 F / 12 F / 1 turn | "
          "P(STOP) after 30 steps: goal / start view | agreement: all / goal in view | stuck |\n"
          "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")


_GROUP = ("cells visited | re-entries | closest approach (m) | steps within 1 m | of all those steps, at the goal view | "
          "P(STOP) at the goal view")
SEARCH_HEADER = (f"| agent | at the step limit (of them at the goal view) | {_GROUP} | successes | {_GROUP} |\n"
                 "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")


def pooled(paths: list[str]) -> dict:
    """The figures over the episodes of all ``paths`` (the goal-pose probes averaged by episode count)."""
    traces, probes, success_distance = [], [], None
    for p in paths:
        data = read_report(p)
        known = EpisodeTrace.__dataclass_fields__  # files of older versions may hold derived fields too
        traces += [EpisodeTrace(**{k: v for k, v in t.items() if k in known}) for t in data["episodes"]]
        gp = data["figures"].get("goal_pose")
        if gp:
            probes.append(gp)
        success_distance = data.get("success_distance", 1.0)
    figures = summarize(traces, [], success_distance)
    if probes:
        n = sum(g["episodes"] for g in probes)

        def avg(get):
            vals = [(get(g), g["episodes"]) for g in probes if not math.isnan(get(g))]
            return sum(v * k for v, k in vals) / sum(k for _, k in vals) if vals else math.nan

        figures["goal_pose"] = {
            "episodes": n,
            "after_forwards": {k: avg(lambda g, k=k: g["after_forwards"][k]) for k in probes[0]["after_forwards"]},
            "after_turns": {k: avg(lambda g, k=k: g["after_turns"][k]) for k in probes[0]["after_turns"]},
            "own_steps": probes[0]["own_steps"],
            "after_own_steps_goal_view": avg(lambda g: g["after_own_steps_goal_view"]),
            "after_own_steps_start_view": avg(lambda g: g["after_own_steps_start_view"]),
        }
        figures["verdict"] = verdict(figures)
    return figures


def row(label: str, f: dict) -> str:
    fun, ws, r2, ag, gp = f["funnel"], f["wrong_stops"], f["p_stop_r2"], f["agreement"], f.get("goal_pose")
    probe = (f"{gp['after_forwards']['1']:.3f} / {gp['after_forwards']['12']:.3f} / {gp['after_turns']['1']:.3f}"
             if gp else "–")
    own = f"{gp['after_own_steps_goal_view']:.3f} / {gp['after_own_steps_start_view']:.3f}" if gp else "–"
    ci = f["sr_ci95"]
    sr = f"{f['sr']:.2f}" + (f" [{ci[0]:.2f}, {ci[1]:.2f}]" if ci else "")
    shared = f" ({fun['view_shared']})" if "view_shared" in fun else ""
    return (f"| {label} | {f['episodes']} | {sr} | {f['spl']:.2f} | {fun['goal_seen']}{shared} → "
            f"{fun['within_success_distance']} → {fun['stopped_there']} | {ws['count']} ({ws['median_distance']:.1f}) | "
            f"{f['step_limit']} | {f['p_stop_auc_near']:.2f} | "
            f"{f['stops']['after_forward']}/{f['stops']['count']} | {r2['forward_count']:.2f} / {r2['forward_run']:.2f} / "
            f"{r2['turn_run']:.2f} / {r2['distance']:.2f} | {probe} | {own} | {ag['all']:.2f} / {ag['goal_in_view']:.2f} | {f['stuck']['count']} |")


def search_row(label: str, f: dict) -> str:
    """The search figures (medians; ``rfsg.eval.diagnose.CELL_M`` cells; the share at the goal view pooled over the
    steps within 1 m; P(STOP) a mean over the steps at the goal view): step-limit episodes (with how many stood at
    the goal view), then successes."""
    se = f.get("search")
    if se is None:
        return f"| {label} |" + " – |" * 14

    def pct(v):
        return "–" if math.isnan(v) else f"{v:.0%}"

    def cells(g, count):
        if not g["episodes"]:
            return f"{count} | – | – | – | – | – | –"
        p = g["p_stop_at_goal_view"]
        return (f"{count} | {g['median_cells']:.0f} | {pct(g['median_reentry_share'])} | {g['median_closest_m']:.2f} | "
                f"{g['median_steps_near']:.0f} | {pct(g['goal_view_share_near'])} | {'–' if math.isnan(p) else f'{p:.2f}'}")

    limit, won = se["step_limit"], se["successes"]
    count = f"{limit['episodes']} ({limit['at_goal_view']})"
    return f"| {label} | {cells(limit, count)} | {cells(won, won['episodes'])} |"


def table(rows: list[tuple[str, list[str]]], verdicts_only: bool = False, search: bool = False) -> tuple[str, list[tuple[str, dict]]]:
    figures = [(label, pooled(paths)) for label, paths in rows]
    if search:
        return "\n".join([SEARCH_HEADER] + [search_row(label, f) for label, f in figures]), figures
    lines = [] if verdicts_only else [HEADER] + [row(label, f) for label, f in figures]
    lines += [f"- **{label}**: {f['verdict']}" for label, f in figures]
    return "\n".join(lines), figures


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--row", action="append", required=True, metavar="LABEL=JSON[,JSON...]")
    ap.add_argument("--docs", help="write the table into this page's diagnose_table:SNIPPET block")
    ap.add_argument("--snippet", default="diagnose")
    ap.add_argument("--verdicts", action="store_true", help="only the one-line verdicts (the README's status)")
    ap.add_argument("--search", action="store_true",
                    help="the search figures instead: cells visited, re-entries and closest approach, medians "
                         "over the episodes at the step limit and over the successes")
    args = ap.parse_args(argv)
    rows = []
    for spec in args.row:
        label, paths = labelled(spec, "JSON[,JSON...]")
        rows.append((label, paths.split(",")))
    text, _ = table(rows, args.verdicts, args.search)
    print(text)
    if args.docs:
        write_block(args.docs, f"<!-- diagnose_table:{args.snippet} -->\n", "<!-- /diagnose_table -->", text + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
