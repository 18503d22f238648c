"""The privileged training signals: goal_relative by hand, the env's infos, and the vectorised
collision check of the oracle against MiniWorld's own intersect()."""

import math

import numpy as np
import pytest

from rfsg.envs.supervision import GOAL_RELATIVE, goal_relative


@pytest.mark.parametrize("agent_dir,goal_xz,forward,left", [
    (0.0, (2.0, 0.0), 2.0, 0.0),            # facing +x, goal straight ahead
    (0.0, (0.0, -1.0), 0.0, 1.0),           # facing +x, -z is to the left (a left turn adds yaw)
    (math.pi / 2, (0.0, -3.0), 3.0, 0.0),   # facing -z
    (math.pi / 2, (1.0, 0.0), 0.0, -1.0),   # facing -z, +x is to the right
])
def test_goal_position_in_agent_frame(agent_dir, goal_xz, forward, left):
    v = goal_relative((0.0, 0.0), agent_dir, goal_xz, agent_dir + 0.5, 2.5, 1.0)
    assert len(v) == len(GOAL_RELATIVE)
    assert v[1] == pytest.approx(forward, abs=1e-6) and v[2] == pytest.approx(left, abs=1e-6)
    assert v[3] == pytest.approx(math.cos(0.5)) and v[4] == pytest.approx(math.sin(0.5))
    assert v[0] == pytest.approx(2.5) and v[5] == 0.0


def test_relative_heading_wraps_and_stop_bit():
    v = goal_relative((1.0, 1.0), 3.0, (1.0, 1.0), -3.0, 0.4, 1.0)
    dyaw = -6.0 + 2 * math.pi  # -3 - 3 wrapped into (-pi, pi]
    assert v[3] == pytest.approx(math.cos(dyaw)) and v[4] == pytest.approx(math.sin(dyaw))
    assert v[5] == 1.0


def test_env_infos_carry_the_expert_and_the_goal():
    from rfsg.envs.imagenav import ImageNavEnv

    env = ImageNavEnv(split="val", resolution=64, seed=3, num_actions=4, detections=False, supervision=True)
    try:
        _, info = env.reset(seed=3)
        for _ in range(300):
            assert info["expert_action"] == env.oracle_action()
            g = info["goal_relative"]
            assert g[0] == pytest.approx(env.geodesic_distance())
            facing = abs(math.atan2(g[4], g[3])) <= math.radians(env.cfg.stop_label_angle) + 1e-6
            assert g[5] == float(env.geodesic_distance() < env.cfg.success_distance and facing)
            # Euclidean distance to the goal never exceeds the geodesic one (up to a grid cell).
            assert math.hypot(g[1], g[2]) <= g[0] + 0.15
            _, _, term, trunc, info = env.step(info["expert_action"])
            if term or trunc:
                break
        assert term and info["success"] == 1.0  # following the labels reaches the goal
    finally:
        env.close()


def test_vectorised_collisions_equal_miniworld_intersect():
    from rfsg.envs.imagenav import ImageNavEnv

    from miniworld.miniworld import MiniWorldEnv  # its own loop over entities: the reference

    env = ImageNavEnv(split="test", resolution=64, seed=0, num_actions=4, detections=False)
    try:
        env.reset(seed=0)
        rng = np.random.default_rng(0)
        headings = np.linspace(0, 2 * np.pi, 12, endpoint=False)
        hits = 0
        for _ in range(400):
            pts = env.agent.pos[None] + 0.25 * np.stack([np.cos(headings), np.zeros(12), -np.sin(headings)], 1)
            ref = np.array([bool(MiniWorldEnv.intersect(env, env.agent, q, env.agent.radius)) for q in pts])
            assert np.array_equal(env._collides(pts), ref)
            hits += int(ref.sum())
            _, _, term, trunc, _ = env.step(int(rng.choice([1, 1, 1, 2, 3])))
            if term or trunc:
                env.reset()
        assert hits > 50  # the walk really ran into walls and objects
    finally:
        env.close()
