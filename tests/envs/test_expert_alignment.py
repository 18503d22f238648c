"""Issue 22, item 1: a STOP the camera can see. The aligned expert turns to the goal view's heading
before it STOPs, so its last frame is close to the goal image; the supervision head's STOP bit is a
view match; near starts make the expert turn before it STOPs."""

import math

import numpy as np
import pytest

from rfsg.config import ConfigError, load_config
from rfsg.envs.episodes import episode_set_path, load_episodes
from rfsg.envs.supervision import goal_relative
from rfsg.envs.task import STOP, TURN_LEFT, TURN_RIGHT, heading_error


def _play_expert(env, episode):
    obs, info = env.reset(options={"episode": episode})
    while True:
        obs, _, term, trunc, info = env.step(env.oracle_action())
        if term or trunc:
            return obs, info


def _final_frames(heading: float, episodes):
    from rfsg.envs.imagenav import ImageNavEnv

    env = ImageNavEnv(split="val", resolution=64, seed=0, num_actions=4, detections=False,
                      expert_stop_heading=heading)
    try:
        env.reset(seed=0)
        out = []
        for ep in episodes:
            obs, info = _play_expert(env, ep)
            err = np.abs(obs["rgb"].astype(np.float64) - obs["imagegoal"].astype(np.float64)).mean()
            out.append((err, math.degrees(heading_error(env.agent.dir, ep.goal_dir)), info["success"]))
        return out
    finally:
        env.close()


def test_aligned_expert_ends_on_the_goal_view():
    episodes = load_episodes(episode_set_path("v1/val_easy"))[:12]
    aligned, plain = _final_frames(15.0, episodes), _final_frames(0.0, episodes)
    assert all(s == 1.0 for _, _, s in aligned + plain)  # both reach the goal
    assert max(h for _, h, _ in aligned) <= 15.0 + 1e-6  # within half a turn step, every episode
    assert np.mean([h for _, h, _ in plain]) > 45.0  # the heading-free expert stops at any heading
    err_aligned, err_plain = np.mean([e for e, _, _ in aligned]), np.mean([e for e, _, _ in plain])
    assert err_aligned < 0.6 * err_plain, (err_aligned, err_plain)


def test_expert_turns_in_place_the_short_way_then_stops():
    from rfsg.envs.imagenav import ImageNavEnv

    env = ImageNavEnv(split="val", resolution=64, seed=0, num_actions=4, detections=False, expert_stop_heading=15.0)
    try:
        ep = load_episodes(episode_set_path("v1/val_easy"))[0]
        env.reset(options={"episode": ep})
        gx, gz = ep.goal_xz
        for offset, first in ((math.radians(100), TURN_RIGHT), (math.radians(-100), TURN_LEFT)):
            env.place_agent(gx, gz, ep.goal_dir + offset)
            actions = []
            for _ in range(8):
                a = env.oracle_action()
                actions.append(a)
                if a == STOP:
                    break
                env.step(a)
            assert actions[0] == first and actions[-1] == STOP
            assert len(actions) - 1 == round(100 / 30)  # 3 turns leave 10 degrees
            assert math.degrees(heading_error(env.agent.dir, ep.goal_dir)) <= 15.0 + 1e-6
    finally:
        env.close()


def test_expert_stop_heading_below_half_a_turn_is_an_error():
    with pytest.raises(ConfigError, match="expert_stop_heading"):
        load_config(None, ["env.expert_stop_heading=10"])  # turn 30: 15 is the nearest reachable error
    load_config(None, ["env.expert_stop_heading=15"])


@pytest.mark.parametrize("dyaw_deg,angle,want", [(0, 30, 1.0), (29, 30, 1.0), (31, 30, 0.0), (-40, 60, 1.0),
                                                 (-179, 180, 1.0)])
def test_stop_bit_is_a_view_match(dyaw_deg, angle, want):
    v = goal_relative((0.0, 0.0), 0.0, (0.5, 0.0), math.radians(dyaw_deg), 0.5, 1.0, math.radians(angle))
    assert v[5] == want
    far = goal_relative((0.0, 0.0), 0.0, (1.5, 0.0), math.radians(dyaw_deg), 1.5, 1.0, math.radians(angle))
    assert far[5] == 0.0


def test_env_stop_label_follows_the_heading():
    from rfsg.envs.imagenav import ImageNavEnv

    env = ImageNavEnv(split="val", resolution=64, seed=0, num_actions=4, detections=False, supervision=True)
    try:
        ep = load_episodes(episode_set_path("v1/val_easy"))[0]
        env.reset(options={"episode": ep})
        gx, gz = ep.goal_xz
        labels = {}
        for deg in (0, 20, 40, 180):
            env.place_agent(gx, gz, ep.goal_dir + math.radians(deg))
            _, _, _, _, info = env.step(TURN_LEFT)
            env.step(TURN_RIGHT)  # back; the label is read after the turn pair below
            _, _, _, _, info = env.step(TURN_LEFT)
            _, _, _, _, info = env.step(TURN_RIGHT)
            labels[deg] = info["goal_relative"][5]
        assert labels == {0: 1.0, 20: 1.0, 40: 0.0, 180: 0.0}
    finally:
        env.close()


def test_near_starts_make_the_expert_turn_before_it_stops():
    from rfsg.envs.imagenav import ImageNavEnv

    env = ImageNavEnv(split="train", resolution=64, seed=5, num_actions=4, detections=False, supervision=True,
                      expert_stop_heading=15.0, near_start_fraction=1.0, num_scenes=20)
    try:
        turned_first = 0
        for k in range(12):
            _, info = env.reset(seed=5) if k == 0 else env.reset()
            assert env.geodesic_distance() < env.cfg.success_distance
            assert env.episode.info["near_start"]
            actions = [info["expert_action"]]
            while actions[-1] != STOP:
                _, _, term, trunc, info = env.step(actions[-1])
                actions.append(info["expert_action"])
                assert len(actions) < 40
            turned_first += actions[0] in (TURN_LEFT, TURN_RIGHT)
            assert math.degrees(heading_error(env.agent.dir, env.episode.goal_dir)) <= 15.0 + 1e-6
        assert turned_first >= 6  # random headings: most starts face away from the goal view
    finally:
        env.close()
