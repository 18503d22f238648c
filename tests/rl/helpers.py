"""Shared settings of the training tests."""

import os
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]

# A few-second training run on real MiniWorld envs: 2 envs, 8-step rollouts, 64 px, one thread.
TINY_RUN = [
    "env.resolution=64", "env.max_rooms=2", "env.min_goal_distance=1.0", "env.max_goal_distance=3.0",
    "env.max_steps=6", "env.detections=false", "train.num_envs=2", "ppo.num_steps=8", "ppo.num_mini_batch=2",
    "train.num_threads=1", "train.progress=false", "train.log_interval=1",
]

# rfsg pretrain on two v1 train scenes at 64 px, small enough to render in a few seconds.
PRETRAIN_TINY = [
    "env.version=v1", "env.resolution=64", "env.num_actions=4", "env.detections=false", "model.fusion=film",
    "model.scene_graph=false", "model.distill=false", "model.supervision=true", "train.num_threads=1",
    "pretrain.scenes=2", "pretrain.val_scenes=1", "pretrain.goals_per_scene=3", "pretrain.near_per_goal=3",
    "pretrain.far_per_scene=8", "pretrain.batch_goals=4", "pretrain.obs_per_goal=4", "pretrain.eval_batches=2",
    "pretrain.warmup_steps=1",
]


def python_env() -> dict:
    """Environment for training subprocesses: one thread each, the repo importable."""
    return {**os.environ, "OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1",
            "PYTHONPATH": os.pathsep.join([str(REPO), os.environ.get("PYTHONPATH", "")])}
