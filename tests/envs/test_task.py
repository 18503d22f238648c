"""Success, SPL and reward arithmetic on hand-made cases."""

import math

import pytest

from rfsg.envs import task


def test_success_needs_stop_and_distance_below_threshold():
    assert task.is_success(True, 0.99, 1.0)
    assert not task.is_success(True, 1.0, 1.0)  # Habitat: strictly closer than success_distance
    assert not task.is_success(False, 0.1, 1.0)


@pytest.mark.parametrize("success, shortest, path, expected", [
    (True, 4.0, 4.0, 1.0),
    (True, 4.0, 8.0, 0.5),
    (True, 4.0, 2.0, 1.0),  # stopping early inside the radius: p < l gives 1, not 2
    (False, 4.0, 4.0, 0.0),
    (True, 3.0, 12.0, 0.25),
])
def test_spl(success, shortest, path, expected):
    assert task.spl(success, shortest, path) == pytest.approx(expected)


def test_soft_spl():
    # max(0, 1 - 1/4) * 4 / max(4, 8) = 0.75 * 0.5
    assert task.soft_spl(1.0, 4.0, 8.0) == pytest.approx(0.375)
    assert task.soft_spl(5.0, 4.0, 2.0) == 0.0  # ended farther than it started


@pytest.mark.parametrize("success, path, expected", [(True, 0.0, 1.0), (True, 3.5, 1.0), (False, 0.0, 0.0),
                                                     (False, 2.0, 0.0)])
def test_spl_with_start_at_goal_is_success(success, path, expected):
    # l = 0: habitat's convention SPL = S, whatever was walked (no ZeroDivisionError).
    assert task.spl(success, 0.0, path) == expected


def test_soft_spl_with_start_at_goal():
    assert task.soft_spl(0.0, 0.0, 0.0) == 1.0
    assert task.soft_spl(0.0, 0.0, 2.5) == 1.0  # back on the goal after a detour
    assert task.soft_spl(0.3, 0.0, 1.0) == 0.0  # progress term's limit for l -> 0 with d_T > 0
    # Continuous in l away from 0: a tiny l behaves like an ordinary episode.
    assert task.soft_spl(0.0, 1e-9, 1.0) == pytest.approx(1e-9)


def test_spl_rejects_negative_lengths():
    with pytest.raises(ValueError, match="must be >= 0"):
        task.spl(True, -1.0, 2.0)
    with pytest.raises(ValueError, match="must be >= 0"):
        task.soft_spl(0.0, 2.0, -0.5)


def test_heading_error_wraps():
    assert task.heading_error(0.1, -0.1) == pytest.approx(0.2)
    assert task.heading_error(math.pi - 0.1, -math.pi + 0.1) == pytest.approx(0.2)
    assert task.heading_error(0.0, math.pi) == pytest.approx(math.pi)


def test_distance_to_view_switches_to_angle_inside_radius():
    assert task.distance_to_view(3.0, 0.5, 1.0) == pytest.approx(3.0 + math.pi)
    assert task.distance_to_view(0.8, 0.5, 1.0) == pytest.approx(1.3)


def test_habitat_reward_pays_success_bonus():
    assert task.habitat_reward(3.0, 2.75, False, -0.01, 2.5) == pytest.approx(0.24)
    assert task.habitat_reward(0.5, 0.5, True, -0.01, 2.5) == pytest.approx(2.49)


def test_view_match_and_official_bug():
    w, max_angle = 0.5, math.radians(25)
    assert task.view_match(True, 0.5, math.radians(10), 1.0, w, max_angle) == 1.0
    assert task.view_match(True, 0.5, math.radians(40), 1.0, w, max_angle) == 0.5
    assert task.view_match(False, 0.5, 0.0, 1.0, w, max_angle) == 0.0
    # The official code reads a radius of 0 m, so the bonus is never paid.
    assert task.view_match(True, 0.5, 0.0, 0.0, w, max_angle) == 0.0
    assert task.distance_to_view_reward(1.5, 1.5, 1.0, -0.01, 2.5) == pytest.approx(2.49)
