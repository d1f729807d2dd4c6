"""What the Cartesian stages share: a resolved-rate step toward a desired TCP pose, and the
straight vertical move of LIFT and RETREAT."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from seqspa.control.linear_move import LinearMove
from seqspa.framework.context import LoopContext
from seqspa.framework.state import LoopState

__all__ = ["move_goal", "start_vertical_move", "track"]


def track(ctx: LoopContext, st: LoopState, q_meas: NDArray[np.float64], X_d, twist) -> None:
    """One tracker step from the measured joints q_meas (6,) rad toward the desired TCP pose X_d
    (4, 4) moving at twist (6,) (m/s; rad/s); the result is commanded."""
    q_cmd, qd_cmd = st.cartesian.tracker.step(q_meas, X_d, twist, ctx.h)
    st.command.q, st.command.qd = q_cmd, qd_cmd
    ctx.arm.command(q_cmd, qd_cmd)


def move_goal(st: LoopState, t: float) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """LIFT / HOLD / RETREAT: the desired TCP pose (4, 4) on the straight move at t (s), orientation
    held, and its twist (6,)."""
    cart = st.cartesian
    assert cart.start_pose is not None, "a move starts from a pose"
    X_d = cart.start_pose.copy()
    X_d[:3, 3] = cart.move.position(t)
    twist = np.zeros(6)
    twist[:3] = cart.move.velocity(t)
    return X_d, twist


def start_vertical_move(
    ctx: LoopContext, st: LoopState, t: float, height_m: float, duration_s: float
) -> None:
    """LIFT or RETREAT: from the TCP's commanded pose, straight up height_m (m) in duration_s (s)."""
    cart = st.cartesian
    cart.start_pose = ctx.robot.fk(cart.tracker.q_cmd)
    p0 = cart.start_pose[:3, 3]
    cart.move = LinearMove.between(t, p0, p0 + np.array([0.0, 0.0, height_m]), duration_s)
