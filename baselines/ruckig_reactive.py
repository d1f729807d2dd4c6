"""Ruckig reactive tracking: a jerk-limited online trajectory toward the current pregrasp every cycle.

The "local reactive" family of the related work: no prediction, no obstacle model. Each control
cycle the observed goal pose is turned into a joint goal (analytic IK, the branch nearest the current
command) with the goal's joint velocity (damped least squares of its twist), and ruckig computes the
time-optimal jerk-limited trajectory from the current commanded state (q, qd, qdd) to that moving
state; the controller emits the first ``dt`` of it.

Limits: the robot's joint velocity and acceleration limits (``velocity_scale`` /
``acceleration_scale`` of them) and a jerk limit of ``jerk_limit`` rad/s^3 on every joint. The UR5
datasheet gives no jerk limit; 40 rad/s^3 reaches the 5 rad/s^2 acceleration limit in 0.125 s, smooth
enough for pybullet's position control at 240 Hz and still fast next to a 2-4 s approach.

State: the controller integrates its own command (position-controlled arm), so consecutive commands
are continuous in q, qd and qdd. If the measured joints drift from the command by more than
``resync_error_rad`` (a blocked or pushed arm) it restarts from the measured state (qdd = 0).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from seqspa.arrays import joint_vector, pose_matrix
from seqspa.robot import Robot

from .common import GoalTolerance, at_goal, dls_joint_velocity, require_positive

__all__ = ["RuckigReactive", "RuckigReactiveSettings"]


@dataclass(frozen=True)
class RuckigReactiveSettings:
    """Limits and behaviour of :class:`RuckigReactive`."""

    jerk_limit: float = 40.0  # per joint, rad/s^3
    velocity_scale: float = 0.9  # fraction of the robot's velocity limits (seqspa plans at 0.9 too)
    acceleration_scale: float = 0.9  # fraction of the robot's acceleration limits
    target_velocity_fraction: float = 0.95  # the goal's joint velocity is clipped to this fraction of v_max
    damping: float = 0.01  # mu of the DLS goal velocity
    resync_error_rad: float = 0.1  # restart from the measured state beyond this command error, rad
    tolerance: GoalTolerance = GoalTolerance()

    def __post_init__(self) -> None:
        require_positive(
            self,
            ("jerk_limit", "velocity_scale", "acceleration_scale", "target_velocity_fraction") + ("damping",),
        )
        if self.velocity_scale > 1.0 or self.acceleration_scale > 1.0 or self.target_velocity_fraction >= 1.0:
            raise ValueError("RuckigReactiveSettings: scales must be <= 1 and target_velocity_fraction < 1")


class RuckigReactive:
    """Per-cycle ruckig toward the observed pregrasp (the :class:`baselines.ReactiveController` interface).

    Args:
        robot: the arm model (IK, Jacobian, limits).
        settings: :class:`RuckigReactiveSettings`.

    Raises:
        ImportError: naming the package when ``ruckig`` is not installed.
    """

    def __init__(self, robot: Robot, settings: RuckigReactiveSettings | None = None) -> None:
        try:
            import ruckig
        except ImportError as error:  # pragma: no cover - a dependency
            raise ImportError(
                f"RuckigReactive needs the ruckig package (pip install ruckig): {error}"
            ) from None
        self._ruckig = ruckig
        self.robot = robot
        self.settings = settings or RuckigReactiveSettings()
        limits = robot.limits
        self.max_velocity = self.settings.velocity_scale * np.asarray(limits.velocity)
        self.max_acceleration = self.settings.acceleration_scale * np.asarray(limits.acceleration)
        self.max_jerk = np.full(6, self.settings.jerk_limit)
        self._otg = None
        self._dt = 0.0
        self.q = np.zeros(6)
        self.qd = np.zeros(6)
        self.qdd = np.zeros(6)
        self.q_goal: NDArray[np.float64] | None = None
        self.last_result = "reset"

    def reset(self, q: ArrayLike, qd: ArrayLike) -> None:
        """Start from q (6,) rad, qd (6,) rad/s, at rest in acceleration."""
        self.q = joint_vector(q, "q").copy()
        self.qd = joint_vector(qd, "qd").copy()
        self.qdd = np.zeros(6)
        self.q_goal = None
        self.last_result = "reset"

    def _goal_state(self, X_goal: NDArray, twist_goal: NDArray) -> tuple[NDArray, NDArray]:
        q_goal = self.robot.ik_nearest(X_goal, self.q)
        if q_goal is None:  # unreachable: keep the last reachable goal, or brake where we are
            if self.q_goal is None:
                return self.q.copy(), np.zeros(6)
            return self.q_goal, np.zeros(6)
        self.q_goal = q_goal
        qd_goal = dls_joint_velocity(self.robot, q_goal, twist_goal, self.settings.damping)
        cap = self.settings.target_velocity_fraction * self.max_velocity
        return q_goal, np.clip(qd_goal, -cap, cap)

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
        ruckig = self._ruckig
        q_meas = joint_vector(q_meas, "q_meas")
        qd_meas = joint_vector(qd_meas, "qd_meas")
        if float(np.max(np.abs(q_meas - self.q))) > self.settings.resync_error_rad:
            self.q, self.qd, self.qdd = q_meas.copy(), qd_meas.copy(), np.zeros(6)
        q_goal, qd_goal = self._goal_state(
            pose_matrix(X_goal, "X_goal"), joint_vector(twist_goal, "twist_goal")
        )
        if self._otg is None or dt != self._dt:
            self._otg, self._dt = ruckig.Ruckig(6, float(dt)), float(dt)
        inp = ruckig.InputParameter(6)
        inp.current_position = self.q.tolist()
        inp.current_velocity = np.clip(self.qd, -self.max_velocity, self.max_velocity).tolist()
        inp.current_acceleration = np.clip(self.qdd, -self.max_acceleration, self.max_acceleration).tolist()
        inp.target_position = q_goal.tolist()
        inp.target_velocity = qd_goal.tolist()
        inp.target_acceleration = [0.0] * 6
        inp.max_velocity = self.max_velocity.tolist()
        inp.max_acceleration = self.max_acceleration.tolist()
        inp.max_jerk = self.max_jerk.tolist()
        out = ruckig.OutputParameter(6)
        assert self._otg is not None
        result = self._otg.update(inp, out)
        self.last_result = str(result)
        if result not in (ruckig.Result.Working, ruckig.Result.Finished):
            # no trajectory this cycle (should not happen for in-limit inputs): brake within the limits
            qd = self.qd - np.clip(self.qd, -self.max_acceleration * dt, self.max_acceleration * dt)
            self.q, self.qdd, self.qd = self.q + 0.5 * (self.qd + qd) * dt, (qd - self.qd) / dt, qd
            return self.q.copy(), self.qd.copy()
        self.q = np.array(out.new_position)
        self.qd = np.array(out.new_velocity)
        self.qdd = np.array(out.new_acceleration)
        return self.q.copy(), self.qd.copy()

    def at_goal(self, q: ArrayLike, qd: ArrayLike, X_goal: ArrayLike, twist_goal: ArrayLike) -> bool:
        """True when the TCP is on the goal within ``settings.tolerance``."""
        return at_goal(self.robot, self.settings.tolerance, q, qd, X_goal, twist_goal)
