"""benchmarks/stop_figures.py: its sentences count what the episodes say (own STOP or step limit, median
length, SR and its interval), and the pages hold the blocks it writes."""

import importlib.util
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
spec = importlib.util.spec_from_file_location("stop_figures", REPO / "benchmarks" / "stop_figures.py")
stop_figures = importlib.util.module_from_spec(spec)
spec.loader.exec_module(stop_figures)


def run(steps, stopped, sr=0.0, ci=(0.0, 0.1), spl=0.0, mean_steps=None):
    eps = [{"id": f"e{i}", "steps": s, "stopped": t, "success": False} for i, (s, t) in enumerate(zip(steps, stopped))]
    return {"n": len(eps), "sr": sr, "sr_ci95": list(ci), "spl": spl, "max_steps": 500, "episodes": eps,
            "mean_steps": sum(steps) / len(steps) if mean_steps is None else mean_steps}


def test_sentences_count_the_episodes():
    runs = {
        "film_test_easy": run([20, 25, 500], [True, True, False], sr=0.26),
        "film_test_easy_gate": run([30, 33, 500, 500], [True, True, False, False], sr=0.2, ci=(0.11, 0.33)),
        "film_val_easy": run([60, 79], [True, True], sr=0.26, spl=0.23),
        "film_val_easy_sample0": run([25, 25], [True, True], sr=0.1, spl=0.1),
        "film_val_easy_sample1": run([24, 26], [True, True], sr=0.2, spl=0.17),
    }
    t = stop_figures.texts(runs)
    assert t["stop_gate"] == ("SR 0.20 [0.11, 0.33] against 0.26 without the gate; its median episode goes from 25 to "
                              "266.5 steps, and 2 episodes (1 without the gate) reach the 500-step limit")
    assert t["sampled"] == ("greedy SR 0.26, SPL 0.23, mean 69.5 steps; `--sample --seed 0` SR 0.10, SPL 0.10, mean "
                            "25.0 steps; `--sample --seed 1` SR 0.20, SPL 0.17, mean 25.0 steps")


def test_pages_hold_the_blocks_and_agree():
    blocks = {}
    for name, pages in stop_figures.PAGES.items():
        for page in pages:
            text = (REPO / page).read_text()
            start = f"<!-- stop_figures:{name} -->"
            assert start in text, f"{page} has no {start} block"
            blocks.setdefault(name, set()).add(text.split(start, 1)[1].split(stop_figures.END, 1)[0])
    assert all(len(v) == 1 for v in blocks.values()), blocks  # one run wrote every copy
