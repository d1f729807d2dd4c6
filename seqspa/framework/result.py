"""The record of one episode (METHOD.md 12.4) and the failure causes it can carry."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import Any

__all__ = ["FAILURE_CAUSES", "EpisodeResult"]

FAILURE_CAUSES = (
    "collision",
    "self_collision",
    "missed",
    "dropped",
    "knocked_over",
    "timeout",
    "no_ik",
    "no_plan",
)
"""The failure causes an :class:`EpisodeResult` can carry."""


@dataclass(frozen=True)
class EpisodeResult:
    """The record of one episode (METHOD 12.4).

    Attributes:
        condition, object_name, seed, method: what ran.
        success: the target was held >= 0.10 m above the belt for 1 s with no robot-obstacle contact.
        failure: None on success, else one of :data:`FAILURE_CAUSES`.
        grasp_time_s: first commanded motion to the end of gripper closing, s (None unless success).
        end_time_s: simulated time when the episode ended, s.
        n_plans: planner calls (each pregrasp attempt of a one-grasp method counts).
        n_requests: planning requests (the initial plan and every replan / control cycle).
        n_feasible_plans: calls that returned a feasible trajectory.
        planning_times_s: wall time of every call (filter + planner), s.
        charged_times_s: simulated time charged for every call, s.
        chosen_pregrasp: index of the pregrasp of the last delivered trajectory (None: none).
        min_clearance_m: smallest robot-obstacle box distance seen at the perception ticks, m (capped at
            0.3 m; 0.3 when the episode has no obstacle boxes).
        stage_times_s: simulated time spent in each stage of :data:`~seqspa.framework.stage.STAGES`, s.
        aborts: aborts of APPROACH / CLOSE back to PREGRASP (tracking error, or an obstacle predicted
            to hit the rest of the grasp).
        obstacle_aborts: those of them caused by an obstacle's prediction.
        emergency_stops: times the arm braked to rest because its plan was predicted to hit a moving
            obstacle and the replan found nothing (it then waits for a new plan).
        rejected_after_trajectory: candidates not taken because the APPROACH, CLOSE or LIFT after
            them was predicted to hit an obstacle box (seqspa's planner checks that before it optimizes
            one, status ``stage_collision``; for a baseline planner the loop checks its feasible ones).
        evasions: moves of the TCP away from a moving obstacle predicted to hit the arm in LIFT, HOLD,
            RETREAT or at rest in WAIT (:mod:`seqspa.framework.evasion`).
        request_times_s: simulated time of every planning request, s.
        faults: with injected faults (:mod:`seqspa.framework.faults`), what they did: observations
            ``dropped``, ``delayed``, ``occluded`` and moved off (``outliers``), ``planner_failed``
            calls, and ``stale_stops`` (emergency stops on stale observations); empty without faults.
        first_target_contact: (stage, time s) of the robot's first touch of the target, or None.
        detail: a short human-readable note on the outcome.
    """

    condition: int
    object_name: str
    seed: int
    method: str
    success: bool
    failure: str | None
    grasp_time_s: float | None
    end_time_s: float
    n_plans: int
    n_requests: int
    n_feasible_plans: int
    planning_times_s: tuple[float, ...]
    charged_times_s: tuple[float, ...]
    chosen_pregrasp: int | None
    min_clearance_m: float
    stage_times_s: dict[str, float]
    aborts: int
    first_target_contact: tuple[str, float] | None = None
    detail: str = ""
    obstacle_aborts: int = 0
    emergency_stops: int = 0
    rejected_after_trajectory: int = 0
    request_times_s: tuple[float, ...] = ()
    evasions: int = 0
    faults: dict[str, int] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        """A JSON-ready dict (tuples become lists)."""
        out = dataclasses.asdict(self)
        for key in ("planning_times_s", "charged_times_s", "request_times_s"):
            out[key] = list(out[key])
        return out
