"""The grasp stages' elbow check: a TCP path that IK follows only by straightening the elbow (the
edge of the reach, where the loop's DLS tracker cannot follow it) blocks the stages as a hit does."""

from __future__ import annotations

import math

import numpy as np
import pytest

from seqspa.planning import Planner, PlannerSettings


def _straightening_path(robot) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """TCP poses (41, 4, 4) of an arm whose elbow straightens from 0.4 rad to 0, their times (s) and
    the joint path (41, 6) rad."""
    qs = np.array([[0.5, -0.3, elbow, -0.6, -1.8, 1.3] for elbow in np.linspace(0.4, 0.0, 41)])
    return np.array([robot.fk(q) for q in qs]), np.linspace(0.0, 1.0, 41), qs


def test_a_path_through_the_straight_elbow_is_blocked_where_the_elbow_passes_the_bound(robot) -> None:
    poses, times, qs = _straightening_path(robot)
    unchecked = Planner(robot, PlannerSettings(min_abs_sin_elbow=0.0))
    assert unchecked.first_hit_along(poses, times, qs[0], 0.0, []) == math.inf
    bound = PlannerSettings().min_abs_sin_elbow
    assert bound > 0.0
    checked = Planner(robot, PlannerSettings())
    first = next(k for k, q in enumerate(qs) if abs(math.sin(q[2])) < bound)
    assert checked.first_hit_along(poses, times, qs[0], 0.0, []) == pytest.approx(times[first])
    # a path that keeps its elbow bent is clear
    assert checked.first_hit_along(poses[:20], times[:20], qs[0], 0.0, []) == math.inf


@pytest.mark.parametrize("value", [-0.1, 1.0, math.nan])
def test_a_bad_elbow_bound_is_refused_by_name(robot, value: float) -> None:
    with pytest.raises(ValueError, match="min_abs_sin_elbow"):
        Planner(robot, PlannerSettings(min_abs_sin_elbow=value))
