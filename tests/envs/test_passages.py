"""Narrow passages (issue 15, section 4): the grid never closes a gap the agent fits through."""

import math

import numpy as np
import pytest

from rfsg.envs.episodes import generate_episodes
from rfsg.envs.geodesic import FreeSpace
from rfsg.envs.passages import MAX_EXCESS, Obstacles, closed_necks, find_necks
from rfsg.envs.scenes import Room, Scene, SceneObject, make_scene
from rfsg.envs.scenes_v1 import make_scene_v1


def _two_boxes(gap: float) -> Scene:
    """Two boxes of radius 0.5 m (side 1/sqrt(2) m) in a 6 x 4 m room, their footprints ``gap`` m apart along x."""
    h = 1 / math.sqrt(2)  # a box's radius is sqrt(2) * size / 2 = 0.5 m
    objs = (SceneObject("box", 2.0, 2.0, 0.0, h, "red"), SceneObject("box", 3.0 + gap, 2.0, 0.0, h, "red"))
    return Scene("hand/gap", "test", 0, (Room(0, 6, 0, 4, "white_1", "wood_1", "white_1"),), (), objs)


def test_hand_made_gap_one_centimetre_wider_than_the_agent():
    scene = _two_boxes(0.41)  # the agent (0.4 m across) fits with 1 cm to spare
    legacy = FreeSpace(scene, 0.2, open_necks=False)
    necks = [k for k in find_necks(scene, legacy, 0.2) if k.a < 2 and k.b < 2]
    assert len(necks) == 1 and necks[0].clearance == pytest.approx(0.01, abs=1e-9)
    assert necks[0].mid == pytest.approx((2.705, 2.0)) and abs(necks[0].direction[0]) == pytest.approx(0.0, abs=1e-12)
    a, b = (2.705, 1.5), (2.705, 2.5)  # 0.5 m either side of the neck, joined by a free straight line
    assert Obstacles(scene, 0.2).segment_free(np.array(a), np.array(b))
    # Legacy grid: no cell centre fits in the 1 cm neck, so the way round the two boxes (> 3 m) is the shortest.
    assert legacy.distance_field(*a).lookup(*b) > 3.0
    fixed = FreeSpace(scene, 0.2)
    assert len(fixed.portals) == 1
    # Through the bridge between the cell centres nearest the neck's line (0.045 m off it): 5.4% over straight.
    assert fixed.distance_field(*a).lookup(*b) == pytest.approx(1.0536, abs=1e-3)
    # A gap the agent does not fit through stays closed in both.
    shut = _two_boxes(0.39)
    assert not find_necks(shut, FreeSpace(shut, 0.2, open_necks=False), 0.2)
    assert FreeSpace(shut, 0.2).distance_field(*a).lookup(*b) > 3.0


def test_scene_test_4_gap_is_open():
    """The issue's gap: duckie and office chair of test/4 leave 1.1 cm to spare."""
    scene = make_scene("test", 4)
    legacy, fixed = FreeSpace(scene, 0.2, open_necks=False), FreeSpace(scene, 0.2)
    neck = next(k for k in find_necks(scene, legacy, 0.2) if {k.a, k.b} == {3, 7})
    assert scene.objects[3].kind == "duckie" and scene.objects[7].kind == "office_chair"
    assert neck.clearance == pytest.approx(0.0114, abs=1e-4) and neck.closed_on_grid
    mid, n = np.array(neck.mid), np.array(neck.direction)
    a, b = mid + 0.5 * n, mid - 0.5 * n
    assert Obstacles(scene, 0.2).segment_free(a, b)
    assert legacy.distance_field(*a).lookup(*b) == pytest.approx(3.54, abs=0.01)  # the detour (issue: 3.73 vs 1.07)
    assert fixed.distance_field(*a).lookup(*b) == pytest.approx(1.0163, abs=1e-3)  # 1.6% over the straight 1 m
    assert len(closed_necks(scene, legacy, 0.2)) == 2 and not closed_necks(scene, fixed, 0.2)


def test_bridges_never_undercut_continuous_space():
    """A bridged distance is the length of a real path: never shorter than the straight line between the cells."""
    scene = make_scene("test", 4)
    fixed = FreeSpace(scene, 0.2)
    for k in fixed.portals:
        (x0, z0), (x1, z1) = k.ends
        d = fixed.distance_field(x0, z0).lookup(x1, z1)
        assert math.hypot(x1 - x0, z1 - z0) - 1e-9 <= d <= k.continuous + 1e-9


SCENES = [(s, i) for s in ("val", "test", "test_unseen") for i in range(0, 100, 5)]


def test_v0_grid_keeps_every_passage_open_over_many_scenes():
    legacy_closed = 0
    for split, i in SCENES:
        scene = make_scene(split, i)
        legacy_closed += bool(closed_necks(scene, FreeSpace(scene, 0.2, open_necks=False), 0.2))
        fixed = FreeSpace(scene, 0.2)
        assert not closed_necks(scene, fixed, 0.2), scene.scene_id
        for k in fixed.portals:
            assert k.continuous <= 2 * 0.8 + 0.2 and k.clearance >= 0
    # Without bridges, most v0 scenes lose a passage (184 of the 300 val/test/test_unseen scenes).
    assert legacy_closed >= len(SCENES) // 3


def test_v1_has_no_sub_passage_gaps():
    """v1's placement claim, checked on the plain grid (no bridges needed, none made)."""
    for split, i in SCENES:
        scene = make_scene_v1(split, i)
        space = FreeSpace(scene, 0.2)
        assert space.portals == () and not closed_necks(scene, FreeSpace(scene, 0.2, open_necks=False), 0.2), scene.scene_id


def test_generation_rejects_scenes_whose_grid_closes_a_passage(monkeypatch):
    import rfsg.envs.geodesic as geodesic

    monkeypatch.setattr(geodesic, "add_portals", lambda space, r: [])  # the grid before the fix, checked
    eps = generate_episodes("test", 0, 12, "easy", version="v0")
    assert len(eps) == 12
    for ep in eps:
        scene = make_scene("test", int(ep.scene_id.split("/")[1]))
        assert not closed_necks(scene, FreeSpace(scene, 0.2, open_necks=False), 0.2), ep.scene_id
    monkeypatch.undo()
    unchecked = generate_episodes("test", 0, 12, "easy", version="v0", open_necks=False)
    assert any(closed_necks(s, FreeSpace(s, 0.2, open_necks=False), 0.2)
               for s in {make_scene("test", int(e.scene_id.split("/")[1])) for e in unchecked})


def test_excess_threshold_is_the_issues():
    assert MAX_EXCESS == 0.2
