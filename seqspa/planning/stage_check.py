"""The Cartesian stages after a trajectory, checked inside the planner call.

A trajectory ends at the pregrasp; the arm then approaches, closes and lifts (METHOD 11). When
:meth:`~seqspa.planning.Planner.plan` is given a :class:`GraspStageCheck`, it predicts those stages at
each candidate's meeting time (the TCP goals of :func:`seqspa.framework.grasp_stages.grasp_stage_poses`
on the target's motion, followed through IK from the goal) and, when they would hit one of the boxes,
gives the candidate the status ``stage_collision`` without optimizing it: the next candidate's turn
comes in the same call.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from seqspa import _core
from seqspa.arrays import real_array
from seqspa.planning.obstacles import Obstacle

__all__ = ["GraspStageCheck", "StageTiming"]


@dataclass(frozen=True)
class StageTiming:
    """Durations and steps of the Cartesian stages (the fields of ``EpisodeSettings`` they use)."""

    approach_time_s: float = 0.5  # T_app, s
    close_time_s: float = 0.5  # T_close, s
    lift_time_s: float = 1.0  # lift duration, s
    lift_height_m: float = 0.2  # lift distance, m
    post_check_step_s: float = 0.05  # step of the predicted stage configurations, s

    @classmethod
    def of(cls, settings: object) -> StageTiming:
        """The timing of an object with these fields (an ``EpisodeSettings``)."""
        return cls(**{name: float(getattr(settings, name)) for name in cls.__dataclass_fields__})


@dataclass(frozen=True)
class GraspStageCheck:
    """What APPROACH, CLOSE and LIFT after each candidate must keep clear of.

    Attributes:
        T_OG: (k, 4, 4) object_T_grasp, one per pregrasp of the call (its order).
        backoff_m: (k,) approach length along each pregrasp's z axis, m.
        boxes: the obstacles the stages must not touch (along their motions); empty: no check.
        timing: the stages' durations and check step.
        margin_m: link OBBs grown by this much, m.
        yaw_rate: the target turns about world z at this rate (rad/s) from the call's
            ``target_rotation`` at its ``t_now`` (the Motion's ``yaw_rate``; 0 without yaw).
    """

    T_OG: NDArray[np.float64]
    backoff_m: NDArray[np.float64]
    boxes: tuple[Obstacle, ...] = ()
    timing: StageTiming = field(default_factory=StageTiming)
    margin_m: float = 0.01
    yaw_rate: float = 0.0

    @classmethod
    def of(
        cls,
        T_OG: ArrayLike,
        backoff_m: ArrayLike,
        boxes: Sequence[Obstacle],
        timing: StageTiming,
        margin_m: float,
        yaw_rate: float,
    ) -> GraspStageCheck:
        """A check with its arrays validated: T_OG (k, 4, 4), backoff_m (k,)."""
        grasps = real_array(T_OG, "T_OG").reshape(-1, 4, 4)
        backoff = real_array(backoff_m, "backoff_m").reshape(-1)
        if len(backoff) != len(grasps):
            raise ValueError(f"GraspStageCheck: {len(grasps)} grasps but {len(backoff)} backoff_m values")
        return cls(grasps, backoff, tuple(boxes), timing, float(margin_m), float(yaw_rate))

    def subset(self, indices: Sequence[int]) -> GraspStageCheck:
        """The check for a call with the pregrasps ``indices`` of this one, in that order."""
        index = np.asarray(indices, dtype=np.intp)
        return GraspStageCheck(
            self.T_OG[index], self.backoff_m[index], self.boxes, self.timing, self.margin_m, self.yaw_rate
        )

    def to_core(self) -> _core.GraspStages:
        """The C++ form."""
        t = self.timing
        return _core.GraspStages(
            self.T_OG,
            [float(b) for b in self.backoff_m],
            [box.to_core() for box in self.boxes],
            self.margin_m,
            t.approach_time_s,
            t.close_time_s,
            t.lift_time_s,
            t.lift_height_m,
            t.post_check_step_s,
            self.yaw_rate,
        )
