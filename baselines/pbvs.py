"""Position-based visual servoing of the TCP toward the observed goal pose (METHOD 11, PBVS baseline).

Per cycle, at the measured joints q:

    v = v_goal + lambda (p_goal - p),   w = w_goal + lambda log(R_goal R^T)^v,

|v| clipped to ``max_linear_speed`` and |w| to ``max_angular_speed`` (METHOD: lambda = 1.5 1/s,
0.3 m/s, 1 rad/s); qd = J^+_DLS [v; w] (damping mu); qd scaled down uniformly to the joint velocity
limits, then its change limited to the joint acceleration limits times dt; the command integrates
q_cmd <- q_cmd + qd dt. METHOD writes the angular law without a feed-forward term; the goal's angular
velocity is added here (zero for a target that does not turn). No obstacle avoidance.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from seqspa.arrays import joint_vector, pose_matrix
from seqspa.control.tracking import rotation_log
from seqspa.robot import Robot

from .common import GoalTolerance, at_goal, dls_joint_velocity, require_positive

__all__ = ["Pbvs", "PbvsSettings"]


@dataclass(frozen=True)
class PbvsSettings:
    """Gains and limits of :class:`Pbvs` (METHOD 11)."""

    gain: float = 1.5  # lambda, 1/s
    max_linear_speed: float = 0.3  # clip of |v|, m/s
    max_angular_speed: float = 1.0  # clip of |w|, rad/s
    damping: float = 0.01  # mu of the damped least-squares pseudo-inverse
    velocity_scale: float = 0.9  # fraction of the robot's joint velocity limits (seqspa plans at 0.9 too)
    acceleration_scale: float = 0.9  # fraction of the robot's joint acceleration limits
    tolerance: GoalTolerance = GoalTolerance()

    def __post_init__(self) -> None:
        require_positive(
            self,
            ("gain", "max_linear_speed", "max_angular_speed", "damping")
            + ("velocity_scale", "acceleration_scale"),
        )
        if self.velocity_scale > 1.0 or self.acceleration_scale > 1.0:
            raise ValueError("PbvsSettings velocity_scale and acceleration_scale must be <= 1")


class Pbvs:
    """PBVS with a feed-forward goal twist (the :class:`baselines.ReactiveController` interface).

    Args:
        robot: the arm model (FK, Jacobian, limits).
        settings: :class:`PbvsSettings`.
    """

    def __init__(self, robot: Robot, settings: PbvsSettings | None = None) -> None:
        self.robot = robot
        self.settings = settings or PbvsSettings()
        self.max_velocity = self.settings.velocity_scale * np.asarray(robot.limits.velocity)
        self.max_acceleration = self.settings.acceleration_scale * np.asarray(robot.limits.acceleration)
        self.q = np.zeros(6)
        self.qd = np.zeros(6)

    def reset(self, q: ArrayLike, qd: ArrayLike) -> None:
        """Start from q (6,) rad and qd (6,) rad/s."""
        self.q = joint_vector(q, "q").copy()
        self.qd = joint_vector(qd, "qd").copy()

    def twist(self, q: ArrayLike, X_goal: ArrayLike, twist_goal: ArrayLike) -> NDArray[np.float64]:
        """The commanded TCP twist (6,) (v m/s; w rad/s) at joints q, before the joint limits."""
        s = self.settings
        pose = self.robot.fk(q)
        X = pose_matrix(X_goal, "X_goal")
        xi = joint_vector(twist_goal, "twist_goal").copy()
        xi[:3] += s.gain * (X[:3, 3] - pose[:3, 3])
        xi[3:] += s.gain * rotation_log(X[:3, :3] @ pose[:3, :3].T)
        for part, cap in ((slice(0, 3), s.max_linear_speed), (slice(3, 6), s.max_angular_speed)):
            norm = float(np.linalg.norm(xi[part]))
            if norm > cap:
                xi[part] *= cap / norm
        return xi

    def command(
        self,
        t: float,
        q_meas: ArrayLike,
        qd_meas: ArrayLike,
        X_goal: ArrayLike,
        twist_goal: ArrayLike,
        dt: float,
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """One control period: the new command (q (6,) rad, qd (6,) rad/s); see the module docstring."""
        if not dt > 0.0:
            raise ValueError(f"dt must be > 0, got {dt}")
        q_meas = joint_vector(q_meas, "q_meas")
        qd = dls_joint_velocity(
            self.robot, q_meas, self.twist(q_meas, X_goal, twist_goal), self.settings.damping
        )
        peak = float(np.max(np.abs(qd) / self.max_velocity))
        if peak > 1.0:
            qd /= peak
        step = self.max_acceleration * dt
        qd = self.qd + np.clip(qd - self.qd, -step, step)
        self.q = self.q + qd * dt
        self.qd = qd
        return self.q.copy(), self.qd.copy()

    def at_goal(self, q: ArrayLike, qd: ArrayLike, X_goal: ArrayLike, twist_goal: ArrayLike) -> bool:
        """True when the TCP is on the goal within ``settings.tolerance``."""
        return at_goal(self.robot, self.settings.tolerance, q, qd, X_goal, twist_goal)
