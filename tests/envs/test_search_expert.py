"""env.expert=search (issue 22 item 3): the expert acts on what the agent has seen. Until the goal
position has been in view its actions do not depend on where the goal is; it scans a new room by
turning; and it reaches the goal in every shipped val episode."""

import dataclasses
import math

import numpy as np
import pytest

from rfsg.envs.episodes import episode_set_path, load_episodes
from rfsg.envs.task import STOP, TURN_LEFT, heading_error


def _env(**kw):
    from rfsg.envs.imagenav import ImageNavEnv

    return ImageNavEnv(split="val", resolution=64, seed=0, num_actions=4, detections=False, expert="search",
                       expert_stop_heading=15.0, max_steps=500, **kw)


def _run(env, episode, limit=500):
    env.reset(options={"episode": episode})
    actions, seen = [], []
    while True:
        seen.append(env._search is not None and env._search.goal_seen)
        a = env.oracle_action()
        actions.append(a)
        _, _, term, trunc, info = env.step(a)
        if term or trunc or len(actions) >= limit:
            return actions, seen, info


def _hidden_goal_pair(env):
    """An episode whose goal is out of sight from the start, and the same episode with its goal moved
    to another free cell that is also out of sight (the start and its view unchanged), such that the
    shortest path leaves the start in another direction."""
    for ep in load_episodes(episode_set_path("v1/val_hard")):
        env.reset(options={"episode": ep})
        if env._search.goal_seen:
            continue
        way = env._descend(env._field)[0]
        space = env._space
        free = space.centres[space.free]
        rng = np.random.default_rng(0)
        for c in free[rng.permutation(len(free))[:200]]:
            moved = dataclasses.replace(ep, goals=[{"position": [float(c[0]), 0.0, float(c[1])]}])
            env.reset(options={"episode": moved})
            far = math.hypot(c[0] - ep.goal_xz[0], c[1] - ep.goal_xz[1]) > 3.0
            if (far and not env._search.goal_seen and math.isfinite(env.geodesic_distance())
                    and env._descend(env._field)[0] != way):
                return ep, moved
    pytest.fail("no val_hard episode with a hidden goal")


def test_exploration_does_not_depend_on_the_goal():
    env = _env()
    try:
        ep, moved = _hidden_goal_pair(env)
        a1, s1, _ = _run(env, ep)
        a2, s2, _ = _run(env, moved)
        first = min(s1.index(True) if True in s1 else len(s1), s2.index(True) if True in s2 else len(s2))
        assert first >= 3  # several steps of search before either goal comes into view
        assert a1[:first] == a2[:first]
        assert a1[0] == TURN_LEFT  # a new room: it scans first
        # negative control: the shortest-path expert heads for the goal from the first step
        env.cfg.expert = "shortest"
        b1, _, _ = _run(env, ep, limit=1)
        b2, _, _ = _run(env, moved, limit=1)
        assert b1 != b2
    finally:
        env.close()


def test_search_expert_reaches_every_shipped_val_goal():
    env = _env()
    try:
        env.reset(seed=0)
        steps, failed = [], []
        for d in ("easy", "medium", "hard"):
            for ep in load_episodes(episode_set_path(f"v1/val_{d}")):
                actions, _, info = _run(env, ep)
                if not (actions[-1] == STOP and info["success"] == 1.0):
                    failed.append(ep.episode_id)
                assert math.degrees(heading_error(env.agent.dir, ep.goal_dir)) <= 15.0 + 1e-6
                steps.append(len(actions))
        assert not failed, failed
        assert len(steps) == 150
        assert np.mean(steps) > 30  # it searches: more steps than a shortest path to 1.5-10 m goals needs
    finally:
        env.close()


def _run_views(env, episode, limit=500):
    """Like _run, and per step whether the frame shares the goal's view (position in view, heading within 60 deg)."""
    env.reset(options={"episode": episode})
    seen, shared = [], []
    while True:
        seen.append(env._search.goal_seen)
        shared.append(env.goal_in_view() and math.degrees(env._angle()) <= 60.0 + 1e-6)
        a = env.oracle_action()
        _, _, term, trunc, info = env.step(a)
        if term or trunc or len(seen) >= limit:
            return seen, shared, info


def test_view_rule_counts_the_goal_seen_only_once_its_view_was_shared():
    """env.search_view_yaw=60: the goal is "seen" only after a frame that shares its view, and the expert
    still reaches every val easy goal; the position rule (180) calls it seen earlier in some episodes."""
    view, position = _env(search_view_yaw=60.0), _env()
    try:
        view.reset(seed=0)
        position.reset(seed=0)
        earlier, steps = 0, {"view": [], "position": []}
        for ep in load_episodes(episode_set_path("v1/val_easy")):
            seen, shared, info = _run_views(view, ep)
            assert info["success"] == 1.0, ep.episode_id
            for i, s in enumerate(seen):  # seen at step i: some frame up to it shared the view
                assert not s or any(shared[:i + 1]), ep.episode_id
            assert not any(seen[:1]) or shared[0]
            p_seen, _, _ = _run_views(position, ep)
            first = lambda flags: flags.index(True) if True in flags else len(flags)  # noqa: E731
            earlier += first(p_seen) < first(seen)
            steps["view"].append(len(seen))
            steps["position"].append(len(p_seen))
        assert earlier >= 5
        assert np.mean(steps["view"]) >= np.mean(steps["position"])
    finally:
        view.close()
        position.close()


def test_seen_within_ends_the_search_where_the_frame_shows_the_goal_but_not_its_position():
    """env.search_seen_within: 0.6 m in front of the goal camera, facing its way, the frame shows what the
    goal image shows while the goal position is behind the camera. The view rule alone keeps exploring
    there; with the radius the goal counts as seen, and the expert still reaches the goals."""
    picked = {}
    for within, want in ((0.0, False), (1.0, True)):
        env = _env(search_view_yaw=60.0, search_seen_within=within)
        try:
            env.reset(seed=0)
            for ep in load_episodes(episode_set_path("v1/val_easy")):
                env.reset(options={"episode": ep})
                d = env._goal_dir
                x, z = ep.goal_xz[0] + 0.6 * math.cos(d), ep.goal_xz[1] - 0.6 * math.sin(d)
                if env._search.goal_seen or not env._field.lookup(x, z) < 1.0:
                    continue
                env.place_agent(x, z, d)
                assert not env.goal_in_view(), ep.episode_id
                assert env._search.goal_seen is want, ep.episode_id
                picked[within] = ep.episode_id
                break
            else:
                pytest.fail("no val easy episode with a free cell 0.6 m in front of its goal camera")
            if within:
                for ep in load_episodes(episode_set_path("v1/val_easy"))[:8]:
                    assert _run(env, ep)[2]["success"] == 1.0, ep.episode_id
        finally:
            env.close()
    assert picked[0.0] == picked[1.0]
