"""The PointNav-v1 / ImageNav-v1 readers on synthetic files written in the official schemas."""

import gzip
import json

import pytest

from rfsg.envs.habitat.datasets import (
    HabitatDatasetError,
    detect_dataset_type,
    is_habitat_episode_file,
    load_habitat_episodes,
    summarize,
)


def write_gz(path, data):
    path.parent.mkdir(parents=True, exist_ok=True)
    with gzip.open(path, "wt") as f:
        json.dump(data, f)
    return path


def gibson_episode(i, scene="Cantwell", **extra):
    # Mezghani/ZER Gibson ImageNav episodes: PointNav-v1, string ids, rotation [x, y, z, w].
    ep = {
        "episode_id": str(i),
        "scene_id": f"data/scene_datasets/gibson/{scene}.glb",
        "start_position": [1.0 + i, 0.1, -2.0],
        "start_rotation": [0.0, 0.38268, 0.0, 0.92388],
        "info": {"geodesic_distance": 2.0 + i, "difficulty": "easy"},
        "goals": [{"position": [3.0, 0.1, -1.0 - i], "radius": None}],
        "shortest_paths": None,
        "start_room": None,
    }
    ep.update(extra)
    return ep


def hm3d_episode(i, scene):
    return {
        "episode_id": i,  # some files store ints; habitat compares ids as strings
        "scene_id": f"hm3d/val/00800-{scene}/{scene}.basis.glb",
        "start_position": [0.5, 0.0, 0.5],
        "start_rotation": [0, 0, 0, 1],
        "info": {"geodesic_distance": 5.5},
        "goals": [{"position": [2.0, 0.0, 2.0], "radius": 1.0, "views": [[0.0, 1.25, 0.0]]}],
    }


def test_single_file_pointnav_v1(tmp_path):
    path = write_gz(tmp_path / "val" / "val.json.gz",
                    {"episodes": [gibson_episode(0), gibson_episode(1, "Elmira"), gibson_episode(2)]})
    ds = load_habitat_episodes(path, scenes_dir="/data/scenes")
    assert ds.dataset_type == "PointNav-v1" and ds.scene_files == [path]
    e = ds.episodes[1]
    assert e.episode_id == "1" and e.scene == "Elmira"
    # habitat strips data/scene_datasets/ and joins scenes_dir
    assert e.scene_id == "/data/scenes/gibson/Elmira.glb"
    assert e.start_rotation == (0.0, 0.38268, 0.0, 0.92388)
    assert e.goals[0].position == (3.0, 0.1, -2.0) and e.goals[0].radius is None
    assert e.geodesic_distance == 3.0 and e.difficulty == "easy"
    assert ds.scenes == ["Cantwell", "Elmira"]
    only = load_habitat_episodes(path, content_scenes=["Cantwell"])
    assert [x.episode_id for x in only.episodes] == ["0", "2"]
    assert only.episodes[0].scene_id == "data/scene_datasets/gibson/Cantwell.glb"  # untouched without scenes_dir


def test_content_layout_reads_only_per_scene_files(tmp_path):
    top = write_gz(tmp_path / "val_easy" / "val_easy.json.gz", {"episodes": []})
    write_gz(tmp_path / "val_easy" / "content" / "TEEsavR23oF.json.gz",
             {"episodes": [hm3d_episode(0, "TEEsavR23oF"), hm3d_episode(1, "TEEsavR23oF")]})
    write_gz(tmp_path / "val_easy" / "content" / "4ok3usBNeis.json.gz", {"episodes": [hm3d_episode(7, "4ok3usBNeis")]})
    (tmp_path / "val_easy" / "content" / "notes.txt").write_text("ignored")
    assert detect_dataset_type(top) == "ImageNav-v1" and is_habitat_episode_file(top)
    ds = load_habitat_episodes(top)
    # scenes in sorted file-name order, as habitat's _get_scenes_from_folder
    assert [e.episode_id for e in ds.episodes] == ["7", "0", "1"]
    assert [f.name for f in ds.scene_files] == ["4ok3usBNeis.json.gz", "TEEsavR23oF.json.gz"]
    assert ds.episodes[0].scene == "4ok3usBNeis.basis"  # splitext of the basename, like habitat
    assert ds.episodes[0].goals[0].views == [[0.0, 1.25, 0.0]] and ds.episodes[0].goals[0].radius == 1.0
    one = load_habitat_episodes(top, content_scenes=["TEEsavR23oF"])
    assert len(one.episodes) == 2
    with pytest.raises(HabitatDatasetError, match=r"no file for scenes \['nope'\].*available: 4ok3usBNeis, TEEsavR23oF"):
        load_habitat_episodes(top, content_scenes=["nope"])
    s = summarize(ds)
    assert (s["format"], s["episodes"], s["scenes"], s["files"], s["with_views"]) == ("ImageNav-v1", 3, 2, 2, 3)
    assert s["geodesic_distance"] == {"min": 5.5, "mean": 5.5, "max": 5.5} and s["goal_radius"] == [1.0]


def test_views_in_a_pointnav_file_names_the_fix(tmp_path):
    path = write_gz(tmp_path / "val.json.gz", {"episodes": [hm3d_episode(0, "x")]})
    with pytest.raises(HabitatDatasetError, match="dataset_type=ImageNav-v1"):
        load_habitat_episodes(path, dataset_type="PointNav-v1")


@pytest.mark.parametrize("mutate, message", [
    (lambda e: e.pop("goals"), r"lacks \['goals'\]"),
    (lambda e: e.update(target="x"), r"unknown keys \['target'\]"),
    (lambda e: e.update(start_rotation=[0, 0, 1]), r"start_rotation must be a list of 4 numbers"),
    (lambda e: e.update(goals=[]), r"goals must be a non-empty list"),
    (lambda e: e.update(goals=[{"position": [0, 0, 0], "rot": 1}]), r"goals\[0\] has unknown keys \['rot'\]"),
])
def test_schema_errors_name_file_episode_and_key(tmp_path, mutate, message):
    ep = gibson_episode(0)
    mutate(ep)
    path = write_gz(tmp_path / "bad.json.gz", {"episodes": [gibson_episode(1), ep]})
    with pytest.raises(HabitatDatasetError, match=message) as info:
        load_habitat_episodes(path, dataset_type="PointNav-v1")
    assert "bad.json.gz: episodes[1]" in str(info.value)


def test_not_an_episode_file(tmp_path):
    bad = write_gz(tmp_path / "x.json.gz", [1, 2])
    assert not is_habitat_episode_file(bad)
    with pytest.raises(HabitatDatasetError, match="'episodes' list"):
        load_habitat_episodes(bad, dataset_type="PointNav-v1")
    with pytest.raises(HabitatDatasetError, match="must be formatted first"):
        load_habitat_episodes(tmp_path / "{split}" / "{split}.json.gz")
    (tmp_path / "plain.json.gz").write_bytes(b"not gzip")
    with pytest.raises(HabitatDatasetError, match="not a readable gzip"):
        load_habitat_episodes(tmp_path / "plain.json.gz", dataset_type="PointNav-v1")


def test_episodes_inspect_reads_official_files(tmp_path, capsys):
    from rfsg.cli import main
    from rfsg.envs.habitat.datasets import is_official_episode_file

    top = write_gz(tmp_path / "val_hard" / "val_hard.json.gz", {"episodes": []})
    write_gz(tmp_path / "val_hard" / "content" / "abc.json.gz", {"episodes": [hm3d_episode(0, "abc")]})
    single = write_gz(tmp_path / "val" / "val.json.gz", {"episodes": [gibson_episode(0)]})
    ours_old = write_gz(tmp_path / "ours_old.json.gz", {"episodes": [{**gibson_episode(0), "goals": [
        {"position": [0, 0, 0], "rotation": [0, 0, 0, 1]}]}]})
    ours = write_gz(tmp_path / "ours.json.gz", {"episodes": [{**gibson_episode(0), "info": {
        "geodesic_distance": 2.0, "goal_rotation": [0, 0, 0, 1]}}]})
    assert is_official_episode_file(top) and is_official_episode_file(single)
    assert not is_official_episode_file(ours) and not is_official_episode_file(ours_old)
    assert main(["episodes", "inspect", str(top)]) == 0
    out = capsys.readouterr().out
    assert "ImageNav-v1, 1 episodes, 1 scenes, 1 files" in out and "goal views: 1" in out
    assert main(["episodes", "inspect", str(single)]) == 0
    assert "PointNav-v1, 1 episodes" in capsys.readouterr().out
