"""Rollout pairs: the frames an agent sees on its own training episodes, as :class:`ViewPairs` for
``pretrain.trainable: fusion`` (``pretrain.rollout_policy``).

The fit on the rendered shared-view pairs reaches its teacher's STOP AUC on held-out pairs (0.948
against 0.952), yet the fitted agent makes twice the teacher's wrong STOPs on episodes
(docs/results.md, "RFSG's fusion taught by FiLM's"): the rendered views are drawn around the goals and
uniformly over the free space, not where an agent walks, faces and stops. Here the observations are the
ones a checkpoint visits when it runs as it is evaluated (greedy STOP, sampled moves) on the episodes the
training env draws, so that the fusions are fitted where the student goes wrong (DAgger's idea, applied to
the fused maps: the teacher labels the student's states).

Each episode is one "scene" of the ViewPairs with one goal, its goal image: ``dist`` is the geodesic
distance at each frame (the env's ``distance_to_goal``), the poses are the agent's. The expert's action,
the visibility and the dense targets are not recorded (``action`` -1, ``visible`` false, cells and depth
0), so only the fusion fit, which reads the images alone, may train on them (``PretrainConfig.validate``).
"""

from __future__ import annotations

import math
import time

import numpy as np

from rfsg.rl.view_pairs import COVIS_CELL, ViewPairs


class _Episode:
    def __init__(self, goal: np.ndarray, goal_pose: tuple):
        self.goal, self.goal_pose = goal, goal_pose
        self.rgb: list[np.ndarray] = []
        self.pose: list[tuple] = []
        self.dist: list[float] = []


def record_rollout_pairs(policy, env_cfg, frames: int, num_envs: int, seed: int, device,
                         max_distance: float = math.inf) -> ViewPairs:
    """Run ``policy`` (greedy STOP at its ``stop_threshold``, sampled moves drawn with ``seed``) on
    ``num_envs`` training envs of ``env_cfg`` (env i seeded ``seed + i``) until ``frames`` observations are
    recorded; -> one ViewPairs scene per episode, the unfinished ones included, env 0's episodes first, but
    not those that never came within ``max_distance`` (geodesic m) of the goal, which no batch could draw."""
    from rfsg.envs import make_vector_env
    from rfsg.eval.agents import PolicyAgent
    from rfsg.eval.runner import agent_poses

    agent = PolicyAgent(policy, device, seed=seed, sample_moves=True)
    envs = make_vector_env(env_cfg, num_envs, seed)
    done: list[list[_Episode]] = [[] for _ in range(num_envs)]
    try:
        obs, infos = envs.reset(seed=seed)
        agent.reset(num_envs)
        current: list[_Episode | None] = [None] * num_envs
        starts = np.ones(num_envs, bool)
        recorded = 0
        while recorded < frames:
            poses = agent_poses(envs)
            if starts.any():
                episodes = envs.get_attr("episode")
                for i in np.flatnonzero(starts):
                    if current[i] is not None:
                        done[i].append(current[i])
                    ep = episodes[i]
                    current[i] = _Episode(np.array(obs["imagegoal"][i]), (*ep.goal_xz, ep.goal_dir))
            for i, ep in enumerate(current):
                if recorded < frames:
                    ep.rgb.append(np.array(obs["rgb"][i]))
                    ep.pose.append(poses[i])
                    ep.dist.append(float(infos["distance_to_goal"][i]))
                    recorded += 1
            actions = agent.act(obs, starts, envs)
            obs, _, terminated, truncated, infos = envs.step(actions)
            starts = np.logical_or(terminated, truncated)
    finally:
        envs.close()
    for i, ep in enumerate(current):
        if ep is not None and ep.rgb:
            done[i].append(ep)
    return _as_view_pairs([ep for of_env in done for ep in of_env if min(ep.dist) <= max_distance], env_cfg.resolution)


def _as_view_pairs(episodes: list[_Episode], resolution: int) -> ViewPairs:
    cells = resolution // COVIS_CELL
    starts = np.cumsum([0] + [len(ep.rgb) for ep in episodes])
    n = int(starts[-1])
    return ViewPairs(
        obs=np.stack([f for ep in episodes for f in ep.rgb]),
        obs_pose=np.array([p for ep in episodes for p in ep.pose], np.float32),
        obs_start=starts,
        goals=np.stack([ep.goal for ep in episodes]),
        goal_pose=np.array([ep.goal_pose for ep in episodes], np.float32),
        goal_scene=np.arange(len(episodes)),
        dist=np.array([d for ep in episodes for d in ep.dist], np.float32),
        action=np.full(n, -1, np.int8),
        dist_start=starts.copy(),
        visible=np.zeros(n, bool),
        obs_cells=np.zeros((n, cells, cells), np.uint8),
        goal_objects=np.zeros((len(episodes), 256), bool),
        obs_depth=np.zeros((n, cells, cells), np.float16))


def record_checkpoint_pairs(path, split: str, frames: int, num_envs: int, seed: int):
    """:func:`record_rollout_pairs` of the checkpoint at ``path`` on ``split``, under the episode rule and the
    ``pretrain.max_distance`` of its own config, on the CPU -> (pairs, policy, its config with ``env.split``
    set). What the benchmarks that measure an agent on its own episodes' frames record."""
    import dataclasses

    from rfsg.rl.checkpoint import load_policy

    policy, cfg = load_policy(path, "cpu")
    cfg = dataclasses.replace(cfg, env=dataclasses.replace(cfg.env, split=split))
    pairs = record_rollout_pairs(policy, cfg.env, frames, num_envs, seed, "cpu", cfg.pretrain.max_distance)
    return pairs, policy, cfg


def rollout_pairs(cfg, cache) -> ViewPairs:
    """The rollout pairs of ``cfg.pretrain.rollout_policy``, from the cache file in ``cache`` named by the
    checkpoint's bytes and everything else that changes them, else recorded now."""
    import dataclasses
    import hashlib
    import json
    from pathlib import Path

    from rfsg.config import resolve_device
    from rfsg.rl.checkpoint import load_policy

    pc = cfg.pretrain
    path = Path(pc.rollout_policy)
    digest = hashlib.sha1(path.read_bytes())
    what = {"env": dataclasses.asdict(cfg.env), "frames": pc.rollout_frames, "envs": pc.rollout_envs, "seed": cfg.seed,
            "max_distance": pc.max_distance,
            "fields": list(ViewPairs.__dataclass_fields__)}
    digest.update(json.dumps(what, sort_keys=True, default=str).encode())
    file = Path(cache) / f"rollouts_{pc.rollout_frames}_{digest.hexdigest()[:10]}.npz"
    if file.is_file():
        return ViewPairs.load(file)
    device = resolve_device(cfg.device)
    policy, _ = load_policy(path, device)
    t0 = time.time()
    pairs = record_rollout_pairs(policy, cfg.env, pc.rollout_frames, pc.rollout_envs, cfg.seed, device, pc.max_distance)
    pairs.save(file)
    print(f"recorded {len(pairs.obs)} frames of {len(pairs.goals)} train episodes of {path} in {time.time() - t0:.0f} s "
          f"-> {file}", flush=True)
    return pairs
