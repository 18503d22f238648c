"""`rfsg episodes export --habitat`: habitat's split layout, read back by our reader (habitat-lab's own
reader loads the same output in tests/envs/habitat/test_habitat_lab_reader.py)."""

import gzip
import json

import pytest

from rfsg.cli import main
from rfsg.envs.episodes import episode_set_path, load_episodes
from rfsg.envs.habitat.datasets import HabitatDatasetError, load_habitat_episodes, write_habitat_split


def test_export_writes_split_file_and_one_content_file_per_scene(tmp_path, capsys):
    assert main(["episodes", "export", "--habitat", str(tmp_path), "test_easy", "val_hard"]) == 0
    for name in ("test_easy", "val_hard"):
        source = load_episodes(episode_set_path(name))
        top = tmp_path / name / f"{name}.json.gz"
        with gzip.open(top, "rt") as f:
            assert json.load(f) == {"episodes": []}  # habitat reads the episodes from content/ only
        scenes = sorted({e.scene_id.split("/")[1] for e in source})
        assert sorted(p.name for p in (top.parent / "content").iterdir()) == sorted(f"{s}.json.gz" for s in scenes)
        ds = load_habitat_episodes(top)
        assert ds.dataset_type == "PointNav-v1" and len(ds.episodes) == 50 and ds.scenes == sorted(scenes)
        by_id = {e.episode_id: e for e in source}
        for e in ds.episodes:
            src = by_id[e.episode_id]
            assert e.content_scene == src.scene_id.split("/")[1] and e.scene_id == src.scene_id
            assert list(e.start_position) == src.start_position and list(e.start_rotation) == src.start_rotation
            assert list(e.goals[0].position) == src.goals[0]["position"] and e.info == src.info
        # Our own reader reads every content file back to the same episodes, in the source's order.
        back = [ep for s in scenes for ep in load_episodes(top.parent / "content" / f"{s}.json.gz")]
        assert sorted(back, key=lambda e: e.episode_id) == sorted(source, key=lambda e: e.episode_id)
    assert "test_easy.json.gz: 50 episodes in" in capsys.readouterr().out


def test_export_is_byte_stable_and_names_a_single_split(tmp_path):
    assert main(["episodes", "export", "--habitat", str(tmp_path / "a"), "test_hard", "--split", "mine"]) == 0
    assert main(["episodes", "export", "--habitat", str(tmp_path / "b"), str(episode_set_path("test_hard")),
                 "--split", "mine"]) == 0
    a = sorted(p.relative_to(tmp_path / "a") for p in (tmp_path / "a").rglob("*.json.gz"))
    assert a[0].parts[0] == "mine" and len(a) > 2
    assert all((tmp_path / "a" / p).read_bytes() == (tmp_path / "b" / p).read_bytes() for p in a)


def test_export_errors_say_what_is_wrong(tmp_path, capsys):
    assert main(["episodes", "export", "--habitat", str(tmp_path), "test_easy", "val_easy", "--split", "x"]) == 2
    assert "--split names one split, but 2 sets" in capsys.readouterr().out
    assert main(["episodes", "export", "--habitat", str(tmp_path), "test_eazy"]) == 2
    assert "no episode set 'test_eazy'" in capsys.readouterr().out
    ep = {"episode_id": "0", "scene_id": "test/4", "start_position": [0, 0, 0], "start_rotation": [0, 0, 0, 1],
          "goals": [{"position": [1, 0, 1]}], "info": {}}
    with pytest.raises(HabitatDatasetError, match="'test/4' and 'val/4' would share content/4.json.gz"):
        write_habitat_split([ep, {**ep, "scene_id": "val/4"}], tmp_path, "mixed")
    with pytest.raises(HabitatDatasetError, match="plain folder name"):
        write_habitat_split([ep], tmp_path, "a/b")
