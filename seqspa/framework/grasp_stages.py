"""The Cartesian stages after a trajectory (APPROACH, CLOSE, LIFT), predicted and checked.

A trajectory ends at the pregrasp; the arm then approaches, closes and lifts. These functions predict
those stages' joint configurations on the target's prediction (TCP goals through IK) and check them
against obstacle boxes. seqspa's planner runs the same check in C++ at each candidate's meeting before
it optimizes one (:mod:`seqspa.planning.stage_check`; a test holds the two equal); the loop runs these
on a baseline planner's feasible candidates before it takes one, and on the plan it follows (METHOD 11;
``EpisodeResult.rejected_after_trajectory``).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Protocol

import numpy as np
from numpy.typing import NDArray

from seqspa.control.tracking import min_jerk_ramp
from seqspa.planning.stage_check import StageTiming

__all__ = [
    "GraspPlan",
    "GraspPoses",
    "StageTiming",
    "cartesian_goal",
    "first_clear_candidate",
    "first_hit",
    "grasp_stage_hit",
    "grasp_stage_poses",
]

Pose = NDArray[np.float64]
Configs = list[tuple[float, NDArray[np.float64]]]


class GraspPoses(Protocol):
    """What the stage functions read of a plan: pregrasp T_OP and grasp T_OG (4, 4), object frame;
    backoff_m (m) (a :class:`GraspPlan`, or the loop's plan)."""

    @property
    def T_OP(self) -> Pose: ...

    @property
    def T_OG(self) -> Pose: ...

    @property
    def backoff_m(self) -> float: ...


@dataclass(frozen=True)
class GraspPlan:
    """Where the gripper goes relative to the target: pregrasp T_OP and grasp T_OG (4, 4), object
    frame; backoff_m (m) the approach's length along the pregrasp's z axis."""

    T_OP: Pose
    T_OG: Pose
    backoff_m: float


def cartesian_goal(
    stage: str,
    elapsed_s: float,
    X_O: Pose,
    plan: GraspPoses,
    lift_start: Pose | None,
    timing: StageTiming,
) -> Pose:
    """Desired TCP pose (4, 4) ``elapsed_s`` into a Cartesian stage ("approach", "close", "lift"),
    the target at X_O (4, 4); LIFT rises straight up from ``lift_start`` (4, 4)."""
    if stage == "approach":
        local = np.eye(4)
        local[2, 3] = plan.backoff_m * min_jerk_ramp(elapsed_s / timing.approach_time_s)
        return X_O @ plan.T_OP @ local
    if stage == "close":
        return X_O @ plan.T_OG
    assert lift_start is not None, "LIFT needs its start pose"
    X_d = lift_start.copy()
    X_d[2, 3] += timing.lift_height_m * min_jerk_ramp(elapsed_s / timing.lift_time_s)
    return X_d


def grasp_stage_poses(
    target_poses: Callable[[NDArray[np.float64]], NDArray[np.float64]],
    plan: GraspPoses,
    t_end: float,
    timing: StageTiming,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Times (k,) s and TCP goals (k, 4, 4) of APPROACH, CLOSE and LIFT after a trajectory that ends
    at t_end (s), every ``post_check_step_s``, on the target's predicted poses (``target_poses(times)``,
    (k, 4, 4)): :func:`cartesian_goal` at every time, vectorized."""
    t_close_end = t_end + timing.approach_time_s + timing.close_time_s
    times = np.arange(t_end, t_close_end + timing.lift_time_s + 1e-9, timing.post_check_step_s)
    X_O = target_poses(np.append(times, t_close_end))
    lift_start = X_O[-1] @ plan.T_OG
    X_O = X_O[:-1]
    elapsed = times - t_end
    approach = elapsed < timing.approach_time_s
    lift = times >= t_close_end
    local = np.tile(np.eye(4), (len(times), 1, 1))
    local[:, 2, 3] = plan.backoff_m * min_jerk_ramp(elapsed / timing.approach_time_s)
    goals = np.where(approach[:, None, None], X_O @ plan.T_OP @ local, X_O @ plan.T_OG)
    lifted = np.tile(lift_start, (len(times), 1, 1))
    lifted[:, 2, 3] += timing.lift_height_m * min_jerk_ramp((times - t_close_end) / timing.lift_time_s)
    goals[lift] = lifted[lift]
    return times, goals


def grasp_stage_hit(
    planner,
    target_poses: Callable[[NDArray[np.float64]], NDArray[np.float64]],
    plan: GraspPoses,
    t_end: float,
    q_end: NDArray[np.float64],
    obstacles: Sequence,
    margin_m: float,
    timing: StageTiming,
    t_from: float | None = None,
) -> float:
    """The first time (s, from t_from, default t_end) at which APPROACH, CLOSE or LIFT after a
    trajectory ending at t_end in q_end (rad) overlap an obstacle (link OBBs grown by margin_m, m),
    the stages' TCP goals (:func:`grasp_stage_poses`) followed through IK from q_end (each the
    branch nearest the last; at an unreachable goal the arm stays where it was); inf if none does."""
    times, poses = grasp_stage_poses(target_poses, plan, t_end, timing)
    t_from = t_end if t_from is None else max(t_from, t_end)
    return planner.first_hit_along(poses, times, q_end, t_from, obstacles, margin_m)


def first_hit(planner, configs: Configs, obstacles: Sequence, margin_m: float) -> float:
    """Time (s) of the first (t, q) of configs whose link OBBs, grown by margin_m (m), overlap an
    obstacle at t (``planner.first_hit``: the obstacles cross into C++ once); inf if none does."""
    if not configs:
        return math.inf
    times = np.array([tc for tc, _ in configs], dtype=np.float64)
    return planner.first_hit(np.array([q for _, q in configs], dtype=np.float64), times, obstacles, margin_m)


def first_clear_candidate(
    candidates: Sequence,
    plans: Sequence[GraspPoses],
    planner,
    target_poses: Callable[[NDArray[np.float64]], NDArray[np.float64]],
    boxes: Sequence,
    timing: StageTiming,
    margin_m: float,
) -> tuple[int | None, int]:
    """The fastest feasible candidate (``Candidate`` of a :class:`PlanResult`; ties: pregrasp index)
    whose APPROACH, CLOSE and LIFT stay clear of ``boxes`` (moved along their motions, link OBBs grown
    by margin_m, m; :func:`grasp_stage_hit`); plans[i] belongs to pregrasp i. Returns (its position in
    ``candidates`` or None, how many feasible candidates were rejected for their grasp stages)."""
    feasible = sorted(
        (i for i, c in enumerate(candidates) if c.feasible),
        key=lambda i: (candidates[i].arrival_time, candidates[i].pregrasp_index),
    )
    rejected = 0
    for i in feasible:
        trajectory = candidates[i].trajectory
        if boxes:
            q_end = trajectory.sample(trajectory.t_end)[0]
            plan = plans[candidates[i].pregrasp_index]
            hit = grasp_stage_hit(
                planner, target_poses, plan, trajectory.t_end, q_end, boxes, margin_m, timing
            )
            if hit < math.inf:
                rejected += 1
                continue
        return i, rejected
    return None, rejected
