"""LinearMove: a min-jerk straight move of the TCP position (LIFT, HOLD, RETREAT, evasions)."""

from __future__ import annotations

import numpy as np
import pytest

from seqspa.control.linear_move import LinearMove


def test_the_move_starts_and_ends_where_it_says_and_holds_after():
    move = LinearMove.between(1.0, [0.1, 0.2, 0.3], [0.1, 0.0, 0.5], 0.8)
    assert move.t_end_s == pytest.approx(1.8)
    np.testing.assert_allclose(move.position(0.5), [0.1, 0.2, 0.3])
    np.testing.assert_allclose(move.position(1.4), [0.1, 0.1, 0.4])  # the ramp is symmetric
    np.testing.assert_allclose(move.position(3.0), [0.1, 0.0, 0.5])
    np.testing.assert_allclose(move.velocity(0.9), 0.0)
    np.testing.assert_allclose(move.velocity(2.0), 0.0)


def test_the_velocity_is_the_derivative_of_the_position():
    move = LinearMove.between(0.0, [0.0, 0.0, 0.0], [0.2, -0.1, 0.05], 0.6)
    h = 1e-6
    for t in np.linspace(0.01, 0.59, 13):
        fd = (move.position(t + h) - move.position(t - h)) / (2 * h)
        np.testing.assert_allclose(move.velocity(t), fd, atol=1e-7)
    # min-jerk peak speed: 1.875 d / T at mid-time
    peak = 1.875 * np.linalg.norm([0.2, -0.1, 0.05]) / 0.6
    assert np.linalg.norm(move.velocity(0.3)) == pytest.approx(peak)


@pytest.mark.parametrize(
    ("p0", "p1", "duration", "match"),
    [
        ([0, 0, np.nan], [0, 0, 1], 1.0, "finite"),
        ([0, 0, 0], [0, np.inf, 1], 1.0, "finite"),
        ([0, 0, 0], [0, 0, 1], 0.0, "duration_s"),
        ([0, 0, 0], [0, 0, 1], -1.0, "duration_s"),
    ],
)
def test_bad_moves_are_refused(p0, p1, duration, match):
    with pytest.raises(ValueError, match=match):
        LinearMove.between(0.0, p0, p1, duration)
    with pytest.raises(ValueError):
        LinearMove.between(0.0, [0, 0], [0, 0, 1], 1.0)  # wrong shape


def test_a_move_started_at_a_velocity_keeps_it_and_still_ends_at_rest_at_its_goal():
    """An evasion begun while the arm brakes: position and velocity continuous at the start, the goal
    reached at rest, zero acceleration at both ends, the velocity the derivative of the position."""
    v0 = np.array([-0.4, 0.03, -0.3])
    move = LinearMove.between(2.0, [0.1, 0.5, 0.3], [0.1, 0.4, 0.4], 0.5, v0)
    np.testing.assert_allclose(move.position(2.0), [0.1, 0.5, 0.3])
    np.testing.assert_allclose(move.velocity(2.0), v0)
    np.testing.assert_allclose(move.position(2.5), [0.1, 0.4, 0.4], atol=1e-12)
    np.testing.assert_allclose(move.velocity(2.5), 0.0, atol=1e-12)
    h = 1e-6
    for t in (2.0 + h, 2.5 - h):  # no acceleration step where the move begins or ends
        acceleration = (move.velocity(t + h) - move.velocity(t - h)) / (2 * h)
        np.testing.assert_allclose(acceleration, 0.0, atol=1e-3)
    for t in np.linspace(2.01, 2.49, 9):
        fd = (move.position(t + h) - move.position(t - h)) / (2 * h)
        np.testing.assert_allclose(move.velocity(t), fd, atol=1e-7)
    # it carries on along v0 before turning to the goal: the first stretch goes the way it was going
    assert float(np.dot(move.position(2.05) - move.position(2.0), v0)) > 0.0
    with pytest.raises(ValueError, match="finite"):
        LinearMove.between(0.0, [0, 0, 0], [0, 0, 1], 1.0, [np.nan, 0.0, 0.0])


def test_positions_at_many_times_are_the_positions_one_by_one():
    move = LinearMove.between(1.0, [0.1, 0.5, 0.3], [0.2, 0.4, 0.4], 0.6, [-0.3, 0.1, 0.2])
    times = np.linspace(0.8, 1.9, 23)  # before, during and after the move
    expected = np.array([move.position(float(t)) for t in times])
    np.testing.assert_allclose(move.positions(times), expected, rtol=0.0, atol=1e-15)
