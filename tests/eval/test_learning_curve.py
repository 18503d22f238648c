"""benchmarks/learning_curve.py on two real runs: a one-update training run of the tiny settings, and a
run folder holding the shipped FiLM snapshot as its checkpoint 450. Its CSV, table and docs block
must give each checkpoint's frames and wall clock from the checkpoint's counters and the SR and SPL
that ``rfsg.eval.evaluate`` measures here, in this process, on the same episodes (for the snapshot)."""

import csv
import dataclasses
import importlib.util
import shutil
from pathlib import Path

import pytest

from rfsg.config import load_config
from tests.rl.helpers import TINY_RUN

REPO = Path(__file__).resolve().parents[2]
FILM = REPO / "rfsg/data/checkpoints/film_pt_il_64_v1.pt"
spec = importlib.util.spec_from_file_location("learning_curve", REPO / "benchmarks" / "learning_curve.py")
learning_curve = importlib.util.module_from_spec(spec)
spec.loader.exec_module(learning_curve)

EPISODES, MAX_STEPS = 2, 40
"""val easy 0000 and 0001; the FiLM snapshot solves 0001 in 32 steps and not 0000: SR 0.5."""


def independent_row(ckpt: Path) -> dict:
    """SR and SPL of ``ckpt`` from ``rfsg.eval.evaluate`` on the same episodes, in this process."""
    from rfsg.eval.evaluate import evaluate
    from rfsg.rl.checkpoint import load_policy

    policy, cfg = load_policy(ckpt, "cpu")
    ev = dataclasses.replace(cfg.eval, split="val", difficulty="easy", episodes=EPISODES, max_steps=MAX_STEPS,
                             num_envs=1, out_dir=str(ckpt.parent / "eval"))
    summary, _ = evaluate(dataclasses.replace(cfg, eval=ev, device="cpu"), policy, quiet=True)
    return summary["overall"]


def test_table_and_docs_block_of_two_real_runs(tmp_path):
    from rfsg.rl.trainer import train

    tiny = tmp_path / "tiny"
    cfg = load_config(None, [*TINY_RUN, f"train.run_dir={tiny}", "env.num_actions=4", "train.total_frames=16",
                             "train.checkpoint_interval=1", "train.keep_checkpoints=1000"])
    train(cfg)
    film = tmp_path / "film"
    (film / "ckpt").mkdir(parents=True)
    shutil.copy(FILM, film / "ckpt" / "ckpt.0000450.pt")
    page = tmp_path / "page.md"
    page.write_text("before\n<!-- learning_curve:tiny -->\nstale\n<!-- /learning_curve -->\nafter\n")
    out = tmp_path / "out"
    assert learning_curve.main(["--run", f"tiny={tiny}", "--run", f"film={film}", "--split", "val",
                                "--difficulty", "easy", "--episodes", str(EPISODES), "--max-steps", str(MAX_STEPS),
                                "--out", str(out), "--docs", str(page), "--snippet", "tiny"]) == 0

    with open(out / "curve.csv") as f:
        rows = {r["run"]: r for r in csv.DictReader(f)}
    assert set(rows) == {"tiny", "film"} and rows["tiny"]["checkpoint"] == "ckpt.0000001.pt"
    # frames: 2 envs x 8 steps for the one update; the snapshot's counters say 230,400 in 2,296.8 s
    assert float(rows["tiny"]["frames"]) == 16 and float(rows["tiny"]["update"]) == 1
    assert float(rows["film"]["frames"]) == 230_400 and float(rows["film"]["wall_time_s"]) == pytest.approx(2296.8)
    want = {"film": independent_row(film / "ckpt" / "ckpt.0000450.pt")}
    o = want["film"]
    assert o["n"] == EPISODES and float(rows["film"]["episodes"]) == EPISODES == float(rows["tiny"]["episodes"])
    assert float(rows["film"]["sr"]) == pytest.approx(o["sr"]) and float(rows["film"]["spl"]) == pytest.approx(o["spl"])
    assert o["sr"] == 0.5 and 0 < o["spl"] < 0.5  # the table can tell SR from SPL
    assert float(rows["tiny"]["sr"]) == 0  # one update of a random policy: 2 episodes of 1.5-3 m, 40 steps
    film_line = (f"| film | 230k | 38 min | 0.50 [{want['film']['sr_ci95'][0]:.2f}, {want['film']['sr_ci95'][1]:.2f}] | "
                 f"{want['film']['spl']:.2f} [")
    block = page.read_text().split("<!-- learning_curve:tiny -->\n")[1].split("<!-- /learning_curve -->")[0]
    lines = block.splitlines()
    assert lines[0] == (f"val easy (first {EPISODES} episodes), greedy, {MAX_STEPS}-step limit, 95% CIs "
                        "(written by benchmarks/learning_curve.py)")
    assert lines[2:4] == ["| run | frames | wall clock | SR | SPL |", "|---|---|---|---|---|"]
    assert lines[4].startswith(film_line) and lines[5].startswith("| tiny | 0k | 0 min | 0.00 [")
    assert block == (out / "curve.md").read_text()
    assert page.read_text().startswith("before\n") and page.read_text().endswith("after\n")
    assert (out / "curve.png").stat().st_size > 0
