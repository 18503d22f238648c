"""Top-down maps: layout, markers and path pixels, cached static layer."""

import time

import numpy as np

from rfsg.envs import maps
from rfsg.envs.episodes import episode_set_path, load_episodes
from rfsg.envs.scenes import get_scene


def test_map_draws_floor_walls_start_goal_and_path(tmp_path):
    ep = load_episodes(episode_set_path("test_medium"))[0]
    scene = get_scene(ep.scene_id)
    path = [ep.start_xz, ep.goal_xz]
    img = maps.render_topdown(ep.scene_id, path=path, episode=ep, scale=20)
    min_x, max_x, min_z, max_z = scene.bounds
    assert img.shape == (int(np.ceil((max_z - min_z + 1) * 20)), int(np.ceil((max_x - min_x + 1) * 20)), 3)
    colours = {tuple(c) for c in img.reshape(-1, 3)}
    for c in (maps.FLOOR, maps.WALL, maps.START, maps.GOAL, maps.PATH):
        assert c in colours
    (cx, cy), = maps.to_pixels(scene, 20, [ep.goal_xz])
    assert tuple(img[int(cy), int(cx)]) == maps.GOAL
    out = maps.save_png(img, tmp_path / "m.png")
    assert out.stat().st_size > 0


def test_per_frame_drawing_is_cheap_after_the_first():
    ep = load_episodes(episode_set_path("test_hard"))[0]
    maps.render_topdown(ep.scene_id, episode=ep)
    t = time.perf_counter()
    for k in range(20):
        maps.render_topdown(ep.scene_id, path=[ep.start_xz, (ep.start_xz[0] + 0.01 * k, ep.start_xz[1])], episode=ep)
    assert (time.perf_counter() - t) / 20 < 0.02


def test_map_from_env(env):
    env.reset(seed=2)
    env.step(1)
    img = maps.render_topdown(env, path=[env.episode.start_xz, (env.agent.pos[0], env.agent.pos[2])])
    assert maps.AGENT in {tuple(c) for c in img.reshape(-1, 3)}
