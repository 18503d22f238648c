"""``rfsg eval`` end to end: config, episodes, agent, run, then the CSV, JSON, table, videos and maps."""

from __future__ import annotations

import dataclasses
import time
from pathlib import Path

from rfsg.config import Config, ConfigError, config_from_dict, config_to_dict, load_config, parse_overrides
from rfsg.config import _merge
from rfsg.eval.metrics import DIFFICULTIES, format_table, summarize, write_csv, write_json

ACTION_SET = ("STOP", "MOVE_FORWARD", "TURN_LEFT", "TURN_RIGHT", "MOVE_BACKWARD")


def resolve_config(args):
    """The Config and (for the policy agent) the policy: the checkpoint's own config (so the env
    matches what the policy was trained on) or ``--config``, then the flags, then ``key=value``."""
    from rfsg.config import resolve_device

    flags: dict = {"eval": {}}
    for name, key in (("split", "split"), ("difficulty", "difficulty"), ("episodes", "episodes"),
                      ("episodes_file", "episodes_file"), ("num_envs", "num_envs"), ("agent", "agent"),
                      ("video_format", "video_format")):
        if getattr(args, name, None) is not None:
            flags["eval"][key] = getattr(args, name)
    if getattr(args, "video", False):
        flags["eval"]["video"] = True
    if getattr(args, "maps", False):
        flags["eval"]["maps"] = True
    if getattr(args, "sample", False):
        flags["eval"]["deterministic"] = False
    if getattr(args, "sample_moves", False):
        flags["eval"]["sample_moves"] = True
    if getattr(args, "seed", None) is not None:
        flags["seed"] = args.seed
    if getattr(args, "device", None):
        flags["device"] = args.device
    extra = _merge(flags, parse_overrides(getattr(args, "overrides", []) or []))
    agent = extra["eval"].get("agent")
    policy = None
    if args.checkpoint:
        if args.config:
            raise ConfigError("--config and --checkpoint: the checkpoint carries its own config; change "
                              "evaluation settings with key=value overrides instead")
        if agent is None:
            extra["eval"]["agent"] = agent = "policy"
        from rfsg.eval.agents import load_policy

        # The device is this run's (default auto), not the one the checkpoint was trained on.
        device = resolve_device(extra.get("device", Config().device))
        policy, ckpt_cfg = load_policy(args.checkpoint, device)
        # Keep the checkpoint's model and env; the run's own eval section and flags apply on top.
        data = config_to_dict(ckpt_cfg)
        data["eval"] = config_to_dict(Config())["eval"]
        data["device"] = str(device)
        cfg = config_from_dict(_merge(data, extra))
        # The gate and the switch only read the supervision head the checkpoint has, so they can be switched here.
        policy.stop_gate = cfg.model.stop_gate
        policy.stop_switch, policy.stop_threshold = cfg.model.stop_switch, cfg.model.stop_threshold
        if cfg.model.graph_zero:
            if policy.encoder.scene_graph is None:
                raise ConfigError("'model.graph_zero' zeroes the scene graph's output, and this checkpoint "
                                  "has no scene graph (model.scene_graph=false)")
            policy.encoder.scene_graph.zero_output = True
        if agent != "policy":
            policy = None
    else:
        if agent in (None, "policy"):
            raise ConfigError("--agent policy needs --checkpoint PATH (or use --agent oracle / --agent random)")
        cfg = load_config(args.config, [])
        cfg = config_from_dict(_merge(config_to_dict(cfg), extra))
    return cfg, policy


def settings_of(cfg: Config) -> dict:
    """Every setting that changes SR/SPL, stored with every result (``cfg`` from :func:`run_config`)."""
    e = cfg.env
    return {
        "backend": e.backend,
        "split": e.split,
        **({"episodes_file": cfg.eval.episodes_file} if cfg.eval.episodes_file else {}),
        "success_distance": e.success_distance,
        "max_steps": e.max_steps,
        "num_actions": e.num_actions,
        "action_set": list(ACTION_SET[: e.num_actions]),
        "turn_angle": e.turn_angle,
        "forward_step": e.forward_step,
        "resolution": e.resolution,
        "hfov": e.hfov,
        **({"allow_sliding": e.habitat.allow_sliding} if e.backend == "habitat" else {}),
        "detector": cfg.detector.kind,
        "deterministic": cfg.eval.deterministic,
        "sample_moves": cfg.eval.sample_moves,
        **({"move_temperature": cfg.eval.move_temperature} if cfg.eval.move_temperature != 1.0 else {}),
        **({"stop_threshold": cfg.model.stop_threshold} if cfg.model.stop_switch else {}),
        "seed": cfg.seed,
    }


def select_episodes(cfg: Config) -> list:
    """The fixed episodes of ``eval.split`` for ``eval.difficulty``, the first ``eval.episodes`` of
    each difficulty, in file order."""
    from rfsg.envs.episodes import episode_set_path, load_episodes, shipped_set_name

    if cfg.env.backend == "habitat":  # Gibson/HM3D episode files (docs/habitat.md)
        from rfsg.envs.habitat.factory import eval_episodes

        return eval_episodes(run_config(cfg).env, cfg.eval.split, cfg.eval.difficulty, cfg.eval.episodes)
    wanted = DIFFICULTIES if cfg.eval.difficulty == "all" else (cfg.eval.difficulty,)
    if cfg.eval.episodes_file:
        return _episodes_of_file(cfg.eval.episodes_file, wanted, cfg.eval.episodes)
    chosen = []
    for d in wanted:
        of_d = load_episodes(episode_set_path(shipped_set_name(cfg.env.version, cfg.eval.split, d)))
        chosen += of_d if cfg.eval.episodes is None else of_d[: cfg.eval.episodes]
    return chosen


def _episodes_of_file(path: str, wanted, limit: int | None) -> list:
    """The episodes of an rfsg file whose ``info.difficulty`` is in ``wanted`` (a file without
    difficulties counts as all of them), the first ``limit`` of each, in file order."""
    from rfsg.envs.episodes import load_episodes
    from rfsg.envs.habitat.datasets import is_official_episode_file

    if not Path(path).is_file():
        raise ConfigError(f"--episodes-file {path}: no such file")
    if is_official_episode_file(path):
        raise ConfigError(f"--episodes-file {path} is an official habitat episode file (its scenes are not "
                          "MiniWorld scenes); evaluate it with env.backend=habitat (docs/habitat.md)")
    counts: dict[str, int] = {}
    chosen = []
    for ep in load_episodes(path):
        d = ep.info.get("difficulty")
        if d in DIFFICULTIES and d not in wanted:
            continue
        counts[d] = counts.get(d, 0) + 1
        if limit is None or counts[d] <= limit:
            chosen.append(ep)
    if not chosen:
        raise ConfigError(f"--episodes-file {path} has no {'/'.join(wanted)} episodes")
    return chosen


def run_config(cfg: Config) -> Config:
    """The config the envs run with: ``eval.max_steps`` and ``eval.split`` replace the env's, and on
    the habitat backend ``eval.episodes_file`` replaces ``env.habitat.data_path``."""
    env = dataclasses.replace(cfg.env, max_steps=cfg.eval.max_steps, split=cfg.eval.split)
    if cfg.eval.episodes_file and env.backend == "habitat":
        env = dataclasses.replace(env, habitat=dataclasses.replace(env.habitat, data_path=cfg.eval.episodes_file))
    return dataclasses.replace(cfg, env=env)


def make_eval_envs(cfg: Config, episodes: list):
    """``rfsg.envs.make_vector_env`` with ``min(eval.num_envs, len(episodes))`` workers over
    ``episodes``: env i plays episodes i, i + K, ... in order (``rfsg.eval.runner.shares``)."""
    from rfsg.envs import make_vector_env

    return make_vector_env(run_config(cfg).env, max(1, min(cfg.eval.num_envs, len(episodes))), cfg.seed,
                           detector_cfg=cfg.detector, episodes=episodes)


def evaluate(cfg: Config, policy=None, *, checkpoint: str | None = None, out: str | None = None,
             json_path: str | None = None, csv_path: str | None = None, title: str | None = None,
             quiet: bool = False, envs=None, episodes: list | None = None) -> tuple[dict, list]:
    """Run ``cfg.eval.agent`` on the selected episodes and write everything; returns the summary
    and the per-episode runs (``rfsg.eval.runner.EpisodeRun``). ``envs`` (from
    :func:`make_eval_envs` over the same ``episodes``) is reused instead of starting new processes."""
    from rfsg.config import resolve_device
    from rfsg.envs.scenes import CLASSES_V1 as CLASSES  # v0's classes plus v1's painting
    from rfsg.eval.agents import make_agent
    from rfsg.eval.recording import EpisodeRecorder, write_path_grid
    from rfsg.eval.runner import run_episodes

    ec = cfg.eval
    if (ec.video or ec.maps) and cfg.env.backend != "miniworld":
        raise ConfigError("--video and --maps draw the MiniWorld floor plans (rfsg.envs.maps); with "
                          f"env.backend={cfg.env.backend} run without them")
    rc = run_config(cfg)
    source = Path(ec.episodes_file).name.removesuffix(".json.gz") if ec.episodes_file else ec.split
    out_dir = Path(out or Path(ec.out_dir) / f"{ec.agent}-{source}-{ec.difficulty}")
    agent = make_agent(ec.agent, cfg, resolve_device(cfg.device), policy)
    episodes = select_episodes(cfg) if episodes is None else episodes
    factory = None
    if ec.video:
        def factory(index, first_obs):
            if ec.max_videos is not None and index >= ec.max_videos:
                return None
            return EpisodeRecorder(episodes[index], first_obs, rc, out_dir / "videos", agent.name, CLASSES)
    if not quiet:
        print(f"rfsg eval: {ec.agent} agent on {len(episodes)} {source} episodes ({ec.difficulty}), "
              f"{min(ec.num_envs, len(episodes))} envs", flush=True)
    t0 = time.time()
    own = envs is None
    envs = make_eval_envs(cfg, episodes) if own else envs
    from tqdm import tqdm

    bar = tqdm(total=len(episodes), unit="episode", disable=quiet, leave=False)
    successes = []

    def progress(run):
        successes.append(run.result.success)
        bar.set_postfix_str(f"SR {100 * sum(successes) / len(successes):.0f}%")
        bar.update(1)

    try:
        runs = run_episodes(agent, rc, episodes, envs, record_paths=ec.maps, recorder_factory=factory,
                            progress=progress)
    finally:
        bar.close()
        if own:
            envs.close()
    elapsed = time.time() - t0
    results = [r.result for r in runs]
    meta = {"agent": ec.agent, "checkpoint": checkpoint, "split": ec.split, "episodes_file": ec.episodes_file,
            "difficulty": ec.difficulty,
            "num_envs": envs.num_envs, "wall_time_s": round(elapsed, 2)}
    summary = summarize(results, settings_of(rc), meta, ec.spl_interval, cfg.seed)
    csv_path = Path(csv_path or out_dir / "episodes.csv")
    json_path = Path(json_path or out_dir / "summary.json")
    write_csv(results, csv_path)
    write_json(summary, json_path)
    written = [csv_path, json_path]
    if ec.maps:
        written.append(write_path_grid(runs, episodes, out_dir / "maps.png", ec.max_map_panels))
    written += [r.video for r in runs if r.video]
    if not quiet:
        head = title or f"{ec.agent} agent" + (f" {checkpoint}" if checkpoint else "")
        print(format_table(summary, f"{head} | {f'episodes {ec.episodes_file}' if ec.episodes_file else f'split {ec.split}'} | {elapsed:.1f} s"))
        shown = ", ".join(str(p) for p in written[:4])
        print(f"wrote {shown}" + (f" and {len(written) - 4} more videos" if len(written) > 4 else ""))
    return summary, runs
