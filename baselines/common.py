"""What the reactive baselines share: the controller interface, goal tolerances and DLS kinematics.

Poses are 4x4 matrices in the world (= UR5 base) frame; twists are (v; w), v in m/s and w in rad/s,
world-aligned, at the TCP origin (as :mod:`seqspa.control.tracking`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Protocol

import numpy as np
from numpy.typing import ArrayLike, NDArray

from seqspa.arrays import joint_vector, pose_matrix
from seqspa.control.tracking import rotation_log
from seqspa.robot import Robot

__all__ = [
    "GoalTolerance",
    "ReactiveController",
    "at_goal",
    "dls_joint_velocity",
    "pose_error",
]


class ReactiveController(Protocol):
    """A per-cycle controller that drives the TCP onto a moving goal pose (no planner, no loop).

    The caller owns the clock and the loop: it calls :meth:`reset` once with the arm's state, then
    :meth:`command` every control period with the measured state and the current goal, and sends the
    returned (q_cmd, qd_cmd) to the arm (position + velocity control). :meth:`at_goal` tells when to
    switch stage (e.g. PREGRASP -> APPROACH).
    """

    def reset(self, q: ArrayLike, qd: ArrayLike) -> None:
        """Start from joint positions q (6,) rad and velocities qd (6,) rad/s."""
        ...

    def command(
        self,
        t: float,
        q_meas: ArrayLike,
        qd_meas: ArrayLike,
        X_goal: ArrayLike,
        twist_goal: ArrayLike,
        dt: float,
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """The command (q_cmd (6,) rad, qd_cmd (6,) rad/s) for the period [t, t + dt].

        Args:
            t: absolute time, s.
            q_meas, qd_meas: measured joints (6,) rad and rates (6,) rad/s.
            X_goal: (4, 4) goal TCP pose world_T_tcp at t.
            twist_goal: (6,) the goal pose's twist (v m/s; w rad/s).
            dt: control period, s (> 0).
        """
        ...

    def at_goal(self, q: ArrayLike, qd: ArrayLike, X_goal: ArrayLike, twist_goal: ArrayLike) -> bool:
        """True when the TCP at (q, qd) is on the goal pose, moving with it (within the tolerances)."""
        ...


@dataclass(frozen=True)
class GoalTolerance:
    """When a TCP counts as on a moving goal (the framework's approach tolerances, METHOD 10.2)."""

    position_m: float = 0.01  # TCP position error, m
    angle_rad: float = math.radians(3.0)  # TCP orientation error, rad
    speed_mps: float = 0.05  # TCP linear velocity error against the goal's, m/s


def require_positive(settings: object, names: tuple[str, ...]) -> None:
    """Raise ValueError naming the first field of ``settings`` (a dataclass) among ``names`` not > 0."""
    for name in names:
        value = getattr(settings, name)
        if not value > 0.0:
            raise ValueError(f"{type(settings).__name__}.{name} must be > 0, got {value}")


def pose_error(robot: Robot, q: ArrayLike, X_goal: ArrayLike) -> tuple[float, float]:
    """(position error m, orientation error rad) of the TCP at q (6,) against X_goal (4, 4)."""
    pose = robot.fk(q)
    X = pose_matrix(X_goal, "X_goal")
    return (
        float(np.linalg.norm(X[:3, 3] - pose[:3, 3])),
        float(np.linalg.norm(rotation_log(X[:3, :3] @ pose[:3, :3].T))),
    )


def at_goal(
    robot: Robot,
    tolerance: GoalTolerance,
    q: ArrayLike,
    qd: ArrayLike,
    X_goal: ArrayLike,
    twist_goal: ArrayLike,
) -> bool:
    """True when the TCP at (q, qd) is within ``tolerance`` of the moving goal."""
    q = joint_vector(q, "q")
    position, angle = pose_error(robot, q, X_goal)
    if position > tolerance.position_m or angle > tolerance.angle_rad:
        return False
    v = (robot.jacobian(q) @ joint_vector(qd, "qd"))[:3]
    return float(np.linalg.norm(v - joint_vector(twist_goal, "twist_goal")[:3])) <= tolerance.speed_mps


def dls_joint_velocity(robot: Robot, q: ArrayLike, twist: ArrayLike, damping: float) -> NDArray[np.float64]:
    """Joint rates (6,) rad/s giving the TCP twist (6,) at q, by damped least squares (damping mu)."""
    J = robot.jacobian(q)
    return J.T @ np.linalg.solve(J @ J.T + damping**2 * np.eye(6), np.asarray(twist, dtype=np.float64))
