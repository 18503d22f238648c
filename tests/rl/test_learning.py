"""A real learning test: configs/tiny.yaml trains for ~3 minutes on 2 idle CPU cores (~15 when the
machine is loaded) and must beat a uniform random policy by a wide margin on the same 150 held-out
episodes: SR >= max(2 x random, random + 0.15). The measurement is benchmarks/learning_test.py's, which
writes the figures README.md and docs/training.md quote. What it learns in this budget is short:
approach (1-2 FORWARD) and STOP; this checks that rewards, GAE and the PPO update improve a real pixel
policy end to end, not navigation skill.
"""

import importlib.util

import pytest

from tests.rl.helpers import REPO

spec = importlib.util.spec_from_file_location("learning_test", REPO / "benchmarks" / "learning_test.py")
learning_test = importlib.util.module_from_spec(spec)
spec.loader.exec_module(learning_test)


@pytest.mark.slow
def test_tiny_config_learns(tmp_path):
    """benchmarks/learning_test.py's measurement (the one README.md and docs/training.md quote)."""
    m = learning_test.measure(tmp_path / "run")
    sr_policy, sr_random = m["policy"]["sr"], m["random"]["sr"]
    print(f"\ntiny: trained {m['frames']} frames in {m['train_s']:.0f} s; SR policy {sr_policy:.3f}, "
          f"random {sr_random:.3f} on {m['policy']['n']} held-out episodes")
    assert m["policy"]["n"] == m["random"]["n"] == learning_test.EVAL_EPISODES
    assert sr_policy >= max(2 * sr_random, sr_random + 0.15), (sr_policy, sr_random)


def test_docs_quote_one_measurement():
    """README.md's row and docs/training.md's table are written together by benchmarks/learning_test.py."""
    readme = (REPO / "README.md").read_text().split("<!-- learning_test:readme -->", 1)[1].split(learning_test.END)[0]
    training = (REPO / "docs/training.md").read_text().split("<!-- learning_test:table -->", 1)[1]
    training = training.split(learning_test.END)[0]
    sr_policy, sr_random = readme.split("SR ", 1)[1].split(" vs random ")
    sr_random = sr_random.split(" ", 1)[0]
    frames = readme.split("(", 1)[1].split(" frames", 1)[0]
    assert f"| trained policy ({frames} frames) | **{sr_policy}** (" in training
    assert f"| uniform random | {sr_random} (" in training
