"""rfsg/ImageNav-v1 scenes: per-room looks, paintings, furniture groups out of doorways; v0 untouched."""

import hashlib
import math
from pathlib import Path

import numpy as np
import pytest

from rfsg.envs import scenes, scenes_v1
from rfsg.envs.geodesic import FreeSpace
from rfsg.envs.scenes import WALL_HEIGHT, get_scene, make_scene
from rfsg.envs.scenes_v1 import OPEN_GAP, TOUCH, adjacent_rooms, make_scene_v1, painting_pool

SPLIT_SCENES = [(split, i) for split in scenes.SPLITS for i in range(30)]


def _v1_scenes():
    return [make_scene_v1(split, i) for split, i in SPLIT_SCENES]


def test_v1_keeps_v0_floor_plans_and_ids():
    for split, i in SPLIT_SCENES[::7]:
        v0, v1 = make_scene(split, i), make_scene_v1(split, i)
        assert v1.scene_id == f"v1/{split}/{i}" and get_scene(v1.scene_id) is v1 and v1.version == "v1"
        assert v0.version == "v0" and v0.paintings == ()
        assert [(r.min_x, r.max_x, r.min_z, r.max_z) for r in v1.rooms] == [(r.min_x, r.max_x, r.min_z, r.max_z) for r in v0.rooms]
        assert v1.doors == v0.doors and v1.objects != v0.objects


def test_adjacent_rooms_never_share_a_texture():
    pairs = 0
    for s in _v1_scenes():
        walls, floors, ceils = scenes_v1.textures_v1(s.split)
        for r in s.rooms:
            assert r.wall_tex in walls and r.floor_tex in floors and r.ceil_tex in ceils
        for i, j in adjacent_rooms(s.rooms):
            a, b = s.rooms[i], s.rooms[j]
            assert a.wall_tex != b.wall_tex and a.floor_tex != b.floor_tex and a.ceil_tex != b.ceil_tex, s.scene_id
            pairs += 1
        for d in s.doors:  # rooms joined by a door share a wall
            assert (min(d.a, d.b), max(d.a, d.b)) in adjacent_rooms(s.rooms)
    assert pairs > 200


def test_v1_textures_exist_and_test_unseen_holds_them_out_per_role():
    folder = Path(scenes_v1._portrait_dir()).parent
    allv1 = set(scenes_v1.WALL_V1 + scenes_v1.FLOOR_V1 + scenes_v1.CEIL_V1 + scenes_v1.HELD_OUT_WALL_V1
                + scenes_v1.HELD_OUT_FLOOR_V1 + scenes_v1.HELD_OUT_CEIL_V1)
    assert all((folder / f"{t}.png").is_file() for t in allv1)
    assert not any(b in t for t in allv1 for b in ("lava", "water", "grass", "slime"))
    assert {"airduct_grate_1", "metal_grill_1", "cinder_blocks_1", "marble_1", "cardboard_1", "rock_1",
            "stucco_1", "picket_fence_1"} <= allv1
    assert not set(scenes_v1.HELD_OUT_WALL_V1) & set(scenes_v1.WALL_V1)
    assert not set(scenes_v1.HELD_OUT_FLOOR_V1) & set(scenes_v1.FLOOR_V1)
    assert not set(scenes_v1.HELD_OUT_CEIL_V1) & set(scenes_v1.CEIL_V1)


def _wall_of(p, room):
    """(axis, at, along) of the room wall the painting hangs on."""
    for axis, at, along in (("x", room.min_x, p.z), ("x", room.max_x, p.z), ("z", room.min_z, p.x), ("z", room.max_z, p.x)):
        if abs((p.x if axis == "x" else p.z) - at) < 1e-9:
            return axis, at, along
    raise AssertionError(f"painting {p} is not on a wall of its room")


def test_paintings_unique_per_apartment_at_eye_level_and_away_from_doorways():
    held = set(painting_pool("test_unseen"))
    assert len(held) >= 32 and not held & set(painting_pool("train")) and len(held | set(painting_pool("train"))) == 82
    used_seen = set()
    for s in _v1_scenes():
        textures = [p.texture for p in s.paintings]
        assert len(textures) == len(set(textures)), f"{s.scene_id} hangs a painting twice"
        assert (set(textures) <= held) == (s.split == "test_unseen") and (not set(textures) & held) == (s.split != "test_unseen")
        if s.split != "test_unseen":
            used_seen |= set(textures)
        per_room = np.bincount([p.room for p in s.paintings], minlength=len(s.rooms))
        assert per_room.min() >= 1 and per_room.max() <= 4
        for p in s.paintings:
            assert 1.4 <= p.y <= 1.6 and p.y - p.height / 2 >= 0.85 and p.y + p.height / 2 <= WALL_HEIGHT - 0.3
            assert 0.6 <= p.width <= 1.0
            room = s.rooms[p.room]
            axis, at, along = _wall_of(p, room)
            inward = (math.cos(p.dir), -math.sin(p.dir))  # MiniWorld's dir_vec in (x, z): must face into the room
            centre = ((room.min_x + room.max_x) / 2, (room.min_z + room.max_z) / 2)
            assert inward[0] * (centre[0] - p.x) + inward[1] * (centre[1] - p.z) > 0
            for d in s.doors:
                if p.room in (d.a, d.b) and d.axis == axis and abs(d.at - at) < 1e-9:
                    assert along + p.width / 2 <= d.lo - 0.4 + 1e-9 or along - p.width / 2 >= d.hi + 0.4 - 1e-9
    assert len(used_seen) > 40  # the whole seen pool is in use


def test_furniture_stays_out_of_doorways_and_keeps_passages_open():
    for s in _v1_scenes():
        counts = np.bincount([s.room_index(o.x, o.z) for o in s.objects], minlength=len(s.rooms))
        assert counts.min() >= 3 and counts.max() <= 8, (s.scene_id, counts)
        segs = s.wall_segments()
        for o in s.objects:
            for d in s.doors:  # no footprint on the apron: the door span + 0.15 m, 1.1 m deep on both sides
                along, across = (o.z, o.x) if d.axis == "x" else (o.x, o.z)
                da = max(d.lo - 0.15 - along, 0.0, along - d.hi - 0.15)
                assert math.hypot(da, max(abs(across - d.at) - 1.1, 0.0)) >= o.radius, (s.scene_id, o, d)
            a, ab = segs[:, 0], segs[:, 1] - segs[:, 0]
            t = np.clip(np.sum(((o.x, o.z) - a) * ab, 1) / np.sum(ab * ab, 1), 0, 1)
            gaps = np.linalg.norm(a + t[:, None] * ab - (o.x, o.z), axis=1) - o.radius
            assert np.all((gaps < TOUCH) | (gaps >= OPEN_GAP - 1e-9)), s.scene_id
        # Groups are chains of touching footprints; two groups are a full passage apart, never a sliver.
        n = len(s.objects)
        gap = np.array([[math.hypot(o.x - q.x, o.z - q.z) - o.radius - q.radius for q in s.objects] for o in s.objects])
        group = list(range(n))
        for _ in range(n):
            for k in range(n):
                for m in range(n):
                    if gap[k, m] < TOUCH:
                        group[k] = group[m] = min(group[k], group[m])
        for k in range(n):
            for m in range(n):
                if group[k] != group[m]:
                    assert gap[k, m] >= OPEN_GAP - 1e-9, (s.scene_id, s.objects[k], s.objects[m], gap[k, m])
        assert len(set(group)) < n  # there are groups of several objects


def test_free_space_of_v1_is_one_piece():
    """Furniture never cuts the apartment: every free grid cell is reachable from every other."""
    for split, i in SPLIT_SCENES[::6]:
        s = make_scene_v1(split, i)
        space = FreeSpace(s, 0.2, 0.1)
        x, z = space.centres[space.free][0]
        field = space.distance_field(x, z)
        assert np.isfinite(field.dist[space.free]).all(), s.scene_id


def test_v0_scenes_are_unchanged():
    # sha256 of v0's scene descriptions, taken before v1 existed (rooms, doors, objects of 30 scenes).
    got = hashlib.sha256(repr([(s.scene_id, s.split, s.index, s.rooms, s.doors, s.objects) for s in
                               (make_scene(sp, i) for sp in ("train", "test", "test_unseen") for i in range(10))]).encode())
    assert got.hexdigest() == "ea09c31d5e7a2d184ea5113185adbf8a5cb4f0ee5bd7414304d7280ed81df66b"


def test_unknown_version_lists_the_valid_ones():
    from rfsg.config import ConfigError

    with pytest.raises(ConfigError, match="Valid versions: v0, v1"):
        scenes.scene_of("v2", "test", 0)
    with pytest.raises(ValueError, match="v1/<split>/<index>"):
        get_scene("v1/test")
