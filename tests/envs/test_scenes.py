"""Procedural apartments: determinism, layout ranges, connectivity, textures, splits, errors."""

from collections import deque

import numpy as np
import pytest

from rfsg.config import ConfigError
from rfsg.envs import scenes
from rfsg.envs.scenes import make_scene


def _connected(scene) -> bool:
    adj = {i: set() for i in range(len(scene.rooms))}
    for d in scene.doors:
        adj[d.a].add(d.b)
        adj[d.b].add(d.a)
    seen, todo = {0}, deque([0])
    while todo:
        for j in adj[todo.popleft()] - seen:
            seen.add(j)
            todo.append(j)
    return len(seen) == len(scene.rooms)


def test_same_seed_same_scene():
    make_scene.cache_clear()
    a = make_scene("train", 7)
    make_scene.cache_clear()
    assert make_scene("train", 7) == a
    assert make_scene("train", 8) != a


@pytest.mark.parametrize("split", scenes.SPLITS)
def test_layouts_are_in_range_connected_and_indoor(split):
    layout = scenes.LAYOUTS[split]
    loops = 0
    for i in range(25):
        s = make_scene(split, i)
        assert layout.rooms[0] <= len(s.rooms) <= layout.rooms[1] == max(layout.rooms)
        assert len(s.rooms) == scenes.num_rooms(split, i)
        for r in s.rooms:
            for side in (r.max_x - r.min_x, r.max_z - r.min_z):
                assert layout.room_size[0] - 0.05 <= side <= layout.room_size[1] + 0.05
            assert r.wall_tex in layout.wall and r.floor_tex in layout.floor and r.ceil_tex in layout.ceil
        assert _connected(s)
        loops += len(s.doors) > len(s.rooms) - 1
        assert 5 <= len(s.objects) <= 25
        centres = np.array([d.center for d in s.doors])
        for o in s.objects:
            assert np.min(np.linalg.norm(centres - (o.x, o.z), axis=1)) >= o.radius + 1.4
    assert loops > 0, "some apartments should have loops"


def test_textures_are_indoor_and_test_unseen_holds_out():
    for banned in ("lava", "water", "grass", "slime"):
        assert not any(banned in t for t in scenes.TEXTURES)
    seen = set(scenes.WALL_TEXTURES + scenes.FLOOR_TEXTURES + scenes.CEIL_TEXTURES)
    unseen = set(scenes.HELD_OUT_WALL_TEXTURES + scenes.HELD_OUT_FLOOR_TEXTURES + scenes.HELD_OUT_CEIL_TEXTURES)
    assert unseen - seen, "some textures appear only in test_unseen"
    for r in make_scene("test_unseen", 0).rooms:
        assert (r.wall_tex, r.floor_tex, r.ceil_tex) in [(w, f, c) for w in scenes.HELD_OUT_WALL_TEXTURES
                                                         for f in scenes.HELD_OUT_FLOOR_TEXTURES for c in scenes.HELD_OUT_CEIL_TEXTURES]
    # Each role (wall/floor/ceiling) of test_unseen uses textures that role never uses in training.
    assert not set(scenes.HELD_OUT_WALL_TEXTURES) & set(scenes.WALL_TEXTURES)
    assert not set(scenes.HELD_OUT_FLOOR_TEXTURES) & set(scenes.FLOOR_TEXTURES)
    assert not set(scenes.HELD_OUT_CEIL_TEXTURES) & set(scenes.CEIL_TEXTURES)


def test_test_unseen_is_larger():
    area = lambda s: sum((r.max_x - r.min_x) * (r.max_z - r.min_z) for r in s.rooms)  # noqa: E731
    assert np.mean([area(make_scene("test_unseen", i)) for i in range(20)]) > 1.5 * np.mean(
        [area(make_scene("test", i)) for i in range(20)])


def test_split_seeds_are_disjoint():
    ranges = sorted((scenes.scene_seed(s, 0), scenes.scene_seed(s, scenes.SPLIT_SEED_BASE["val"] - 1)) for s in scenes.SPLITS)
    assert all(hi < next_lo for (_, hi), (next_lo, _) in zip(ranges, ranges[1:]))


def test_unknown_split_and_texture_list_valid_values():
    with pytest.raises(ConfigError, match="Valid splits: train, val, test, test_unseen"):
        make_scene("training", 0)
    with pytest.raises(ConfigError, match="Valid indoor textures: .*brick_wall_1"):
        scenes.check_texture("lava_1")
    with pytest.raises(ValueError, match="<split>/<index>"):
        scenes.get_scene("test-3")


def test_wall_segments_match_miniworld(env):
    """The analytic wall segments are the ones MiniWorld collides against."""
    s = make_scene("test", 4)
    env.reset(options={"episode": _episode_in(s)})
    def key(seg):  # an unordered pair of end points
        return tuple(sorted(tuple(np.round(p, 6)) for p in seg))

    ours = {key(seg) for seg in s.wall_segments()}
    theirs = {key(seg[:, [0, 2]]) for seg in env.wall_segs}
    assert ours == theirs


def test_object_radii_match_miniworld_meshes():
    from rfsg.envs._gl import import_miniworld

    import_miniworld()
    import pyglet
    from miniworld.entity import MeshEnt

    window = pyglet.window.Window(width=1, height=1, visible=False)  # a GL context for the mesh textures
    try:
        for kind in scenes.CLASSES:
            if kind == "box":
                continue
            for color in (("red", "blue") if kind in ("key", "ball") else ("",)):
                mesh = f"{kind}_{color}" if color else kind
                assert MeshEnt(mesh, height=0.5).radius == pytest.approx(0.5 * scenes.RADIUS_PER_HEIGHT[kind], rel=1e-5)
    finally:
        window.close()


def _episode_in(scene):
    from rfsg.envs.episodes import sample_episode
    from rfsg.envs.geodesic import FreeSpace

    ep, _ = sample_episode(scene, FreeSpace(scene, 0.2), np.random.default_rng(0), "t", min_distance=1.5,
                           max_distance=10, hfov=90, min_view_depth=1.5)
    return ep
