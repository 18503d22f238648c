"""habitat-lab's own dataset code loads every shipped episode file unchanged, and the splits that
`rfsg episodes export --habitat` writes.

Runs in .venv-habitat (`make install-habitat`, constraints-habitat.txt): habitat-lab 0.3.320260507 from
PyPI with its dependencies, whose pins (numpy 1.26.4, gym 0.23) conflict with the main venv. The real
``PointNavDatasetV1.from_json``, ``NavigationEpisode`` and ``NavigationGoal`` do the reading.
Stand-ins (habitat_sim_standins.py) replace exactly three modules, the ones that exist only inside the
habitat-sim binary: habitat_sim, magnum and corrade. Everything else ``import habitat`` pulls in (attrs,
numpy, numpy-quaternion, cv2, numba, gym, hydra, omegaconf) is the real package.

In a venv without habitat-lab (the main one) the module is skipped; ``make test`` sets
RFSG_HABITAT_LAB=1 so that there a missing habitat-lab is an error, not a skip. RFSG_MAIN_PYTHON (the
main venv's python, also set by ``make test``) runs rfsg itself for the export and heading checks.
"""

import gzip
import importlib.util
import json
import math
import os
import subprocess
import sys
from pathlib import Path

import pytest

if importlib.util.find_spec("habitat") is None and os.environ.get("RFSG_HABITAT_LAB") != "1":
    pytest.skip("needs habitat-lab (make install-habitat builds .venv-habitat)", allow_module_level=True)

from tests.envs.habitat import habitat_sim_standins  # noqa: E402

if importlib.util.find_spec("habitat_sim") is None:
    habitat_sim_standins.install()

import numpy as np  # noqa: E402
from habitat.config import read_write  # noqa: E402
from habitat.config.default_structured_configs import DatasetConfig  # noqa: E402
from habitat.datasets.pointnav.pointnav_dataset import PointNavDatasetV1  # noqa: E402
from habitat.tasks.nav.nav import NavigationEpisode, NavigationGoal  # noqa: E402
from habitat.utils.geometry_utils import quaternion_from_coeff, quaternion_rotate_vector  # noqa: E402
from omegaconf import OmegaConf  # noqa: E402

pytestmark = pytest.mark.habitat_lab

REPO = Path(__file__).resolve().parents[3]
EPISODES = REPO / "rfsg" / "data" / "episodes"
SHIPPED = sorted(EPISODES.glob("*.json.gz")) + sorted(EPISODES.glob("v1/*.json.gz"))  # v0's sets, then v1's


def set_name(path: Path) -> str:
    """``test_easy`` (v0) or ``v1/test_easy``, as rfsg.envs.episodes.shipped_episode_sets names them."""
    return path.relative_to(EPISODES).as_posix()[: -len(".json.gz")]
MAIN_PYTHON = os.environ.get("RFSG_MAIN_PYTHON")
needs_rfsg = pytest.mark.skipif(not MAIN_PYTHON, reason="set RFSG_MAIN_PYTHON to the main venv's python (make test does)")


def habitat_read(text: str) -> PointNavDatasetV1:
    ds = PointNavDatasetV1()  # no config: an empty dataset, then habitat's own JSON reader
    ds.from_json(text)
    return ds


def forward(rotation) -> np.ndarray:
    """Where a habitat agent with this rotation looks: its -z axis rotated (habitat's own helpers)."""
    return quaternion_rotate_vector(quaternion_from_coeff(rotation), np.array([0.0, 0.0, -1.0]))


def test_only_the_habitat_sim_binary_modules_are_stand_ins():
    made = habitat_sim_standins.installed()
    assert made and {m.split(".")[0] for m in made} <= set(habitat_sim_standins.STANDIN_MODULES)
    for name in ("habitat", "attr", "numpy", "quaternion", "cv2", "numba", "gym", "hydra", "omegaconf"):
        module = sys.modules[name]
        assert not isinstance(module, habitat_sim_standins.StandInModule)
        assert "site-packages" in (module.__file__ or ""), f"{name} is not the installed package"
    assert PointNavDatasetV1.__module__ == "habitat.datasets.pointnav.pointnav_dataset"


def test_every_shipped_set_is_here():
    assert len(SHIPPED) == 18, [set_name(p) for p in SHIPPED]


@pytest.mark.parametrize("path", SHIPPED, ids=set_name)
def test_habitat_lab_loads_the_shipped_file_unchanged(path):
    with gzip.open(path, "rt") as f:
        text = f.read()
    raw = json.loads(text)["episodes"]
    ds = habitat_read(text)
    assert len(ds.episodes) == len(raw) == 50
    for e, r in zip(ds.episodes, raw):
        assert type(e) is NavigationEpisode and all(type(g) is NavigationGoal for g in e.goals)
        assert (e.episode_id, e.scene_id) == (r["episode_id"], r["scene_id"])
        assert e.start_position == r["start_position"] and e.start_rotation == r["start_rotation"]
        assert e.goals[0].position == r["goals"][0]["position"] and e.goals[0].radius is None
        assert e.info == r["info"] and 1.5 <= e.info["geodesic_distance"] <= 10.0
        for rotation in (e.start_rotation, e.info["goal_rotation"]):  # unit yaw quaternions: level headings
            v = forward(rotation)
            assert abs(v[1]) < 1e-12 and np.linalg.norm(v) == pytest.approx(1.0, abs=1e-12)


def test_habitat_lab_rejects_the_old_layout():
    # The layout before issue 15 (heading in goals[0].rotation): what habitat-lab failed on.
    with gzip.open(SHIPPED[0], "rt") as f:
        data = json.load(f)
    for e in data["episodes"]:
        e["goals"][0]["rotation"] = e["info"].pop("goal_rotation")
    with pytest.raises(TypeError, match="unexpected keyword argument 'rotation'"):
        habitat_read(json.dumps(data))


def rfsg_run(*code_or_args: str) -> str:
    done = subprocess.run([MAIN_PYTHON, *code_or_args], cwd=REPO, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    return done.stdout


@needs_rfsg
def test_habitat_headings_are_the_miniworld_headings():
    # rfsg's own reading of the files (MiniWorld's dir, 0 looking down +x) against habitat's rotation.
    headings = json.loads(rfsg_run("-c", (
        "import json; from rfsg.envs.episodes import episode_set_path, load_episodes, shipped_episode_sets; "
        "print(json.dumps({n: [[e.start_dir, e.goal_dir] for e in load_episodes(episode_set_path(n))] "
        "for n in shipped_episode_sets()}))")))
    assert sorted(headings) == sorted(set_name(p) for p in SHIPPED)
    worst = 0.0
    for path in SHIPPED:
        with gzip.open(path, "rt") as f:
            episodes = habitat_read(f.read()).episodes
        for e, (start_dir, goal_dir) in zip(episodes, headings[set_name(path)], strict=True):
            for rotation, d in ((e.start_rotation, start_dir), (e.info["goal_rotation"], goal_dir)):
                # MiniWorld's dir_vec for heading d is (cos d, 0, -sin d)
                worst = max(worst, float(np.abs(forward(rotation) - [math.cos(d), 0.0, -math.sin(d)]).max()))
    assert worst < 1e-12


@needs_rfsg
def test_habitat_lab_loads_an_exported_split_with_content_scenes(tmp_path):
    rfsg_run("-m", "rfsg", "episodes", "export", "--habitat", str(tmp_path), "test_easy", "val_hard")
    for split in ("test_easy", "val_hard"):
        with gzip.open(REPO / "rfsg" / "data" / "episodes" / f"{split}.json.gz", "rt") as f:
            source = {e["episode_id"]: e for e in json.load(f)["episodes"]}
        config = OmegaConf.structured(DatasetConfig(
            type="PointNav-v1", split=split, data_path=str(tmp_path / "{split}" / "{split}.json.gz"),
            scenes_dir=str(tmp_path)))
        scenes = PointNavDatasetV1.get_scenes_to_load(config)
        assert scenes == sorted({e["scene_id"].split("/")[1] for e in source.values()}, key=str)
        ds = PointNavDatasetV1(config)  # content_scenes ["*"]: every content/{scene}.json.gz
        assert sorted(e.episode_id for e in ds.episodes) == sorted(source)
        for e in ds.episodes:
            assert e.scene_id == os.path.join(str(tmp_path), source[e.episode_id]["scene_id"])
            assert e.goals[0].position == source[e.episode_id]["goals"][0]["position"]
        with read_write(config):
            config.content_scenes = scenes[:2]
        picked = PointNavDatasetV1(config)
        assert {Path(e.scene_id).name for e in picked.episodes} == set(scenes[:2])
