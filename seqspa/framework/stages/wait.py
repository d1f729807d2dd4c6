"""WAIT: no plan to follow (before the first one, after an abort's retreat or an emergency stop).

The arm holds its last command, or brakes along the stopped trajectory (every joint at its
acceleration limit) until it rests. Plans are asked for by the triggers; a delivered one starts
PREGRASP (:func:`seqspa.framework.planning_cycle.deliver`).
"""

from __future__ import annotations

from seqspa.framework.context import LoopContext
from seqspa.framework.state import LoopState

__all__ = ["Wait"]


class Wait:
    """The WAIT unit."""

    def command(self, ctx: LoopContext, st: LoopState, t: float) -> None:
        """Hold the last command, or the braking state at t (s)."""
        cmd = st.command
        if cmd.brake is not None:
            q, qd, _ = cmd.braking_state(t, ctx.acceleration_limit)
            cmd.q = q
            ctx.arm.command(q, qd)
            return
        ctx.arm.command(cmd.q)

    def advance(self, ctx: LoopContext, st: LoopState, t: float) -> None:
        """WAIT ends only with a delivered plan (or an evasion's RETREAT)."""
