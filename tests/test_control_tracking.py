"""Cartesian tracking (seqspa.control.tracking): ramp, rotation log, convergence to a pose."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from seqspa.control import CartesianTracker, TrackingSettings, min_jerk_ramp, rotation_log
from seqspa.robot import HOME_Q, Robot


def test_min_jerk_ramp_endpoints_and_symmetry() -> None:
    assert min_jerk_ramp(-1.0) == 0.0 and min_jerk_ramp(0.0) == 0.0
    assert min_jerk_ramp(1.0) == pytest.approx(1.0) and min_jerk_ramp(2.0) == pytest.approx(1.0)
    assert min_jerk_ramp(0.5) == pytest.approx(0.5)
    s = np.linspace(0.0, 1.0, 11)
    assert np.all(np.diff([min_jerk_ramp(x) for x in s]) > 0)


@pytest.mark.parametrize("seed", range(5))
def test_rotation_log_matches_scipy(seed: int) -> None:
    rng = np.random.default_rng(seed)
    rotvec = rng.normal(size=3)
    rotvec *= rng.uniform(0.0, 3.1) / np.linalg.norm(rotvec)
    R = Rotation.from_rotvec(rotvec).as_matrix()
    np.testing.assert_allclose(rotation_log(R), rotvec, atol=1e-8)
    np.testing.assert_allclose(rotation_log(np.eye(3)), np.zeros(3), atol=1e-12)


def test_tracker_converges_to_a_nearby_pose() -> None:
    robot = Robot()
    goal = robot.fk(HOME_Q)
    goal[:3, 3] += [0.03, -0.02, 0.04]
    goal[:3, :3] = Rotation.from_rotvec([0.0, 0.0, 0.1]).as_matrix() @ goal[:3, :3]
    tracker = CartesianTracker(robot, HOME_Q, TrackingSettings())
    q = HOME_Q.copy()
    for _ in range(400):  # 4 s at 100 Hz; an ideal joint servo (q = q_cmd)
        q, _ = tracker.step(q, goal, np.zeros(6), 0.01)
    position_error, angle_error = tracker.pose_error(q, goal)
    assert position_error < 1e-3 and angle_error < 1e-3


def test_tracker_rejects_bad_input() -> None:
    with pytest.raises(ValueError, match="q_cmd"):
        CartesianTracker(Robot(), np.zeros(5))
    with pytest.raises(ValueError, match="position_gain"):
        TrackingSettings(position_gain=0.0)


def test_tracker_stops_a_joint_at_its_limit_and_keeps_tracking_with_the_others() -> None:
    """A TCP spinning about its own axis drives wrist 3 into its upper limit: the command stops
    there (rate 0), never leaves the range, and the TCP position is still held."""
    robot = Robot()
    q = HOME_Q.copy()
    q[5] = robot.limits.upper[5] - 0.1
    start = robot.fk(q)
    tracker = CartesianTracker(robot, q, TrackingSettings())
    spin = 1.0  # rad/s about the tool z axis
    for k in range(1, 201):  # 2 s at 100 Hz: 2 rad of spin, 0.1 rad of room
        desired = start.copy()
        desired[:3, :3] = start[:3, :3] @ Rotation.from_rotvec([0.0, 0.0, spin * k * 0.01]).as_matrix()
        twist = np.concatenate([np.zeros(3), spin * desired[:3, 2]])
        q, qd = tracker.step(q, desired, twist, 0.01)
        assert np.all(q >= robot.limits.lower) and np.all(q <= robot.limits.upper)
    assert q[5] == robot.limits.upper[5] and qd[5] == 0.0
    position_error, angle_error = tracker.pose_error(q, desired)
    assert position_error < 1e-3 and angle_error > 1.0
