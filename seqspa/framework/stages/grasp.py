"""APPROACH and CLOSE: the Cartesian controller follows the moving target.

APPROACH tracks X_O(t) T_OP Trans(0, 0, backoff sigma(s)) for ``approach_time_s``, CLOSE holds
X_O(t) T_OG for ``close_time_s`` while the fingers close; X_O(t) is the target's predicted pose (the
no-prediction methods: the latest observation moved on at its finite-difference velocity). A
tracking error above ``max_tracking_error_m`` aborts (:func:`abort`): the gripper reopens, the TCP
rises in RETREAT and the loop replans from there.
"""

from __future__ import annotations

import logging
import math

import numpy as np
from numpy.typing import NDArray

from seqspa.control.tracking import min_jerk_ramp_rate
from seqspa.framework.context import LoopContext, set_stage
from seqspa.framework.evasion_guard import clear_move
from seqspa.framework.grasp_stages import cartesian_goal
from seqspa.framework.stage import Stage
from seqspa.framework.stages.cartesian import start_vertical_move, track
from seqspa.framework.state import LoopState
from seqspa.se3 import cross3

_LOG = logging.getLogger("seqspa")

__all__ = ["Approach", "Close", "abort", "grasp_goal"]


def grasp_goal(ctx: LoopContext, st: LoopState, t: float) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """APPROACH / CLOSE: the desired TCP pose (4, 4) at t (s) and its twist (6,) (m/s; rad/s)."""
    perception, plan, s = ctx.perception, st.plan, ctx.settings
    assert plan is not None, "APPROACH and CLOSE track a plan's grasp"
    X_O = perception.tracked_pose(t)
    twist_O = perception.target_twist(t)
    elapsed = t - st.stage_start
    X_d = cartesian_goal(st.stage, elapsed, X_O, plan, st.cartesian.start_pose, ctx.timing)
    twist = twist_O.copy()
    if st.stage is Stage.APPROACH:
        rate = plan.backoff_m * min_jerk_ramp_rate(elapsed / s.approach_time_s) / s.approach_time_s
        twist[:3] += rate * X_d[:3, 2]
    # the grasp point's velocity includes the target's spin about z
    twist[:3] += cross3(twist_O[3:], X_d[:3, 3] - X_O[:3, 3])
    return X_d, twist


def abort(ctx: LoopContext, st: LoopState, t: float, reason: str) -> None:
    """Back off: reopen, rise ``retreat_height_m`` (or to the nearest clear place), then replan."""
    _LOG.debug("abort at t=%.3f (%s): back to PREGRASP", t, reason)
    s, cart = ctx.settings, st.cartesian
    st.tally.aborts += 1
    ctx.arm.gripper_open()
    st.plan = None
    st.replanning.replan_flag = True
    st.replanning.last_request_s = -math.inf
    start_vertical_move(ctx, st, t, s.retreat_height_m, s.retreat_time_s)
    if ctx.config.evade_obstacles and ctx.has_boxes:  # straight up, unless that is in the way
        window_end = cart.move.t_end_s + s.rest_horizon_s
        seed, pose = cart.tracker.q_cmd, cart.start_pose
        assert pose is not None
        min_z = float(pose[2, 3])
        cart.move = clear_move(ctx, st, t, cart.move, window_end, seed, pose, min_z) or cart.move
    set_stage(ctx, st, Stage.RETREAT, t)


def _track_target(ctx: LoopContext, st: LoopState, t: float) -> None:
    q_meas = ctx.arm.read().q
    X_d, twist = grasp_goal(ctx, st, t)
    error, _ = st.cartesian.tracker.pose_error(q_meas, X_d)
    if error > ctx.config.max_tracking_error_m:
        abort(ctx, st, t, f"tracking error {error:.3f} m")
        return
    track(ctx, st, q_meas, X_d, twist)


class Approach:
    """The APPROACH unit: ends after ``approach_time_s`` with the gripper closing."""

    def command(self, ctx: LoopContext, st: LoopState, t: float) -> None:
        """Track the approach pose at t (s), or abort."""
        _track_target(ctx, st, t)

    def advance(self, ctx: LoopContext, st: LoopState, t: float) -> None:
        """CLOSE once ``approach_time_s`` has passed."""
        if t - st.stage_start >= ctx.settings.approach_time_s:
            ctx.arm.gripper_close()
            set_stage(ctx, st, Stage.CLOSE, t)


class Close:
    """The CLOSE unit: ends after ``close_time_s`` with the lift."""

    def command(self, ctx: LoopContext, st: LoopState, t: float) -> None:
        """Track the grasp pose at t (s), or abort."""
        _track_target(ctx, st, t)

    def advance(self, ctx: LoopContext, st: LoopState, t: float) -> None:
        """LIFT once ``close_time_s`` has passed."""
        s = ctx.settings
        if t - st.stage_start >= s.close_time_s:
            st.tally.close_end_s = t
            start_vertical_move(ctx, st, t, s.lift_height_m, s.lift_time_s)
            set_stage(ctx, st, Stage.LIFT, t)
