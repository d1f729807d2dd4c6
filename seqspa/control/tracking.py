"""Resolved-rate Cartesian tracking of a moving TCP pose (METHOD.md section 11).

The controller: xi = xi_ff + [K_p (p_d - p); K_o log(R_d R^T)^v], qd = J^+_DLS xi (damping mu), each
joint rate clipped to ``max_joint_velocity``, and the joint command integrated as
q_cmd <- clip(q_cmd + qd dt, lower, upper): a joint at its limit stops there. Poses are 4x4
matrices in the world (= UR5 base) frame; twists are (v; w) with v in m/s and w in rad/s,
world-aligned, at the TCP origin.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from seqspa.robot import Robot

__all__ = ["CartesianTracker", "TrackingSettings", "min_jerk_ramp", "rotation_log"]


@dataclass(frozen=True)
class TrackingSettings:
    """Gains and limits of the Cartesian controller (METHOD 11)."""

    position_gain: float = 5.0  # K_p, 1/s
    orientation_gain: float = 5.0  # K_o, 1/s
    damping: float = 0.01  # mu of the damped least-squares pseudo-inverse
    max_joint_velocity: float = 1.5  # per-joint clip of qd, rad/s
    max_linear_speed: float = 0.5  # clip of the commanded TCP speed, m/s

    def __post_init__(self) -> None:
        for name in (
            "position_gain",
            "orientation_gain",
            "damping",
            "max_joint_velocity",
            "max_linear_speed",
        ):
            if not getattr(self, name) > 0.0:
                raise ValueError(f"TrackingSettings.{name} must be > 0, got {getattr(self, name)}")


def min_jerk_ramp(s: float | NDArray[np.float64]) -> float | NDArray[np.float64]:
    """sigma(s) = 10 s^3 - 15 s^4 + 6 s^5 for s clipped to [0, 1] (dimensionless; a float, or an
    array of them elementwise)."""
    if np.ndim(s):
        u = np.clip(np.asarray(s, dtype=np.float64), 0.0, 1.0)
        return u * u * u * (10.0 + u * (-15.0 + 6.0 * u))
    s = min(max(float(s), 0.0), 1.0)
    return s * s * s * (10.0 + s * (-15.0 + 6.0 * s))


def min_jerk_ramp_rate(s: float) -> float:
    """d sigma / d s = 30 s^2 (1 - s)^2 for s in [0, 1], else 0."""
    if s <= 0.0 or s >= 1.0:
        return 0.0
    return 30.0 * s * s * (1.0 - s) * (1.0 - s)


def rotation_log(rotation: ArrayLike) -> NDArray[np.float64]:
    """The rotation vector (3,) of a rotation matrix (3, 3): axis * angle, rad."""
    R = np.asarray(rotation, dtype=np.float64)
    cos = min(1.0, max(-1.0, 0.5 * (np.trace(R) - 1.0)))
    angle = math.acos(cos)
    vee = np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    if angle < 1e-9:
        return 0.5 * vee
    if math.pi - angle < 1e-6:  # near pi: the axis from the symmetric part
        axis = np.sqrt(np.maximum((np.diag(R) + 1.0) / 2.0, 0.0))
        axis *= np.sign(np.where(vee == 0.0, 1.0, vee))
        return angle * axis / max(float(np.linalg.norm(axis)), 1e-12)
    return angle / (2.0 * math.sin(angle)) * vee


class CartesianTracker:
    """Resolved-rate tracker that integrates a joint command towards a moving TCP pose.

    Args:
        robot: the arm model (FK and Jacobian of the TCP).
        q_cmd: (6,) initial joint command, rad.
        settings: gains and limits.
    """

    def __init__(self, robot: Robot, q_cmd: ArrayLike, settings: TrackingSettings | None = None) -> None:
        self.robot = robot
        self.settings = settings or TrackingSettings()
        self.q_cmd = np.array(q_cmd, dtype=np.float64)
        self.qd_cmd = np.zeros(6)
        self._damping_eye = self.settings.damping**2 * np.eye(6)  # mu^2 I of the DLS inverse
        self._fk_memo: tuple[bytes, NDArray[np.float64]] | None = None  # (q's bytes, TCP pose)
        if self.q_cmd.shape != (6,):
            raise ValueError(f"q_cmd must have shape (6,), got {self.q_cmd.shape}")

    def _fk(self, q: NDArray[np.float64]) -> NDArray[np.float64]:
        """The TCP pose (4, 4) at q (6,) rad; the last one is kept (the error check and the step of
        a control period take it at the same measured joints)."""
        key = q.tobytes()
        if self._fk_memo is None or self._fk_memo[0] != key:
            self._fk_memo = (key, self.robot.fk(q))
        return self._fk_memo[1]

    def pose_error(self, q: ArrayLike, desired: ArrayLike) -> tuple[float, float]:
        """Position error (m) and orientation error (rad) of the TCP at q against ``desired`` (4, 4)."""
        pose = self._fk(np.asarray(q, dtype=np.float64))
        T = np.asarray(desired, dtype=np.float64)
        return (
            float(np.linalg.norm(T[:3, 3] - pose[:3, 3])),
            float(np.linalg.norm(rotation_log(T[:3, :3] @ pose[:3, :3].T))),
        )

    def step(
        self, q: ArrayLike, desired: ArrayLike, twist_ff: ArrayLike, dt: float
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """One control period: returns the new joint command q_cmd (6,) rad and rate qd (6,) rad/s.

        Args:
            q: (6,) measured joints, rad (the TCP pose error is taken here).
            desired: (4, 4) desired TCP pose.
            twist_ff: (6,) feed-forward twist (v m/s; w rad/s) of the desired pose.
            dt: control period, s.
        """
        s = self.settings
        q = np.asarray(q, dtype=np.float64)
        T = np.asarray(desired, dtype=np.float64)
        pose = self._fk(q)
        xi = np.asarray(twist_ff, dtype=np.float64).copy()
        xi[:3] += s.position_gain * (T[:3, 3] - pose[:3, 3])
        xi[3:] += s.orientation_gain * rotation_log(T[:3, :3] @ pose[:3, :3].T)
        speed = float(np.linalg.norm(xi[:3]))
        if speed > s.max_linear_speed:
            xi[:3] *= s.max_linear_speed / speed
        J = self.robot.jacobian(q)
        qd = J.T @ np.linalg.solve(J @ J.T + self._damping_eye, xi)
        peak = float(np.max(np.abs(qd)))
        if peak > s.max_joint_velocity:
            qd *= s.max_joint_velocity / peak
        # A joint at its limit stops there: the command never leaves the range (the planners refuse
        # such a start), the other joints go on.
        limits = self.robot.limits
        q_next = np.clip(self.q_cmd + qd * dt, limits.lower, limits.upper)
        qd = (q_next - self.q_cmd) / dt
        self.q_cmd = q_next
        self.qd_cmd = qd
        return self.q_cmd.copy(), qd
