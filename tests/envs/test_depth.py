"""The renderer's depth buffer in metres (``ImageNavEnv.view_depth``, the coarse depth target of rfsg
pretrain) against a 2-D ray cast of the scene's walls, and the per-cell means by hand."""

import math

import numpy as np

from rfsg.rl.pretrain import DEPTH_MAX, cell_depth


def first_wall_hit(walls: np.ndarray, origin, direction) -> float:
    """Distance along ``direction`` from ``origin`` to the nearest wall segment (naive loop)."""
    best = math.inf
    o, d = np.asarray(origin, float), np.asarray(direction, float)
    for a, b in walls:
        e = b - a
        den = d[0] * e[1] - d[1] * e[0]
        if abs(den) < 1e-12:
            continue
        w = a - o
        t = (w[0] * e[1] - w[1] * e[0]) / den
        u = (w[0] * d[1] - w[1] * d[0]) / den
        if t > 0 and 0 <= u <= 1:
            best = min(best, t)
    return best


def test_centre_depth_is_the_distance_to_the_wall_ahead():
    """At the image centre the view ray is horizontal, so where the id pass shows no object the depth
    equals the 2-D distance to the first wall along the heading (to a few cm: the centre 2 x 2 pixels
    straddle the axis; poses with an edge there are skipped); and a step forward takes exactly its length off every point's depth."""
    from rfsg.envs.imagenav import ImageNavEnv

    env = ImageNavEnv(split="val", resolution=64, seed=0, version="v1", detections=False)
    rng = np.random.default_rng(0)
    checked = 0
    try:
        env.reset(seed=0)
        walls = env._scene.wall_segments()
        free = env._space.centres[env._space.free]
        for x, z in free[rng.choice(len(free), 60, replace=False)]:
            heading = rng.uniform(-math.pi, math.pi)
            env.agent.pos, env.agent.dir = np.array([x, 0.0, z]), heading
            env.render_obs()
            depth, ids = env.view_depth(), env.obs_fb.read_ids()
            centre = depth[31:33, 31:33]
            if ids[30:34, 30:34].any() or np.ptp(centre) > 0.1:  # an object in front, or an edge (a doorway's)
                continue
            want = first_wall_hit(walls, (x, z), (math.cos(heading), -math.sin(heading)))
            assert abs(centre.mean() - want) < 0.05 + 0.02 * want, (x, z, heading, want, centre)
            checked += 1
        assert checked >= 20
        env.agent.pos, env.agent.dir = np.array([*free[0][:1], 0.0, free[0][1]]), 0.3
        env.render_obs()
        before = env.view_depth()
        env.agent.pos = env.agent.pos + 0.1 * env.agent.dir_vec
        env.render_obs()
        after = env.view_depth()
        centre = slice(28, 36)
        assert abs((before[centre, centre] - after[centre, centre]).mean() - 0.1) < 0.02
    finally:
        env.close()


def test_cell_depth_by_hand():
    depth = np.ones((32, 32), np.float32)
    depth[:16, 16:] = 3.0
    depth[16:, :8] = 50.0  # beyond DEPTH_MAX: counted as DEPTH_MAX
    got = cell_depth(depth)
    assert got.dtype == np.float16 and got.shape == (2, 2)
    np.testing.assert_allclose(got.astype(np.float32), [[1.0, 3.0], [(DEPTH_MAX + 1.0) / 2, 1.0]], rtol=1e-3)
