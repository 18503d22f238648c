"""Vectorised ImageNav: one env per process (MiniWorld display lists collide otherwise), started with
forkserver because a fork after llvmpipe has started its threads deadlocks in glReadPixels."""

from __future__ import annotations

from pathlib import Path

from gymnasium.vector import AsyncVectorEnv, AutoresetMode

from rfsg.envs.config import EnvConfig


def _make_env(env_cfg: EnvConfig, episodes, seed: int, detector_cfg):
    from rfsg.envs.imagenav import ImageNavEnv

    env = ImageNavEnv(config=env_cfg, episodes=episodes, seed=seed)
    if detector_cfg is not None and detector_cfg.kind != "simulator":
        from rfsg.detect import wrap_env

        env = wrap_env(env, detector_cfg)
    return env


def split_episodes(episodes: list, num_envs: int) -> list[list]:
    """Round-robin split: worker i plays episodes i, i + N, i + 2N, ... in order."""
    return [episodes[i::num_envs] for i in range(num_envs)]


def make_vector_env(env_cfg: EnvConfig, num_envs: int, seed: int, *, detector_cfg=None, episodes=None) -> AsyncVectorEnv:
    """``num_envs`` ImageNav workers in ``AutoresetMode.SAME_STEP``; env i is seeded ``seed + i``.

    ``episodes`` (a list of Episode, a JSON.gz path or a shipped set name like "test_hard") are dealt round-robin to the workers, each
    playing its share in order (then again from the start). The observation returned for a finished
    env is the first of its next episode; the finished episode's metrics are in ``infos["final_info"]``."""
    from rfsg.config import ConfigError

    if num_envs < 1:
        raise ConfigError(f"num_envs must be >= 1, got {num_envs}")
    if env_cfg.backend == "habitat":  # Gibson/HM3D episodes come from env.habitat (docs/habitat.md)
        from rfsg.envs.habitat.factory import env_fns, eval_env_fns

        fns = (env_fns(env_cfg, num_envs, seed, detector_cfg=detector_cfg) if episodes is None
               else eval_env_fns(env_cfg, list(episodes), num_envs, seed, detector_cfg=detector_cfg))
    else:
        shares = [None] * num_envs
        if episodes is not None:
            if isinstance(episodes, (str, Path)):
                from rfsg.envs.episodes import episode_set_path, load_episodes

                episodes = load_episodes(episode_set_path(episodes))
            if len(episodes) < num_envs:
                raise ConfigError(f"{len(episodes)} episodes cannot be shared by {num_envs} envs; "
                                  f"use num_envs <= {len(episodes)}")
            shares = split_episodes(list(episodes), num_envs)
        fns = [_EnvFactory(env_cfg, shares[i], seed + i, detector_cfg) for i in range(num_envs)]
    return AsyncVectorEnv(fns, context="forkserver", autoreset_mode=AutoresetMode.SAME_STEP, daemon=True)


class _EnvFactory:
    """Picklable zero-argument env constructor for the worker processes."""

    def __init__(self, *args):
        self.args = args

    def __call__(self):
        return _make_env(*self.args)
