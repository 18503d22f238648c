"""A real learning test: configs/tiny.yaml trains for ~3 minutes on 2 CPU cores and must beat a
uniform random policy by a wide margin on the same held-out episodes.

Measured on the development machine (2 vCPU Xeon, torch 2.13 CPU, 1 thread as the config sets),
10,112 frames (79 updates), 150 held-out episodes, actions sampled for both agents:
    trained policy SR 0.347 (52/150), uniform random SR 0.120 (18/150).
The same config with ppo.lr=5e-4 reached 0.327. The whole test took 227 s (training 209 s) with
other jobs still on the machine (load ~4); fully loaded (load ~10) training took ~15 minutes.
What it learns in this budget is short: approach (1-2 FORWARD) and STOP; this checks that rewards,
GAE and the PPO update improve a real pixel policy end to end, not navigation skill.
"""

import time

import pytest

from rfsg.config import load_config
from tests.rl.helpers import REPO

EVAL_EPISODES = 150
EVAL_SEED = 10_000  # far from the training seeds (seed + i)


def held_out_episodes(env_cfg, count: int, seed: int) -> list:
    """``count`` episodes of the training distribution, drawn by one env seeded apart from training."""
    from rfsg.envs import make_vector_env

    envs = make_vector_env(env_cfg, 1, seed)
    try:
        envs.reset()
        episodes = []
        for _ in range(count):
            episodes.append(envs.get_attr("episode")[0])
            envs.reset()
        return episodes
    finally:
        envs.close()


def success_rate(cfg, agent: str, episodes, policy=None) -> float:
    import dataclasses

    from rfsg.eval.evaluate import evaluate

    ev = dataclasses.replace(cfg.eval, agent=agent, split=cfg.env.split, max_steps=cfg.env.max_steps,
                             num_envs=2, deterministic=False, out_dir=str(cfg.train.run_dir) + "/eval")
    summary, _ = evaluate(dataclasses.replace(cfg, eval=ev), policy, episodes=episodes, quiet=True)
    return summary["overall"]["sr"]


@pytest.mark.slow
def test_tiny_config_learns(tmp_path):
    from rfsg.rl.checkpoint import load_policy
    from rfsg.rl.trainer import train

    cfg = load_config(REPO / "configs/tiny.yaml", [f"train.run_dir={tmp_path / 'run'}", "train.progress=false"])
    t0 = time.time()
    latest = train(cfg)
    train_s = time.time() - t0
    policy, _ = load_policy(latest, "cpu")
    episodes = held_out_episodes(cfg.env, EVAL_EPISODES, EVAL_SEED)
    sr_policy = success_rate(cfg, "policy", episodes, policy)
    sr_random = success_rate(cfg, "random", episodes)
    print(f"\ntiny: trained {cfg.train.total_frames} frames in {train_s:.0f} s; SR policy {sr_policy:.3f}, "
          f"random {sr_random:.3f} on {EVAL_EPISODES} held-out episodes")
    assert sr_policy >= max(2 * sr_random, sr_random + 0.15), (sr_policy, sr_random)
