"""The shipped checkpoints: weights-only files that load with ``weights_only=True``, whose config
builds the model they hold, and whose greedy actions along a fixed trajectory are the recorded ones
(a guard against silent breakage by later model or env changes).

The trajectory is the oracle's on the first shipped v1 ``test_easy`` episode; at each step the policy
sees the observation and its own previous greedy action is recorded, while the oracle's action is
executed, so one differing action cannot change the frames that follow.
"""

import json
from pathlib import Path

import numpy as np
import pytest
import torch

REPO = Path(__file__).resolve().parents[1]
CHECKPOINTS = sorted((REPO / "rfsg/data/checkpoints").glob("*.pt"))
GUARD_STEPS = 40


def greedy_along_oracle(policy, cfg, steps: int = GUARD_STEPS) -> list[int]:
    import dataclasses

    from rfsg.envs.episodes import episode_set_path, load_episodes
    from rfsg.envs.imagenav import ImageNavEnv
    from rfsg.models.fast import FastPolicy

    episode = load_episodes(episode_set_path(f"{cfg.env.version}/test_easy"))[0]
    env = ImageNavEnv(config=dataclasses.replace(cfg.env, split="test"), episodes=[episode], seed=0)
    fast = FastPolicy(policy.eval())
    try:
        obs, _ = env.reset(seed=0)
        state = fast.initial_state(1, "cpu")
        prev, masks, greedy = torch.zeros(1, 1, dtype=torch.long), torch.zeros(1, 1), []
        for _ in range(steps):
            batch = {k: torch.as_tensor(np.asarray(v))[None] for k, v in obs.items()}
            logits, _, state = fast.forward_step(batch, state, prev, masks)
            greedy.append(int(logits.argmax(-1)))
            action = env.oracle_action()
            obs, _, terminated, truncated, _ = env.step(action)
            prev, masks = torch.tensor([[action]]), torch.ones(1, 1)
            if terminated or truncated:
                break
        return greedy
    finally:
        env.close()


def test_a_checkpoint_is_shipped():
    assert CHECKPOINTS, "rfsg/data/checkpoints/ holds no .pt"


@pytest.mark.parametrize("path", CHECKPOINTS, ids=lambda p: p.name)
def test_shipped_checkpoint_loads_weights_only_and_fits_its_config(path):
    from rfsg.config import config_from_dict
    from rfsg.models import build_policy
    from rfsg.rl.checkpoint import state_dict_mismatch

    payload = torch.load(path, weights_only=True)
    assert path.stat().st_size < 20e6
    cfg = config_from_dict(payload["config"])
    policy = build_policy(cfg, device="cpu", load_node_encoder=False)
    assert state_dict_mismatch(policy, payload["model"]) == []
    card = payload["card"]
    assert card["frames"] > 0 and card["git_revision"] and card["command"]


@pytest.mark.parametrize("path", CHECKPOINTS, ids=lambda p: p.name)
def test_shipped_checkpoint_acts_as_recorded(path):
    from rfsg.rl.checkpoint import load_policy

    torch.set_num_threads(1)
    policy, cfg = load_policy(path, "cpu")
    recorded = json.loads(path.with_suffix(".guard.json").read_text())["greedy_along_oracle"]
    got = greedy_along_oracle(policy, cfg)
    assert len(got) == len(recorded)
    same = sum(a == b for a, b in zip(got, recorded))
    assert same >= len(recorded) - 2, (got, recorded)  # an argmax tie may flip on another CPU
