"""benchmarks/switch_ensemble.py: the STOP it replays with the agent's own switch logit is the agent's own STOP
on every frame of a real walk, the second agent's logit is that agent's switch on the same frames, and the
operating-point shift and the runs' outcomes by hand."""

import dataclasses
import importlib.util
import math
from pathlib import Path

import numpy as np
import pytest
import torch

from rfsg.envs.vector import _make_env

REPO = Path(__file__).resolve().parents[2]
spec = importlib.util.spec_from_file_location("switch_ensemble", REPO / "benchmarks" / "switch_ensemble.py")
switch_ensemble = importlib.util.module_from_spec(spec)
spec.loader.exec_module(switch_ensemble)
RFSG, FILM = (str(REPO / "rfsg/data/checkpoints" / n) for n in ("rfsg_ppo_64_v3.pt", "film_ppo_64_v1.pt"))


@pytest.fixture(scope="module")
def walks():
    torch.set_num_threads(1)
    agent, film, again = (switch_ensemble.Switch(c) for c in (RFSG, FILM, RFSG))
    cfg = agent.cfg
    out = {}
    for name, second in (("film", film), ("self", again)):
        env = _make_env(dataclasses.replace(cfg.env, split="train", supervision=True, max_steps=50), None, 7,
                        cfg.detector)
        env.reset(seed=7)
        rows = switch_ensemble.walk(agent, second, env, 2, torch.Generator().manual_seed(7))
        env.close()
        out[name] = {**rows, "success_distance": np.float64(1.0), "threshold": np.float64(cfg.model.stop_threshold)}
    return out


def test_replayed_own_stop_is_the_agents_and_the_second_switch_is_its_own(walks):
    d = walks["film"]
    assert len(d["run"]) == 100 and set(d["run"]) == {0, 1}
    np.testing.assert_array_equal(switch_ensemble.fires(d, d["z_agent"]), d["own_stop"])
    assert d["own_stop"].any() and not d["own_stop"].all()  # near starts at the goal: both cases occur
    # the same agent as the second reads the same logits; FiLM's differ but agree in the main
    np.testing.assert_allclose(walks["self"]["z_second"], walks["self"]["z_agent"], atol=1e-4)
    np.testing.assert_array_equal(walks["self"]["distance"], d["distance"])  # the walk is the agent's alone
    assert np.abs(d["z_second"] - d["z_agent"]).max() > 0.1
    assert np.corrcoef(d["z_agent"], d["z_second"])[0, 1] > 0.5


def test_shift_and_outcomes_by_hand():
    t = 0.5
    d = {"threshold": np.float64(t), "move_max": np.full(6, 0.5), "view": np.array([0, 0, 0, 0, 1, 1], bool),
         "run": np.array([0, 0, 0, 1, 1, 1]), "distance": np.array([3.0, 2.0, 1.5, 2.0, 0.9, 0.2]),
         "success_distance": np.float64(1.0)}
    z = np.array([-3.0, -1.0, 0.0, -2.0, 1.0, 2.0])
    # STOP where z > log(move_max) = -0.69 at threshold 0.5
    np.testing.assert_array_equal(switch_ensemble.fires(d, z), [False, False, True, False, True, True])
    shift = switch_ensemble.shift_to_rate(d, z, 0.25)  # one of the four negatives above the shifted cut
    assert (switch_ensemble.fires(d, z + shift)[~d["view"]]).sum() == 1
    assert shift == pytest.approx(-(np.quantile(z[:4] - math.log(0.5), 0.75)))
    assert switch_ensemble.outcomes(d, switch_ensemble.fires(d, z)) == ["wrong", "success"]
    assert switch_ensemble.outcomes(d, np.zeros(6, bool)) == ["never", "never"]
