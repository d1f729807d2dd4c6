"""One unit per execution stage: each commands the arm for one control period and moves on.

A unit has ``command(ctx, st, t)`` (the joint command for the period that starts at t, s; it may
leave the stage: PREGRASP's arrival, APPROACH / CLOSE's abort) and ``advance(ctx, st, t)`` (the
stage's own end: a duration elapsed or a move finished). The scheduler calls ``command`` of the
current stage, then ``advance`` of the stage it is in then.
"""

from __future__ import annotations

from typing import Protocol

from seqspa.framework.context import LoopContext
from seqspa.framework.stage import Stage
from seqspa.framework.stages.grasp import Approach, Close, abort
from seqspa.framework.stages.move import Hold, Lift, Retreat
from seqspa.framework.stages.pregrasp import Pregrasp
from seqspa.framework.stages.wait import Wait
from seqspa.framework.state import LoopState

__all__ = ["UNITS", "StageUnit", "abort"]


class StageUnit(Protocol):
    """What the scheduler asks of a stage."""

    def command(self, ctx: LoopContext, st: LoopState, t: float) -> None:
        """Command the arm for the control period that starts at t (s)."""
        ...

    def advance(self, ctx: LoopContext, st: LoopState, t: float) -> None:
        """Leave the stage if it has ended at t (s)."""
        ...


UNITS: dict[Stage, StageUnit] = {
    Stage.WAIT: Wait(),
    Stage.PREGRASP: Pregrasp(),
    Stage.APPROACH: Approach(),
    Stage.CLOSE: Close(),
    Stage.LIFT: Lift(),
    Stage.HOLD: Hold(),
    Stage.RETREAT: Retreat(),
}
"""The unit of every stage."""
