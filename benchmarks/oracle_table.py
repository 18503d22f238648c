"""The reference rows (oracle and random agents on every shipped split), written into the docs.

Runs ``rfsg eval --agent oracle|random --split S --num-envs 1 env.version=V`` with the default settings
on val, test and test_unseen of both benchmarks (450 episodes per agent and version), then replaces every marked snippet in the docs with the
numbers of this one run, so that README.md, docs/envs.md, docs/evaluation.md and docs/results.md
quote the same measurements. A snippet is whatever lies between ``<!-- oracle_table:NAME -->`` and
``<!-- /oracle_table -->`` (inline or over several lines).

usage: python benchmarks/oracle_table.py [--out outputs/oracle_table] [--from-json]
  --from-json  reuse the summary JSON / episode CSVs already in --out instead of running the agents
"""

from __future__ import annotations

import argparse
import json
import re
import subprocess
import sys
from pathlib import Path

AGENTS = ("random", "oracle")
VERSIONS = ("v1", "v0")
"""The default benchmark first; v0's rows stay so that its results remain comparable."""
SPLITS = ("val", "test", "test_unseen")
DIFFICULTIES = ("easy", "medium", "hard")
REPO = Path(__file__).resolve().parent.parent
DOCS = ("README.md", "docs/envs.md", "docs/evaluation.md", "docs/results.md")
SNIPPET = re.compile(r"(<!-- oracle_table:(?P<name>[a-z_]+) -->)(?P<body>.*?)(<!-- /oracle_table -->)", re.S)


def _stem(out: Path, version: str, agent: str, split: str) -> Path:
    return out / f"{version}_{agent}_{split}"


def run(out: Path) -> None:
    for version in VERSIONS:
        for agent in AGENTS:
            for split in SPLITS:
                stem = _stem(out, version, agent, split)
                cmd = [sys.executable, "-m", "rfsg", "eval", "--agent", agent, "--split", split, "--num-envs", "1",
                       "--out", str(stem), "--json", f"{stem}.json", "--csv", f"{stem}.csv", f"env.version={version}"]
                print(" ".join(cmd[1:]), flush=True)
                subprocess.run(cmd, check=True, cwd=REPO)


def load(out: Path) -> dict:
    """{(version, agent, split): (summary, rows)} from the files :func:`run` wrote."""
    from rfsg.eval.metrics import read_csv

    got = {}
    for version in VERSIONS:
        for agent in AGENTS:
            for split in SPLITS:
                stem = _stem(out, version, agent, split)
                if not Path(f"{stem}.json").is_file():
                    raise FileNotFoundError(f"{stem}.json is missing: run without --from-json first")
                got[version, agent, split] = (json.loads(Path(f"{stem}.json").read_text()), read_csv(f"{stem}.csv"))
    return got


def _cell(rate: float, ci) -> str:
    return f"{100 * rate:.1f}" + (f" [{100 * ci[0]:.1f}, {100 * ci[1]:.1f}]" if ci else "")


def _oracle_numbers(got: dict, version: str) -> dict:
    oracle = [r for split in SPLITS for r in got[version, "oracle", split][1]]
    spl = sorted(r.spl for r in oracle)
    return {"rows": oracle, "n": len(oracle), "sr": sum(r.success for r in oracle) / len(oracle),
            "spl": sum(spl) / len(spl), "median": spl[len(spl) // 2], "worst": min(oracle, key=lambda r: r.spl),
            "random_sr": max(sum(r.success for r in got[version, "random", s][1]) / len(got[version, "random", s][1])
                             for s in SPLITS),
            "random_n": sum(len(got[version, "random", s][1]) for s in SPLITS)}


def snippets(got: dict) -> dict[str, str]:
    """The text of each named snippet, all from the same run; sentences lead with the default (v1)."""
    lines = ["| benchmark | agent | split | n | SR % [95% CI] | SPL % [95% CI] | SR easy / medium / hard % | mean steps |",
             "|---|---|---|---|---|---|---|---|"]
    for version in VERSIONS:
        for agent in AGENTS:
            for split in SPLITS:
                summary, _ = got[version, agent, split]
                o, by = summary["overall"], summary["by_difficulty"]
                bins = " / ".join(f"{100 * by[d]['sr']:.0f}" for d in DIFFICULTIES if d in by)
                lines.append(f"| {version} | {agent} | {split} | {o['n']} | {_cell(o['sr'], o['sr_ci95'])} | "
                             f"{_cell(o['spl'], o['spl_ci95'])} | {bins} | {o['mean_steps']:.1f} |")
    main, other = VERSIONS
    m, v = _oracle_numbers(got, main), _oracle_numbers(got, other)
    oracle, worst = m["rows"], m["worst"]
    capped = sum(r.path_length < r.geodesic_distance for r in oracle)
    failed = [r.episode_id for r in oracle if not r.success]
    settings = got[main, "oracle", "test"][0]["settings"]
    where = (f"{settings['resolution']} px, {settings['max_steps']} steps, success "
             f"{settings['success_distance']:g} m")
    fails = f"it fails {len(failed)} ({', '.join(failed)})" if failed else "it fails none"
    sentence = (f"On all {m['n']} shipped {main} val / test / test_unseen episodes ({where}) the oracle scores SR "
                f"{m['sr']:.3f} and SPL {m['spl']:.3f} (median {m['median']:.3f}, lowest {worst.spl:.3f} on "
                f"`{worst.episode_id}`: {worst.steps} steps, {worst.path_length:.1f} m walked for a "
                f"{worst.geodesic_distance:.2f} m geodesic), {sum(r.collisions for r in oracle)} collisions; "
                f"{fails}. In {capped} of the {m['n']} episodes it walks less than the stored geodesic distance l, "
                f"so SPL is capped at 1 there: it stops up to half the success distance short of the goal, "
                f"and the grid's l runs high (docs/envs.md, Geodesic distance). On {other}'s {v['n']} episodes: "
                f"SR {v['sr']:.3f}, SPL {v['spl']:.3f} (lowest {v['worst'].spl:.3f} on `{v['worst'].episode_id}`).")
    return {
        "table": "\n" + "\n".join(lines) + "\n",
        "oracle": sentence,
        "readme": (f"{main}: SR {m['sr']:.3f}, SPL {m['spl']:.3f} (lowest {worst.spl:.3f}); {other}: SR {v['sr']:.3f}, "
                   f"SPL {v['spl']:.3f}; random agent: SR ≤ {max(m['random_sr'], v['random_sr']):.3f} "
                   f"({m['random_n'] + v['random_n']} episodes)"),
    }


def write_docs(texts: dict[str, str], root: Path = REPO, docs=DOCS) -> list[Path]:
    """Replace every marked snippet in ``docs``; an unknown snippet name is an error."""
    changed = []
    for name in docs:
        path = root / name
        old = path.read_text()

        def fill(m):
            if m["name"] not in texts:
                raise KeyError(f"{path}: unknown snippet '{m['name']}'; known: {', '.join(texts)}")
            return m[1] + texts[m["name"]] + m[4]

        new = SNIPPET.sub(fill, old)
        if new != old:
            path.write_text(new)
            changed.append(path)
    return changed


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--out", default="outputs/oracle_table", help="where the eval JSON/CSV files go")
    p.add_argument("--from-json", action="store_true", help="reuse the files in --out instead of running")
    args = p.parse_args(argv)
    out = Path(args.out)
    if not args.from_json:
        run(out)
    texts = snippets(load(out))
    print(texts["table"] + "\n" + texts["oracle"])
    for path in write_docs(texts):
        print(f"updated {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
