"""Per-worker env factories for ``make_vector_env(env.backend=habitat)``.

Each env gets its own disjoint share of the split's scenes (habitat-baselines' round-robin), across
the envs of this process and across DD-PPO workers (``RANK``/``WORLD_SIZE`` from torchrun), so one
GPU process never loads every scene.
"""

from __future__ import annotations

import functools
import os
from pathlib import Path

from rfsg.envs.habitat.datasets import ALL_SCENES, content_scenes_in, has_content_dir, load_habitat_episodes
from rfsg.envs.habitat.settings import disk_split, habitat_section, split_scenes


def episode_file(env_cfg, split: str) -> Path:
    hab = habitat_section(env_cfg)
    name = disk_split(split, hab.split_names)
    return Path(hab.data_path.format(split=name))


def scenes_of_split(env_cfg, split: str) -> list[str]:
    """Scene names of ``split`` that ``env.habitat.content_scenes`` selects, read from the episode files."""
    path = episode_file(env_cfg, split)
    if not path.is_file():
        from rfsg.config import ConfigError

        raise ConfigError(
            f"habitat episode file {path} not found (env.habitat.data_path with split {split!r}); "
            "download the episodes as in docs/habitat.md or set env.habitat.data_path")
    if has_content_dir(path):
        scenes = content_scenes_in(path)
    else:
        scenes = load_habitat_episodes(path, dataset_type=habitat_section(env_cfg).dataset_type).scenes
    wanted = habitat_section(env_cfg).content_scenes
    return scenes if ALL_SCENES in wanted else [s for s in scenes if s in set(wanted)]


def worker_scenes(scenes: list[str], num_envs: int, env_index: int, environ=os.environ) -> list[str]:
    rank, world = int(environ.get("RANK", 0)), int(environ.get("WORLD_SIZE", 1))
    return split_scenes(scenes, world * num_envs, rank * num_envs + env_index)


def make_env(env_cfg, *, seed: int, split: str, content_scenes: list[str], detector_cfg=None, episodes=None):
    """Top-level (picklable for forkserver workers): build one HabitatImageNavEnv."""
    from rfsg.envs.habitat.env import HabitatImageNavEnv

    detector, semantic = None, False
    if detector_cfg is not None:
        if detector_cfg.kind == "simulator":
            semantic = True
        else:
            from rfsg.detect import build_detector

            detector = build_detector(detector_cfg, max_detections=int(env_cfg.max_detections))
    return HabitatImageNavEnv(env_cfg, seed=seed, split=split, content_scenes=content_scenes,
                              detector=detector, semantic=semantic, episodes=episodes)


def env_fns(env_cfg, num_envs: int, seed: int, *, detector_cfg=None, split: str | None = None,
            environ=os.environ) -> list:
    """One factory per env; env i is seeded with seed + i."""
    split = split or env_cfg.split
    scenes = scenes_of_split(env_cfg, split)
    return [
        functools.partial(make_env, env_cfg, seed=seed + i, split=split,
                          content_scenes=worker_scenes(scenes, num_envs, i, environ), detector_cfg=detector_cfg)
        for i in range(num_envs)
    ]


def eval_episodes(env_cfg, split: str, difficulty: str = "all", limit: int | None = None) -> list:
    """The episodes of ``split`` (file order, ``content_scenes`` applied) of one difficulty or all;
    ``limit`` keeps the first N. The difficulty is the episode's own, else the split's suffix."""
    from rfsg.envs.habitat.adapter import difficulty_of

    hab = habitat_section(env_cfg)
    dataset = load_habitat_episodes(episode_file(env_cfg, split), dataset_type=hab.dataset_type,
                                    content_scenes=hab.content_scenes, scenes_dir=hab.scenes_dir)
    chosen = [e for e in dataset.episodes if difficulty == "all" or difficulty_of(e.info, split) == difficulty]
    return chosen if limit is None else chosen[:limit]


def eval_env_fns(env_cfg, episodes: list, num_envs: int, seed: int, *, detector_cfg=None, split: str | None = None) -> list:
    """Env i plays ``episodes[i::k]`` in order (``rfsg.eval.runner``'s shares), loading only their scenes."""
    split = split or env_cfg.split
    k = max(1, min(num_envs, len(episodes)))
    fns = []
    for i in range(k):
        share = episodes[i::k]
        scenes = sorted({e.content_scene or e.scene for e in share})
        fns.append(functools.partial(make_env, env_cfg, seed=seed + i, split=split, content_scenes=scenes,
                                     detector_cfg=detector_cfg, episodes=share))
    return fns

