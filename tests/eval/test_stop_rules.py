"""benchmarks/stop_rules.py: the rules' conditions and outcomes by hand, and the replay's exactness on real
episodes: a trace replayed under "own STOP or rule" ends as a second run that applies the rule online does."""

import dataclasses
import gzip
import importlib.util
import json
from pathlib import Path

import numpy as np
import pytest

from rfsg.envs.task import STOP
from rfsg.eval.diagnose import diagnose

REPO = Path(__file__).resolve().parents[2]
spec = importlib.util.spec_from_file_location("stop_rules", REPO / "benchmarks" / "stop_rules.py")
stop_rules = importlib.util.module_from_spec(spec)
spec.loader.exec_module(stop_rules)


def test_conditions_by_hand():
    p = np.array([0.1, 0.3, 0.1, 0.25, 0.25])
    assert stop_rules.condition("p>0.2", p).tolist() == [False, True, False, True, True]
    # window means: 0.1, 0.2, 0.2, 0.175, 0.25
    assert stop_rules.condition("mean2>0.2", p).tolist() == [False, False, False, False, True]
    # steps above 0.2 among the last 3: 0, 1, 1, 2, 2
    assert stop_rules.condition("2of3>0.2", p).tolist() == [False, False, False, True, True]
    for bad in ("p<0.2", "mean>0.1", "4of3>0.1"):
        with pytest.raises(SystemExit, match="rule"):
            stop_rules.condition(bad, p)


def test_outcomes_by_hand():
    own_success = {"p_stop": [0.0, 0.3, 0.0, 0.6], "distance": [3.0, 2.0, 1.5, 0.8], "stopped": True}
    assert stop_rules.replay(own_success, None, 1.0) == "success"
    assert stop_rules.replay(own_success, "p>0.2", 1.0) == "wrong"  # fires at 2 m, before the agent's STOP
    assert stop_rules.replay(own_success, "p>0.7", 1.0) == "success"  # never fires: the agent's own STOP
    hover = {"p_stop": [0.0, 0.1, 0.15, 0.15], "distance": [3.0, 0.9, 0.5, 0.5], "stopped": False}
    assert stop_rules.replay(hover, None, 1.0) == "never"
    assert stop_rules.replay(hover, "mean2>0.12", 1.0) == "success"  # means 0, 0.05, 0.125: fires at 0.5 m


class ImageAgent:
    """P(STOP) below 0.5 and move probabilities that follow the frame's pixels: deterministic in what it sees."""

    def reset(self):
        pass

    def probs(self, obs, env):
        x = float(np.asarray(obs["rgb"], np.float64).mean()) / 255.0
        s = 0.5 * ((x * 97.0) % 1.0)
        moves = np.array([0.2 + x, 0.3, 0.25])
        return np.concatenate([[s], (1.0 - s) * moves / moves.sum()])

    def taken(self, action):
        pass


class RuleAgent(ImageAgent):
    """ImageAgent, STOPping wherever ``rule`` holds on its own P(STOP) so far, its moves' weights unchanged."""

    def __init__(self, rule):
        self.rule = rule

    def reset(self):
        self.history = []

    def probs(self, obs, env):
        p = super().probs(obs, env)
        self.history.append(p[STOP])
        if stop_rules.condition(self.rule, np.array(self.history))[-1]:
            p = p.copy()
            p[STOP] = 1.0
        return p


def test_replay_equals_the_rule_played(tmp_path):
    from rfsg.config import load_config
    from rfsg.envs.episodes import episode_set_path, load_episodes

    env_cfg = load_config(None, ["env.resolution=64", "env.num_actions=4", "env.detections=false", "env.split=val",
                                 "env.max_steps=60"]).env
    episodes = load_episodes(episode_set_path("v1/val_easy"))[:8]
    kw = dict(probe_episodes=0, seed=5, sample_moves=True)
    _, traces = diagnose(ImageAgent(), env_cfg, episodes, **kw)
    path = tmp_path / "t.json.gz"
    path.write_bytes(gzip.compress(json.dumps({"sample_moves": True, "success_distance": env_cfg.success_distance,
                                               "difficulty": "easy",
                                               "episodes": [dataclasses.asdict(t) for t in traces]}).encode()))
    loaded, sd = stop_rules.load([str(path)])
    changed = 0
    for rule in ("p>0.3", "mean3>0.2"):
        _, played = diagnose(RuleAgent(rule), env_cfg, episodes, **kw)
        for t, e, own in zip(played, loaded, traces):
            real = "success" if t.success else ("wrong" if t.stopped else "never")
            assert stop_rules.replay(e, rule, sd) == real
            changed += len(t.actions) != len(own.actions)
    assert changed >= 4  # the rules end runs the agent's own STOP did not


def test_rejects_greedy_traces(tmp_path):
    path = tmp_path / "g.json"
    path.write_text(json.dumps({"sample_moves": False, "success_distance": 1.0, "difficulty": "easy", "episodes": []}))
    with pytest.raises(SystemExit, match="sample-moves"):
        stop_rules.load([str(path)])
