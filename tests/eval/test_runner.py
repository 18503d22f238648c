"""rfsg eval on real MiniWorld episodes (the shipped test set, 64 px): reference agents, the CLI's
files, and the Navigator taking the same actions as the evaluation."""

import csv
import dataclasses
import json

import numpy as np
import pytest
import torch
from PIL import Image

from rfsg.eval.agents import OracleAgent, PolicyAgent, RandomAgent, load_policy
from rfsg.eval.evaluate import make_eval_envs, run_config, select_episodes
from rfsg.eval.metrics import CSV_COLUMNS
from rfsg.eval.runner import run_episodes
from rfsg.eval.video import FRAME_SIZE, read_video


@pytest.fixture(scope="module")
def setup(random_checkpoint):
    """The random policy's config (64 px), one episode per difficulty, and 2 envs over them."""
    policy, cfg = load_policy(random_checkpoint, torch.device("cpu"))
    cfg = dataclasses.replace(cfg, eval=dataclasses.replace(cfg.eval, split="test", episodes=1, num_envs=2,
                                                            max_steps=60))
    episodes = select_episodes(cfg)
    envs = make_eval_envs(cfg, episodes)
    yield policy, cfg, episodes, envs
    envs.close()


def test_oracle_high_random_low(setup):
    _, cfg, episodes, envs = setup
    rc = run_config(cfg)
    oracle = run_episodes(OracleAgent(), rc, episodes, envs, record_paths=True)
    assert [r.result.episode_id for r in oracle] == [e.episode_id for e in episodes]
    assert [r.result.difficulty for r in oracle] == ["easy", "medium", "hard"]
    assert sum(r.result.success for r in oracle) >= 2
    for r in oracle:
        assert len(r.actions) == r.result.steps and len(r.poses) == r.result.steps + 1
        # The recorded path is as long as the env's path_length, and starts at the episode start.
        walked = np.linalg.norm(np.diff(r.poses[:, :2], axis=0), axis=1).sum()
        assert walked == pytest.approx(r.result.path_length, abs=1e-6)
    for r, e in zip(oracle, episodes):
        assert r.poses[0, :2] == pytest.approx(e.start_xz)
    random = run_episodes(RandomAgent(cfg.env.num_actions, seed=0), rc, episodes, envs)
    assert sum(r.result.success for r in random) == 0  # every start is >= 1.5 m from the goal
    assert all(r.result.stopped or r.result.steps == 60 for r in random)


def test_navigator_actions_equal_eval_actions(setup, random_checkpoint):
    from rfsg import Navigator
    from rfsg.envs.imagenav import ImageNavEnv

    policy, cfg, episodes, envs = setup
    runs = run_episodes(PolicyAgent(policy, torch.device("cpu")), run_config(cfg), episodes, envs)
    nav = Navigator.from_checkpoint(random_checkpoint, device="cpu")
    env = ImageNavEnv(config=run_config(cfg).env, episodes=[episodes[1]])
    try:
        obs, _ = env.reset(seed=cfg.seed)
        nav.reset(obs["imagegoal"])
        actions, done = [], False
        while not done:
            n = int(obs["num_detections"][0])
            actions.append(nav.act(obs["rgb"], obs["detections"][:n]))
            obs, _, terminated, truncated, _ = env.step(actions[-1])
            done = terminated or truncated
    finally:
        env.close()
    assert len(actions) > 1 and actions == runs[1].actions


def test_eval_fast_step_equals_reference_act(setup):
    """rfsg eval acts through FastPolicy (goal side once per episode); on the same real episodes
    (scene graph on, 2 envs, staggered episode starts) it takes exactly the actions of the reference
    ``RFSGPolicy.act``, the test oracle, and gets the same results."""
    from types import SimpleNamespace

    from rfsg.models.fast import FastPolicy

    policy, cfg, _, _ = setup
    cfg = dataclasses.replace(cfg, eval=dataclasses.replace(cfg.eval, episodes=3))
    episodes = select_episodes(cfg)
    rc = run_config(cfg)
    agent = PolicyAgent(policy, torch.device("cpu"))
    assert isinstance(agent.policy, FastPolicy)
    policy.eval()
    reference = SimpleNamespace(initial_state=policy.initial_state, act=policy.act)
    envs = make_eval_envs(cfg, episodes)
    try:
        fast = run_episodes(agent, rc, episodes, envs)
        ref = run_episodes(PolicyAgent(reference, torch.device("cpu")), rc, episodes, envs)
    finally:
        envs.close()
    taken = [a for r in ref for a in r.actions]
    assert len(episodes) == 9 and len(taken) > 40 and len(set(taken)) >= 3
    assert [r.actions for r in fast] == [r.actions for r in ref]
    assert [r.result for r in fast] == [r.result for r in ref]


def test_eval_cli_writes_table_csv_json_video_maps(tmp_path, capsys):
    from rfsg.cli import main

    out = tmp_path / "out"
    rc = main(["eval", "--agent", "oracle", "--split", "test", "--episodes", "1", "--num-envs", "2", "--video",
               "--maps", "--out", str(out), "--json", str(tmp_path / "s.json"), "env.resolution=64",
               "eval.video_format=gif", "eval.video_fps=4", "eval.max_steps=80"])
    assert rc == 0
    printed = capsys.readouterr().out
    assert "success distance 1 m | step limit 80" in printed and "overall" in printed
    summary = json.loads((tmp_path / "s.json").read_text())
    assert set(summary["by_difficulty"]) == {"easy", "medium", "hard"} and summary["overall"]["n"] == 3
    assert summary["settings"]["max_steps"] == 80 and summary["settings"]["resolution"] == 64
    assert summary["settings"]["deterministic"] is True and summary["agent"] == "oracle"
    with open(out / "episodes.csv") as f:
        rows = list(csv.DictReader(f))
    assert tuple(rows[0]) == CSV_COLUMNS and len(rows) == 3
    for row in rows:
        path = out / "videos" / f"{row['episode_id']}.gif"
        # one frame per observation (steps + 1), 1/fps s each; the last one held one more second
        assert read_video(path).shape == (int(row["steps"]) + 1, *FRAME_SIZE, 3)
        with Image.open(path) as gif:
            gif.seek(gif.n_frames - 1)
            assert gif.info["duration"] == 1000 * (1 + 4) / 4
            gif.seek(1)
            assert gif.info["duration"] == 250
    assert (out / "maps.png").stat().st_size > 10_000


def test_demo_with_a_checkpoint_writes_video_and_map(tmp_path, capsys, random_checkpoint):
    from rfsg.cli import main

    assert main(["demo", "--episodes", "1", "--out", str(tmp_path), "--checkpoint", str(random_checkpoint),
                 "--checkpoint", str(random_checkpoint)]) == 0
    printed = capsys.readouterr().out
    assert "no trained checkpoint" not in printed
    name = random_checkpoint.stem
    table = printed.split("all agents")[1]
    for row in ("oracle (upper bound)", "searching expert", "random (lower bound)"):
        assert row in table
    rows = [ln for ln in table.splitlines() if ln.startswith(("RFSG ", "FiLM "))]
    assert len(rows) == 2 and all(name in r for r in rows)  # both checkpoints have a row
    assert (tmp_path / "video.mp4").is_file() and (tmp_path / "maps.png").is_file()
    # the trained agent, not a reference agent, drives the video and the map
    assert list((tmp_path / "policy" / "videos").glob("*.mp4")) and (tmp_path / "policy" / "maps.png").is_file()
    for other in ("policy1", "oracle", "search", "random"):
        assert not (tmp_path / other / "videos").exists()
    assert (tmp_path / "video.mp4").read_bytes() == next((tmp_path / "policy" / "videos").glob("*.mp4")).read_bytes()
    for agent in ("policy", "policy1", "oracle", "search", "random"):
        assert json.loads((tmp_path / agent / "summary.json").read_text())["overall"]["n"] == 3
    search, oracle = (json.loads((tmp_path / a / "summary.json").read_text())["overall"] for a in ("search", "oracle"))
    assert search["mean_steps"] > oracle["mean_steps"]  # it searches (the fixture's step limit is short)
