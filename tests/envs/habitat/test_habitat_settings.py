"""The shipped Habitat configs hold the paper's setup, and settings.py hands it to habitat-lab."""

import dataclasses
import gzip
import json
from pathlib import Path

import pytest

from rfsg.config import ConfigError, _coerce, load_config, read_yaml
from rfsg.envs.config import EnvConfig
from rfsg.envs.habitat.config import HabitatConfig
from rfsg.envs.habitat.factory import env_fns, episode_file, scenes_of_split, worker_scenes
from rfsg.envs.habitat.settings import disk_split, habitat_settings, render_device, split_scenes

CONFIGS = Path(__file__).resolve().parents[3] / "configs" / "habitat"
ENV_HAS_HABITAT = "habitat" in {f.name for f in dataclasses.fields(EnvConfig)}


def env_config(name: str, **habitat) -> EnvConfig:
    """The env section of a shipped config, built by the strict config parser, with its HabitatConfig.

    The split is set after validation, since EnvConfig.validate knows only the MiniWorld splits.
    """
    data = read_yaml(CONFIGS / name)["env"]
    hab = _coerce({**data.pop("habitat", {}), **habitat}, HabitatConfig, "env.habitat")
    split = data.pop("split")
    env = _coerce(data, EnvConfig, "env")
    env.habitat, env.split = hab, split
    return env


def test_gibson_is_the_paper_setup():
    env = env_config("gibson.yaml")
    assert env.backend == "habitat"
    assert (env.resolution, env.hfov, env.forward_step, env.turn_angle) == (128, 90.0, 0.25, 30.0)
    assert env.success_distance == 1.0 and env.max_steps == 1000
    hab = env.habitat
    assert env.camera_height == 1.25 and hab.allow_sliding is True
    assert hab.dataset_type == "PointNav-v1" and (hab.agent_height, hab.agent_radius) == (1.5, 0.1)
    raw = read_yaml(CONFIGS / "gibson.yaml")
    assert raw["train"]["num_envs"] == 10 and raw["model"]["fusion"] == "rfsg"  # base: ../rfsg.yaml


def test_eval_configs():
    g = env_config("gibson_eval.yaml")
    assert g.max_steps == 500 and g.split == "test" and g.success_distance == 1.0
    assert disk_split(g.split, g.habitat.split_names) == "val"  # Mezghani test episodes live in val/
    assert g.habitat.allow_sliding is True and g.resolution == 128
    h = env_config("hm3d_eval.yaml")
    assert h.max_steps == 500 and h.split == "val_easy" and h.habitat.dataset_type == "ImageNav-v1"
    assert "hm3d" in h.habitat.data_path and h.habitat.allow_sliding is True
    for split in ("val_easy", "val_medium", "val_hard"):
        assert episode_file(h, split) == Path(f"data/datasets/imagenav/hm3d/v1/{split}/{split}.json.gz")
    o = env_config("official.yaml")
    assert o.num_actions == 4 and o.habitat.goal_yaw == "python_hash" and o.max_steps == 1000


def test_settings_hand_habitat_the_paper_values():
    s = habitat_settings(env_config("gibson.yaml"), split="train", seed=100, environ={})
    v = s.values
    rgb = "habitat.simulator.agents.main_agent.sim_sensors.rgb_sensor"
    assert (v[f"{rgb}.width"], v[f"{rgb}.height"], v[f"{rgb}.hfov"]) == (128, 128, 90)
    assert isinstance(v[f"{rgb}.hfov"], int) and isinstance(v["habitat.simulator.turn_angle"], int)
    assert v[f"{rgb}.position"] == [0.0, 1.25, 0.0]
    assert v["habitat.simulator.forward_step_size"] == 0.25 and v["habitat.simulator.turn_angle"] == 30
    assert v["habitat.simulator.habitat_sim_v0.allow_sliding"] is True
    assert v["habitat.task.measurements.success.success_distance"] == 1.0
    assert v["habitat.environment.max_episode_steps"] == 1000 and v["habitat.seed"] == 100
    assert v["habitat.dataset.type"] == "PointNav-v1" and v["habitat.dataset.split"] == "train"
    assert v["habitat.task.lab_sensors.imagegoal_sensor.type"] == "RFSGImageGoalSensor"
    assert "habitat.simulator.agents.main_agent.sim_sensors.depth_sensor" in s.remove
    assert s.add_measurements == ["soft_spl", "collisions"] and s.backward_action and not s.semantic_sensor
    official = habitat_settings(env_config("official.yaml"), split="test", seed=0, semantic_sensor=True, environ={})
    assert not official.backward_action and official.semantic_sensor
    assert official.values["habitat.task.lab_sensors.imagegoal_sensor.type"] == "ImageGoalSensor"
    assert official.values["habitat.dataset.split"] == "val"
    assert official.values["habitat.simulator.agents.main_agent.sim_sensors.semantic_sensor.position"] == [0.0, 1.25, 0.0]
    no_slide = habitat_settings(env_config("gibson.yaml", allow_sliding=False), split="train", seed=0, environ={})
    assert no_slide.values["habitat.simulator.habitat_sim_v0.allow_sliding"] is False


@pytest.mark.skipif(not ENV_HAS_HABITAT, reason="EnvConfig has no habitat field yet")
def test_load_config_reads_the_habitat_section():
    env = load_config(CONFIGS / "gibson.yaml", ["env.habitat.allow_sliding=false"]).env
    assert env.habitat.allow_sliding is False and env.habitat.dataset_type == "PointNav-v1"


def test_render_device_follows_local_rank():
    assert render_device(-1, {"LOCAL_RANK": "3"}) == 3 and render_device(-1, {}) == 0 and render_device(2, {"LOCAL_RANK": "3"}) == 2


def test_habitat_config_validation():
    with pytest.raises(ConfigError, match="env.habitat.agent_radius. must be positive"):
        _coerce({"agent_radius": 0}, HabitatConfig, "env.habitat")
    with pytest.raises(ConfigError, match="must be one of"):
        _coerce({"dataset_type": "PointNav-v2"}, HabitatConfig, "env.habitat")


def test_split_scenes_round_robin():
    scenes = [f"s{i}" for i in range(7)]
    parts = [split_scenes(scenes, 3, p) for p in range(3)]
    assert parts == [["s0", "s3", "s6"], ["s1", "s4"], ["s2", "s5"]]
    assert [split_scenes(["a", "b"], 4, p) for p in range(4)] == [["a"], ["b"], ["a"], ["b"]]
    # 2 DD-PPO workers x 2 envs = 4 disjoint shares
    shares = [worker_scenes(scenes, 2, i, {"RANK": str(r), "WORLD_SIZE": "2"}) for r in range(2) for i in range(2)]
    assert sorted(s for share in shares for s in share) == scenes and shares[2] == ["s2", "s6"]


def _write(path, episodes):
    path.parent.mkdir(parents=True, exist_ok=True)
    with gzip.open(path, "wt") as f:
        json.dump({"episodes": episodes}, f)


def _episode(i, scene):
    return {"episode_id": str(i), "scene_id": f"data/scene_datasets/gibson/{scene}.glb",
            "start_position": [0, 0, 0], "start_rotation": [0, 0, 0, 1], "goals": [{"position": [1, 0, 1]}]}


def test_scenes_of_split_and_env_fns(tmp_path):
    env = env_config("gibson_eval.yaml")
    env.habitat = dataclasses.replace(env.habitat, data_path=str(tmp_path / "{split}" / "{split}.json.gz"))
    _write(tmp_path / "val" / "val.json.gz", [_episode(0, "Cantwell"), _episode(1, "Denmark"), _episode(2, "Eastville")])
    assert scenes_of_split(env, "test") == ["Cantwell", "Denmark", "Eastville"]
    _write(tmp_path / "train" / "train.json.gz", [])
    for scene in ("Adrian", "Bowlus"):
        _write(tmp_path / "train" / "content" / f"{scene}.json.gz", [_episode(0, scene)])
    assert scenes_of_split(env, "train") == ["Adrian", "Bowlus"]
    fns = env_fns(env, 2, seed=100, split="test", environ={})
    assert [f.keywords["content_scenes"] for f in fns] == [["Cantwell", "Eastville"], ["Denmark"]]
    assert [f.keywords["seed"] for f in fns] == [100, 101]
    with pytest.raises(ConfigError, match="episode file .* not found"):
        scenes_of_split(env, "val_hard")


def test_iterator_order_by_split():
    train = habitat_settings(env_config("gibson.yaml"), split="train", seed=0, environ={}).values
    test = habitat_settings(env_config("gibson_eval.yaml"), split="test", seed=0, environ={}).values
    assert train["habitat.environment.iterator_options.shuffle"] is True
    assert test["habitat.environment.iterator_options.shuffle"] is False
    assert train["habitat.environment.iterator_options.max_scene_repeat_steps"] == 50000


def test_eval_episodes_and_env_shares(tmp_path):
    from rfsg.envs.habitat.adapter import select_episodes
    from rfsg.envs.habitat.factory import eval_env_fns, eval_episodes

    env = env_config("hm3d_eval.yaml")
    env.habitat = dataclasses.replace(env.habitat, data_path=str(tmp_path / "{split}" / "{split}.json.gz"),
                                      scenes_dir="/scenes")
    _write(tmp_path / "val_easy" / "val_easy.json.gz", [])
    for name in ("00800-TEEsavR23oF", "00801-abc"):
        eps = [dict(_episode(i, name), scene_id=f"hm3d/val/{name}/{name[6:]}.basis.glb",
                    goals=[{"position": [1, 0, 1], "radius": 1.0, "views": []}]) for i in range(3)]
        _write(tmp_path / "val_easy" / "content" / f"{name}.json.gz", eps)
    episodes = eval_episodes(env, "val_easy")
    assert len(episodes) == 6 and episodes[0].scene_id == "/scenes/hm3d/val/00800-TEEsavR23oF/TEEsavR23oF.basis.glb"
    assert eval_episodes(env, "val_easy", difficulty="easy", limit=4) == episodes[:4]
    assert eval_episodes(env, "val_easy", difficulty="hard") == []
    fns = eval_env_fns(env, episodes, num_envs=4, seed=7)
    assert [len(f.keywords["episodes"]) for f in fns] == [2, 2, 1, 1]
    assert fns[0].keywords["content_scenes"] == ["00800-TEEsavR23oF", "00801-abc"]  # content/ file names
    assert fns[2].keywords["content_scenes"] == ["00800-TEEsavR23oF"] and fns[3].keywords["content_scenes"] == ["00801-abc"]
    assert fns[3].keywords["seed"] == 10
    # what the simulator loaded, in another order: the env plays the requested ones in the requested order
    share = fns[1].keywords["episodes"]
    loaded = list(reversed(episodes))
    assert select_episodes(loaded, share) == [loaded[-2], loaded[0]]  # ids repeat across scenes: keyed by both
    with pytest.raises(KeyError, match="not in the loaded habitat dataset"):
        select_episodes(loaded[:1], share)


def test_rfsg_eval_takes_the_habitat_backend(tmp_path):
    from rfsg.eval.evaluate import select_episodes, settings_of

    _write(tmp_path / "val" / "val.json.gz", [_episode(i, s) for i, s in enumerate(["Cantwell", "Denmark", "Cantwell"])])
    cfg = load_config(CONFIGS / "gibson_eval.yaml", [f"env.habitat.data_path={tmp_path}/{{split}}/{{split}}.json.gz"])
    episodes = select_episodes(cfg)
    assert [(e.scene, e.episode_id) for e in episodes] == [("Cantwell", "0"), ("Denmark", "1"), ("Cantwell", "2")]
    s = settings_of(cfg)
    assert s["allow_sliding"] is True and s["backend"] == "habitat" and s["success_distance"] == 1.0
