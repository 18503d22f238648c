"""The STOP figures of docs/results.md ("Why the agents stop"), measured with the shipped FiLM snapshot by
``rfsg eval``'s own code (``rfsg.eval.evaluate``, default settings: greedy, 500 steps, 2 envs) and
written into their marked blocks:

- ``stop_gate``: the FiLM snapshot on the 50 test easy episodes with and without ``model.stop_gate=true``;
- ``sampled``: the FiLM snapshot on the 50 val easy episodes, greedy and ``--sample --seed 0`` / ``1``.

A block is what lies between ``<!-- stop_figures:NAME -->`` and ``<!-- /stop_figures -->``.

usage: python benchmarks/stop_figures.py [--out outputs/stop_figures] [--from-json] [--docs]
  --from-json  reuse the runs saved in --out/runs.json instead of evaluating again
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
from pathlib import Path

from rfsg.bench.docs import write_block

REPO = Path(__file__).resolve().parent.parent
FILM = "rfsg/data/checkpoints/film_pt_il_64_v1.pt"
END = "<!-- /stop_figures -->"
PAGES = {"stop_gate": ("docs/results.md",), "sampled": ("docs/results.md",)}
RUNS = {  # name: (checkpoint, split, difficulty, seed for --sample or None, overrides)
    "film_test_easy": (FILM, "test", "easy", None, []),
    "film_test_easy_gate": (FILM, "test", "easy", None, ["model.stop_gate=true"]),
    "film_val_easy": (FILM, "val", "easy", None, []),
    "film_val_easy_sample0": (FILM, "val", "easy", 0, []),
    "film_val_easy_sample1": (FILM, "val", "easy", 1, []),
}


def evaluate_run(name: str, out: Path) -> dict:
    """One ``rfsg eval --checkpoint C --split S --difficulty D [--sample --seed N] [key=value]``: the
    summary and each episode's steps, STOP and success."""
    from rfsg.eval.evaluate import evaluate, resolve_config

    ckpt, split, difficulty, seed, overrides = RUNS[name]
    args = argparse.Namespace(checkpoint=str(REPO / ckpt), config=None, split=split, difficulty=difficulty,
                              sample=seed is not None, seed=seed, device="cpu", overrides=overrides)
    cfg, policy = resolve_config(args)
    summary, runs = evaluate(cfg, policy, checkpoint=ckpt, out=str(out / name), quiet=True)
    o = summary["overall"]
    return {"n": o["n"], "sr": o["sr"], "sr_ci95": o["sr_ci95"], "spl": o["spl"], "mean_steps": o["mean_steps"],
            "max_steps": summary["settings"]["max_steps"],
            "episodes": [{"id": r.result.episode_id, "steps": r.result.steps, "stopped": r.result.stopped,
                          "success": r.result.success} for r in runs]}


def _steps(run: dict) -> list[int]:
    return [e["steps"] for e in run["episodes"]]


def _median(run: dict) -> str:
    return f"{statistics.median(_steps(run)):g}"


def _at_limit(run: dict) -> int:
    return sum(not e["stopped"] for e in run["episodes"])


def texts(runs: dict) -> dict[str, str]:
    g, n = runs["film_test_easy_gate"], runs["film_test_easy"]
    lo, hi = g["sr_ci95"]
    gate = (f"SR {g['sr']:.2f} [{lo:.2f}, {hi:.2f}] against {n['sr']:.2f} without the gate; its median episode "
            f"goes from {_median(n)} to {_median(g)} steps, and {_at_limit(g)} episodes ({_at_limit(n)} without "
            f"the gate) reach the {g['max_steps']}-step limit")
    s0, s1, gr = runs["film_val_easy_sample0"], runs["film_val_easy_sample1"], runs["film_val_easy"]
    sampled = (f"greedy SR {gr['sr']:.2f}, SPL {gr['spl']:.2f}, mean {gr['mean_steps']:.1f} steps; `--sample --seed 0` "
               f"SR {s0['sr']:.2f}, SPL {s0['spl']:.2f}, mean {s0['mean_steps']:.1f} steps; `--sample --seed 1` SR "
               f"{s1['sr']:.2f}, SPL {s1['spl']:.2f}, mean {s1['mean_steps']:.1f} steps")
    return {"stop_gate": gate, "sampled": sampled}


def write_docs(blocks: dict[str, str], root: Path = REPO) -> list[Path]:
    written = []
    for name, text in blocks.items():
        for page in PAGES[name]:
            write_block(root / page, f"<!-- stop_figures:{name} -->", END, text)
            written.append(root / page)
    return written


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--out", default="outputs/stop_figures")
    p.add_argument("--from-json", action="store_true")
    p.add_argument("--docs", action="store_true")
    args = p.parse_args(argv)
    import torch

    torch.set_num_threads(1)
    out = Path(args.out)
    saved = out / "runs.json"
    runs = json.loads(saved.read_text()) if args.from_json else {}
    for name in RUNS:
        if name not in runs:
            runs[name] = evaluate_run(name, out)
            print(f"{name}: SR {runs[name]['sr']:.3f}, mean {runs[name]['mean_steps']:.1f} steps", flush=True)
            out.mkdir(parents=True, exist_ok=True)
            saved.write_text(json.dumps(runs, indent=1) + "\n")
    blocks = texts(runs)
    for name, text in blocks.items():
        print(f"{name}: {text}")
    if args.docs:
        for page in sorted(set(write_docs(blocks))):
            print(f"wrote {page.relative_to(REPO)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
