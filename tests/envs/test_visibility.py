"""rfsg.envs.visibility on hand-made floor plans, and the env's goal_in_view on a real scene."""

import math

import numpy as np

from rfsg.envs.visibility import in_field_of_view, line_of_sight, sees

# A wall along x = 1 from z = -2 to z = 2 with a doorway gap between z = -0.5 and z = 0.5.
WALLS = np.array([[[1.0, -2.0], [1.0, -0.5]], [[1.0, 0.5], [1.0, 2.0]]])


def test_walls_block_and_doorways_do_not():
    pts = np.array([[2.0, 0.0], [2.0, 1.5], [2.0, -1.5], [0.5, 1.5], [2.0, 1.0]])
    got = line_of_sight(WALLS, (0.0, 0.0), pts)
    # through the gap; blocked above; blocked below; same side; through the doorway's edge point
    assert got.tolist() == [True, False, False, True, True]


def test_field_of_view_by_hand():
    # heading 0 looks down +x; +90 degrees (left) looks down -z
    pts = np.array([[1.0, 0.0], [1.0, -0.99], [1.0, -1.01], [-1.0, 0.0], [0.0, -1.0]])
    assert in_field_of_view((0.0, 0.0), 0.0, pts, 90.0).tolist() == [True, True, False, False, False]
    assert in_field_of_view((0.0, 0.0), math.pi / 2, pts, 90.0).tolist() == [False, False, True, False, True]
    assert sees(WALLS, (0.0, 0.0), 0.0, np.array([[2.0, 0.0], [2.0, 1.9]]), 180.0).tolist() == [True, False]


def test_goal_in_view_on_a_real_scene():
    from rfsg.envs.episodes import episode_set_path, load_episodes
    from rfsg.envs.imagenav import ImageNavEnv

    env = ImageNavEnv(split="val", resolution=64, seed=0, num_actions=4, detections=False)
    try:
        ep = load_episodes(episode_set_path("v1/val_hard"))[0]
        env.reset(options={"episode": ep})
        gx, gz = ep.goal_xz
        # one step behind the goal pose, facing it: in view; facing away: not
        bx, bz = gx - 0.5 * math.cos(ep.goal_dir), gz + 0.5 * math.sin(ep.goal_dir)
        env.place_agent(bx, bz, ep.goal_dir)
        assert env.goal_in_view()
        env.place_agent(bx, bz, ep.goal_dir + math.pi)
        assert not env.goal_in_view()
        # a hard episode starts far away: from the start pose, some headings see the goal, or none
        # do and then no heading does through the walls
        sx, sz = ep.start_xz
        walls = env.scene.wall_segments()
        clear = bool(line_of_sight(walls, (sx, sz), np.array([[gx, gz]]))[0])
        seen = []
        for k in range(12):
            env.place_agent(sx, sz, k * math.pi / 6)
            seen.append(env.goal_in_view())
        assert any(seen) == clear
        assert not all(seen)
    finally:
        env.close()
