"""LIFT, HOLD and RETREAT: the TCP follows a straight min-jerk move, orientation held.

LIFT raises the grasped object ``lift_height_m`` in ``lift_time_s`` (x, y held) and HOLD keeps it
there (the outcome judge ends the episode); RETREAT, after an abort, rises ``retreat_height_m`` and
then rests in WAIT for a new plan. An evasion (:mod:`seqspa.framework.evasion_guard`) may replace the
move in any of them.
"""

from __future__ import annotations

from seqspa.framework.context import LoopContext, set_stage
from seqspa.framework.stage import Stage
from seqspa.framework.stages.cartesian import move_goal, track
from seqspa.framework.state import LoopState

__all__ = ["Hold", "Lift", "Retreat"]


def _follow_move(ctx: LoopContext, st: LoopState, t: float) -> None:
    q_meas = ctx.arm.read().q
    X_d, twist = move_goal(st, t)
    track(ctx, st, q_meas, X_d, twist)


class Lift:
    """The LIFT unit: HOLD after ``lift_time_s``."""

    def command(self, ctx: LoopContext, st: LoopState, t: float) -> None:
        """Follow the move at t (s)."""
        _follow_move(ctx, st, t)

    def advance(self, ctx: LoopContext, st: LoopState, t: float) -> None:
        """HOLD once ``lift_time_s`` has passed."""
        if t - st.stage_start >= ctx.settings.lift_time_s:
            set_stage(ctx, st, Stage.HOLD, t)


class Hold:
    """The HOLD unit: the outcome judge ends it."""

    def command(self, ctx: LoopContext, st: LoopState, t: float) -> None:
        """Follow the (held or evasive) move at t (s)."""
        _follow_move(ctx, st, t)

    def advance(self, ctx: LoopContext, st: LoopState, t: float) -> None:
        """HOLD lasts until the outcome judge's verdict."""


class Retreat:
    """The RETREAT unit: WAIT when the move has ended."""

    def command(self, ctx: LoopContext, st: LoopState, t: float) -> None:
        """Follow the move at t (s)."""
        _follow_move(ctx, st, t)

    def advance(self, ctx: LoopContext, st: LoopState, t: float) -> None:
        """WAIT, holding the tracker's last command, once the move has ended."""
        if t >= st.cartesian.move.t_end_s - 1e-9:
            st.command.q = st.cartesian.tracker.q_cmd.copy()
            set_stage(ctx, st, Stage.WAIT, t)
