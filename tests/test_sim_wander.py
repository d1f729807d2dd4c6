"""Condition 10's wander path: a closed smooth curve, traversed at its speed, in its ranges."""

from __future__ import annotations

import numpy as np
import pytest

from seqspa.sim.conditions import make_episode
from seqspa.sim.wander import WanderPath


@pytest.fixture(params=range(6))
def path(request) -> WanderPath:
    spec = make_episode(10, "sugar_box", request.param)
    assert spec.wander is not None
    return spec.wander


def test_the_velocity_is_the_derivative_of_the_position_at_the_speed(path: WanderPath) -> None:
    for t in (0.0, 1.3, 7.7, 21.0):
        dt = 1e-4
        numeric = (path.position(t + dt) - path.position(t - dt)) / (2 * dt)
        np.testing.assert_allclose(path.velocity(t), numeric, atol=2e-3)
        assert np.linalg.norm(path.velocity(t)) == pytest.approx(path.speed(t))


def test_the_distance_integrates_the_speed_and_the_curve_closes(path: WanderPath) -> None:
    times = np.linspace(0.0, 12.0, 4001)
    speeds = np.array([path.speed(t) for t in times])
    integral = float(np.sum(0.5 * (speeds[1:] + speeds[:-1]) * np.diff(times)))
    assert path.distance(12.0) == pytest.approx(integral, rel=1e-6)
    curve = path.curve(np.array([0.0, 2 * np.pi]))
    np.testing.assert_allclose(curve[0], curve[1], atol=1e-12)
    # the tangent never vanishes (no cusps): |g'| >= min(a, b) / 2
    theta = np.linspace(0.0, 2 * np.pi, 2000)
    assert np.linalg.norm(path.tangent(theta), axis=1).min() >= 0.5 * min(path.axes) - 1e-12


def test_the_path_moves_in_its_direction_along_the_curve(path: WanderPath) -> None:
    # after a small step the target is where the curve goes from its start, in `direction`
    t = 0.2
    moved = path.position(t) - path.position(0.0)
    tangent = path.tangent(np.array([path.theta0]))[0]
    assert float(moved @ tangent) * path.direction > 0.0
