"""PREGRASP: follow the planned trajectory to the pregrasp, or let a reactive baseline drive there.

With a trajectory, q(t), qd(t) are commanded with position control; the stage ends at the
trajectory's end, or (the no-prediction methods, METHOD 10.2) when the TCP is within 1 cm and 3 deg of
the current pregrasp and moving with the target within 0.05 m/s. A reactive baseline commands one
controller step per period toward the moving pregrasp pose until it reports the goal reached.
Either way APPROACH begins, tracked in Cartesian space from the commanded joints.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from seqspa.control.tracking import CartesianTracker
from seqspa.framework.context import LoopContext, set_stage
from seqspa.framework.stage import Stage
from seqspa.framework.state import LoopState
from seqspa.se3 import cross3

__all__ = ["Pregrasp", "at_pregrasp"]


def at_pregrasp(
    ctx: LoopContext, st: LoopState, t: float, q: NDArray[np.float64], qd: NDArray[np.float64]
) -> bool:
    """No-prediction methods: the TCP at joints q (6,) rad, rates qd (6,) rad/s, is at the current
    pregrasp, moving with the target."""
    assert st.plan is not None
    X_P = ctx.perception.tracked_pose(t) @ st.plan.T_OP
    pose = ctx.robot.fk(q)
    dp = float(np.linalg.norm(X_P[:3, 3] - pose[:3, 3]))
    c = ctx.config
    if dp > c.approach_tolerance_m:
        return False
    cos = 0.5 * (np.trace(X_P[:3, :3] @ pose[:3, :3].T) - 1.0)
    if math.acos(min(1.0, max(-1.0, cos))) > c.approach_tolerance_rad:
        return False
    v = (ctx.robot.jacobian(q) @ qd)[:3]
    return float(np.linalg.norm(v - ctx.perception.target_twist(t)[:3])) <= c.approach_speed_tolerance_mps


def _start_approach(ctx: LoopContext, st: LoopState, t: float, q: NDArray[np.float64]) -> None:
    st.cartesian.tracker = CartesianTracker(ctx.robot, q, ctx.settings.tracking)
    st.replanning.pending = None
    set_stage(ctx, st, Stage.APPROACH, t)


class Pregrasp:
    """The PREGRASP unit (see the module docstring)."""

    def command(self, ctx: LoopContext, st: LoopState, t: float) -> None:
        """One period of the trajectory, or of the reactive controller, at t (s)."""
        assert st.plan is not None, "PREGRASP follows a plan"
        if st.plan.trajectory is None:
            self._react(ctx, st, t)
        else:
            self._follow(ctx, st, t)

    def advance(self, ctx: LoopContext, st: LoopState, t: float) -> None:
        """PREGRASP ends in :meth:`command` (the arrival is judged on the state it commands)."""

    def _follow(self, ctx: LoopContext, st: LoopState, t: float) -> None:
        assert st.plan is not None
        traj, cmd = st.plan.trajectory, st.command
        q, qd, qdd = traj.sample(t)
        cmd.q, cmd.qd, cmd.qdd = q, qd, qdd
        ctx.arm.command(q, qd)
        arrived = t >= traj.t_end - 1e-9
        if ctx.config.control_rate_hz is not None:
            measured = ctx.arm.read()
            arrived = at_pregrasp(ctx, st, t, measured.q, measured.qd)
        if arrived:
            _start_approach(ctx, st, t, q)

    def _react(self, ctx: LoopContext, st: LoopState, t: float) -> None:
        measured = ctx.arm.read()
        q_meas, qd_meas = measured.q, measured.qd
        X_O = ctx.perception.tracked_pose(t)
        twist_O = ctx.perception.target_twist(t)
        assert st.plan is not None
        X_goal = X_O @ st.plan.T_OP
        twist = twist_O.copy()
        twist[:3] += cross3(twist_O[3:], X_goal[:3, 3] - X_O[:3, 3])
        q_cmd, qd_cmd = ctx.controller.command(t, q_meas, qd_meas, X_goal, twist, ctx.h)
        cmd = st.command
        cmd.q, cmd.qd = np.asarray(q_cmd, dtype=np.float64), np.asarray(qd_cmd, dtype=np.float64)
        ctx.arm.command(cmd.q, cmd.qd)
        if ctx.controller.at_goal(q_meas, qd_meas, X_goal, twist):
            _start_approach(ctx, st, t, q_meas)
