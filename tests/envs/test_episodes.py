"""Episode files: JSON round-trip, deterministic generation, difficulty bins, shipped sets."""

import gzip
import json
import math
from dataclasses import asdict

import numpy as np
import pytest

from rfsg.envs.episodes import (DIFFICULTIES, Episode, episode_set_path, generate_episodes, load_episodes,
                                quaternion_heading, save_episodes, shipped_episode_sets, view_depths, yaw_quaternion)
from rfsg.envs.geodesic import FreeSpace
from rfsg.envs.scenes import get_scene


def test_json_round_trip_is_exact_and_byte_stable(tmp_path):
    eps = generate_episodes("val", 3, 4, "medium")
    save_episodes(eps, tmp_path / "a.json.gz")
    assert load_episodes(tmp_path / "a.json.gz") == eps
    save_episodes(load_episodes(tmp_path / "a.json.gz"), tmp_path / "b.json.gz")
    assert (tmp_path / "a.json.gz").read_bytes() == (tmp_path / "b.json.gz").read_bytes()
    with gzip.open(tmp_path / "a.json.gz", "rt") as f:
        raw = json.load(f)["episodes"][0]
    assert set(raw) == {"episode_id", "scene_id", "start_position", "start_rotation", "goals", "info"}
    # Plain PointNav-v1 (habitat's NavigationGoal takes only position/radius); the heading lives in info.
    assert set(raw["goals"][0]) == {"position"}
    assert set(raw["info"]) == {"geodesic_distance", "difficulty", "goal_rotation"}
    assert quaternion_heading(raw["info"]["goal_rotation"]) == pytest.approx(eps[0].goal_dir)


def test_old_layout_with_goal_rotation_in_goals_still_loads(tmp_path):
    eps = generate_episodes("val", 3, 2, "easy")
    old = [{**asdict(e), "goals": [{**e.goals[0], "rotation": e.info["goal_rotation"]}],
            "info": {k: v for k, v in e.info.items() if k != "goal_rotation"}} for e in eps]
    with gzip.open(tmp_path / "old.json.gz", "wt") as f:
        json.dump({"episodes": old}, f)
    loaded = load_episodes(tmp_path / "old.json.gz")
    assert loaded == eps and loaded[1].goal_dir == pytest.approx(eps[1].goal_dir)


def test_generation_is_a_function_of_split_and_seed():
    a = generate_episodes("test", 1, 3, "easy")
    assert generate_episodes("test", 1, 3, "easy") == a
    assert generate_episodes("test", 2, 3, "easy") != a


@pytest.mark.parametrize("difficulty", list(DIFFICULTIES))
def test_episodes_respect_bins_reachability_and_goal_views(difficulty):
    lo, hi = DIFFICULTIES[difficulty]
    for ep in generate_episodes("test", 5, 3, difficulty, version="v0"):
        assert ep.info["difficulty"] == difficulty and lo <= ep.info["geodesic_distance"] <= hi
        scene = get_scene(ep.scene_id)
        field = FreeSpace(scene, 0.2).distance_field(*ep.goal_xz)
        assert field.lookup(*ep.start_xz) == pytest.approx(ep.info["geodesic_distance"], abs=1e-3)
        assert field.space.is_free(*ep.start_xz)
        assert np.median(view_depths(scene, *ep.goal_xz, ep.goal_dir, 90.0)) >= 1.5


def test_quaternions_follow_habitat():
    # MiniWorld heading pi/2 looks down -z, which is Habitat's yaw 0 (identity rotation).
    assert yaw_quaternion(math.pi / 2) == pytest.approx([0, 0, 0, 1])
    for d in np.linspace(-3.1, 3.1, 13):
        assert quaternion_heading(yaw_quaternion(d)) == pytest.approx(d)


def test_shipped_sets(tmp_path):
    names = shipped_episode_sets()
    for split in ("val", "test", "test_unseen"):
        for difficulty in DIFFICULTIES:
            assert f"{split}_{difficulty}" in names
    eps = load_episodes(episode_set_path("test_easy"))
    assert len(eps) == 50 and all(e.scene_id.startswith("test/") for e in eps)
    # What `rfsg episodes generate --shipped` writes, byte for byte (v0's sets: the grid they were drawn on).
    save_episodes(generate_episodes("test", 0, 50, "easy", version="v0", open_necks=False), tmp_path / "test_easy.json.gz")
    assert (tmp_path / "test_easy.json.gz").read_bytes() == episode_set_path("test_easy").read_bytes()


def test_bad_files_and_names_say_what_is_wrong(tmp_path):
    with pytest.raises(FileNotFoundError, match="Shipped sets: .*test_easy"):
        episode_set_path("test_eazy")
    with pytest.raises(ValueError, match="lacks keys \\['start_rotation'"):
        Episode.from_dict({"episode_id": "1", "scene_id": "test/0", "start_position": [0, 0, 0], "goals": [], "info": {}})
    no_heading = {"episode_id": "1", "scene_id": "test/0", "start_position": [0, 0, 0], "start_rotation": [0, 0, 0, 1],
                  "goals": [{"position": [1, 0, 1]}], "info": {"geodesic_distance": 1.4}}
    with pytest.raises(ValueError, match="info has no 'goal_rotation'.*rfsg.envs.habitat.datasets"):
        Episode.from_dict(no_heading)
    with pytest.raises(ValueError, match="must be a quaternion"):
        Episode.from_dict({**no_heading, "info": {"goal_rotation": [0, 1]}})
    with pytest.raises(ValueError, match="goals must be a non-empty list"):
        Episode.from_dict({**no_heading, "goals": [{"radius": 1.0}]})
    with pytest.raises(ValueError, match="unknown difficulty"):
        generate_episodes("test", 0, 1, "extreme")
