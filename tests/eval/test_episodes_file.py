"""`rfsg eval --episodes-file`: any rfsg episode file evaluates, not only the shipped splits."""

import csv
import gzip
import json
from dataclasses import asdict

import pytest

from rfsg.cli import main
from rfsg.envs.episodes import generate_episodes, save_episodes


def test_eval_runs_a_generated_file_and_records_it(tmp_path, capsys):
    eps = generate_episodes("val", 11, 3, "easy") + generate_episodes("val", 11, 1, "medium")
    path = tmp_path / "mine.json.gz"
    save_episodes(eps, path)
    out = tmp_path / "out"
    rc = main(["eval", "--agent", "oracle", "--episodes-file", str(path), "--episodes", "2", "--num-envs", "1",
               "--out", str(out), "env.resolution=32", "eval.max_steps=80"])
    assert rc == 0
    assert "on 3 mine episodes" in capsys.readouterr().out
    summary = json.loads((out / "summary.json").read_text())
    # --episodes 2 keeps the first two easy ones and the only medium one, in file order.
    with open(out / "episodes.csv") as f:
        ids = [row["episode_id"] for row in csv.DictReader(f)]
    assert ids == [eps[0].episode_id, eps[1].episode_id, eps[3].episode_id]
    assert summary["overall"]["n"] == 3 and summary["settings"]["episodes_file"] == str(path)
    assert summary["overall"]["sr"] == 1.0  # the oracle reaches every goal


def test_eval_reads_a_file_in_the_old_layout_and_filters_difficulty(tmp_path, capsys):
    eps = generate_episodes("test", 5, 2, "hard")
    old = [{**asdict(e), "goals": [{**e.goals[0], "rotation": e.info["goal_rotation"]}],
            "info": {k: v for k, v in e.info.items() if k != "goal_rotation"}} for e in eps]
    with gzip.open(tmp_path / "old.json.gz", "wt") as f:
        json.dump({"episodes": old}, f)
    rc = main(["eval", "--agent", "random", "--episodes-file", str(tmp_path / "old.json.gz"), "--difficulty", "hard",
               "--num-envs", "1", "--out", str(tmp_path / "o"), "env.resolution=32", "eval.max_steps=5"])
    assert rc == 0
    assert json.loads((tmp_path / "o" / "summary.json").read_text())["overall"]["n"] == 2


def test_eval_episodes_file_errors(tmp_path, capsys):
    save_episodes(generate_episodes("val", 11, 1, "easy"), tmp_path / "e.json.gz")
    assert main(["eval", "--agent", "oracle", "--episodes-file", str(tmp_path / "e.json.gz"),
                 "--difficulty", "hard"]) == 2
    assert "has no hard episodes" in capsys.readouterr().err
    assert main(["eval", "--agent", "oracle", "--episodes-file", str(tmp_path / "nope.json.gz")]) == 2
    assert "no such file" in capsys.readouterr().err
    official = tmp_path / "val" / "val.json.gz"
    official.parent.mkdir()
    with gzip.open(official, "wt") as f:
        json.dump({"episodes": [{"episode_id": "0", "scene_id": "data/scene_datasets/gibson/Cantwell.glb",
                                 "start_position": [0, 0, 0], "start_rotation": [0, 0, 0, 1],
                                 "goals": [{"position": [1, 0, 1], "radius": None}], "info": {}}]}, f)
    assert main(["eval", "--agent", "oracle", "--episodes-file", str(official)]) == 2
    err = capsys.readouterr().err
    assert "is an official habitat episode file" in err and "env.backend=habitat" in err


def test_on_the_habitat_backend_the_file_replaces_the_data_path():
    from rfsg.config import load_config
    from rfsg.eval.evaluate import run_config, settings_of

    cfg = load_config(overrides=["env.backend=habitat", "eval.episodes_file=/data/gibson/v1/val/val.json.gz"])
    rc = run_config(cfg)
    assert rc.env.habitat.data_path == "/data/gibson/v1/val/val.json.gz"
    assert cfg.env.habitat.data_path.endswith("{split}/{split}.json.gz")  # the config itself is left alone
    assert settings_of(rc)["episodes_file"] == "/data/gibson/v1/val/val.json.gz"
    plain = run_config(load_config(overrides=["env.backend=habitat"]))
    assert plain.env.habitat.data_path == cfg.env.habitat.data_path and "episodes_file" not in settings_of(plain)
