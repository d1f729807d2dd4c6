"""The execution stages of one episode, as an enum (METHOD.md 11).

``wait``: no trajectory yet (the predictor warms up, or planning after an abort or a stop);
``pregrasp``: follow the planned trajectory (or a reactive baseline's commands) to the pregrasp;
``approach``, ``close``: track the moving target in Cartesian space, then close the fingers;
``lift``, ``hold``: raise the grasped object and keep it up; ``retreat``: after an abort the TCP backs
off upwards, before replanning.
"""

from __future__ import annotations

from enum import StrEnum

__all__ = ["HOLDING", "MOVING", "PLANNING", "STAGES", "Stage", "TRACKING"]


class Stage(StrEnum):
    """An execution stage; its value is the name that results and traces carry."""

    WAIT = "wait"
    PREGRASP = "pregrasp"
    APPROACH = "approach"
    CLOSE = "close"
    LIFT = "lift"
    HOLD = "hold"
    RETREAT = "retreat"


STAGES: tuple[str, ...] = tuple(stage.value for stage in Stage)
"""The stage names, in execution order (the keys of ``EpisodeResult.stage_times_s``)."""

PLANNING = frozenset({Stage.WAIT, Stage.PREGRASP})
"""Stages in which the loop asks for plans and a delivered plan is taken."""
TRACKING = frozenset({Stage.APPROACH, Stage.CLOSE})
"""The Cartesian stages that follow the target (a large tracking error aborts them)."""
HOLDING = frozenset({Stage.LIFT, Stage.HOLD})
"""The stages with the object in the gripper (the success window runs in them)."""
MOVING = frozenset({Stage.LIFT, Stage.HOLD, Stage.RETREAT})
"""The stages in which the TCP follows a straight move (:class:`~seqspa.control.LinearMove`)."""
