"""Replay a request corpus: the loop's own planning requests, answered again and checked exactly.

Each :class:`~seqspa.framework.requests.PlanningRequest` is answered as the loop answers it: the
pregrasp filter on the request's target pose and boxes, the planner call(s) of the request's method
(``calls``: all pregrasps in one call, or one pregrasp per call in rank order) with the request's
grasp-stage check, which seqspa's planner runs inside the call; a planner that does not (the
baseline) has its feasible candidates checked after the call
(:func:`~seqspa.framework.grasp_stages.first_clear_candidate`), and is re-called with the skipped ones
when the winner is rejected. The chosen trajectory is checked by
the exact :class:`~seqspa.planning.verify.TrajectoryVerifier`; a request succeeds when a trajectory
was chosen and the verifier accepts it, and a chosen trajectory it rejects is a false feasible.
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections import Counter
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike

from seqspa.framework.grasp_stages import first_clear_candidate
from seqspa.framework.methods import MethodConfig
from seqspa.framework.perception import planning_motion
from seqspa.framework.requests import PlanningRequest, call_groups

__all__ = ["RequestOutcome", "gated_yaw", "replay_request", "toppra_duration", "summarize"]


@dataclass
class RequestOutcome:
    """One replayed request. Times in ms of wall clock; durations in s."""

    chosen: bool = False  # a candidate passed the planner and the grasp-stage check
    verified: bool = False  # ... and the exact verifier accepted its trajectory
    call_ms: float = 0.0  # the planner call(s), all pregrasps, as the Python caller sees them
    filter_ms: float = 0.0  # the pregrasp filter
    select_ms: float = 0.0  # the grasp-stage check of the candidates
    calls: int = 0
    statuses: Counter = field(default_factory=Counter)
    duration_s: float = math.nan  # of the chosen trajectory
    toppra_duration_s: float = math.nan  # time-optimal timing of its path under the same limits
    filter_matches: bool = True  # the filter ranked the recorded pregrasps again
    trajectory: object | None = None  # the chosen trajectory
    pregrasp: int | None = None  # the chosen candidate's pregrasp (index into the request's)

    @property
    def success(self) -> bool:
        return self.chosen and self.verified

    @property
    def false_feasible(self) -> bool:
        return self.chosen and not self.verified

    @property
    def loop_ms(self) -> float:
        """The loop's whole request: filter + planner call(s) + grasp-stage check."""
        return self.filter_ms + self.call_ms + self.select_ms


def replay_request(
    request: PlanningRequest,
    planner,
    robot,
    verifier=None,
    pregrasp_filter=None,
    collision_planner=None,
    duration_reference: Callable | None = None,
) -> RequestOutcome:
    """Answer one request as the loop does (see the module docstring).

    Args:
        request: the recorded request.
        planner: anything with seqspa's ``plan`` call (a :class:`~seqspa.planning.Planner`, or the
            OMPL + toppra baseline).
        robot: the :class:`seqspa.Robot`.
        verifier: a :class:`TrajectoryVerifier` for the chosen trajectory (None: not verified).
        pregrasp_filter: the object's :class:`PregraspFilter`, timed on the request's inputs (None: skip).
        collision_planner: the seqspa planner whose OBB check the grasp-stage check uses (default
            ``planner``; give one for a baseline planner).
        duration_reference: trajectory -> time-optimal duration (s) of its path (None: skip).
    """
    out = RequestOutcome()
    request = gated_yaw(request)
    q0 = request.q
    if pregrasp_filter is not None:
        start = time.perf_counter()
        ranked = pregrasp_filter.filter_and_rank(
            request.target_pose(request.t_start), request.oriented_boxes(), robot.fk(q0), q0, robot
        )
        out.filter_ms = 1e3 * (time.perf_counter() - start)
        out.filter_matches = tuple(r.index for r in ranked.ranked) == request.pregrasp_index
    plans = request.grasp_plans()
    boxes = request.box_obstacles()
    stages = request.grasp_stage_check()
    rotation = request.target_pose(request.t_start)[:3, :3]
    checker = collision_planner if collision_planner is not None else planner
    k = len(plans)
    groups = call_groups(request.calls, k)
    chosen = None
    for group in groups:
        remaining = group
        while remaining and chosen is None:
            start = time.perf_counter()
            result = planner.plan(
                q0,
                request.t_start,
                request.target_motion,
                rotation,
                request.T_OP[remaining],
                request.obstacles,
                request.qd,
                request.qdd,
                latest_arrival=request.latest_arrival,
                grasp_stages=stages.subset(remaining),
                target_velocity=request.target_velocity,
            )
            out.call_ms += 1e3 * (time.perf_counter() - start)
            out.calls += 1
            out.statuses.update(c.status for c in result.candidates)
            start = time.perf_counter()
            index, _ = first_clear_candidate(
                result.candidates,
                [plans[i] for i in remaining],
                checker,
                request.target_poses,
                [] if result.stages_checked else boxes,
                request.timing,
                request.check_margin_m,
            )
            out.select_ms += 1e3 * (time.perf_counter() - start)
            if index is not None:
                chosen = result.candidates[index]
                out.pregrasp = remaining[chosen.pregrasp_index]
            else:  # the planner skips what a valid candidate beats; if that one was rejected, their turn
                remaining = [
                    remaining[c.pregrasp_index] for c in result.candidates if c.status == "not_planned"
                ]
        if chosen is not None:
            break
    if chosen is None:
        return out
    out.chosen = True
    trajectory = out.trajectory = chosen.trajectory
    out.duration_s = float(trajectory.duration)
    if verifier is not None:
        report = verifier.verify(
            trajectory, request.obstacles, chosen.pregrasp_pose, chosen.pregrasp_velocity
        )
        out.verified = bool(report.ok)
    else:
        out.verified = True
    if duration_reference is not None:
        out.toppra_duration_s = duration_reference(trajectory)
    return out


def gated_yaw(request: PlanningRequest) -> PlanningRequest:
    """The request with the target's motion as the loop now gives it to the planner
    (:func:`~seqspa.framework.perception.planning_motion`, the default method's thresholds): a request
    recorded before the loop held an insignificant yaw rate gets it held here (recorded after: the same)."""
    config = MethodConfig()
    motion = planning_motion(
        request.target_motion, config.planning_yaw_min_observations, config.planning_yaw_rate_min_radps
    )
    return request if motion is request.target_motion else dataclasses.replace(request, target_motion=motion)


def toppra_duration(
    trajectory, velocity_limit: ArrayLike, acceleration_limit: ArrayLike, samples: int = 60
) -> float:
    """The time-optimal duration (s) of a trajectory's own path under joint velocity and acceleration
    limits (rad/s, rad/s^2, per joint), with its start and end velocities kept (TOPP-RA on a cubic
    spline through ``samples`` points of the path, chord-length parameter); nan when toppra finds no
    parameterization."""
    import warnings

    import toppra
    import toppra.algorithm as algo
    import toppra.constraint as constraint

    from seqspa.registry import direction_and_speed

    times = trajectory.t_start + np.linspace(0.0, trajectory.duration, samples)
    q, qd, _ = trajectory.sample(times)
    # chord-length parameter (a path by time has P' = 0 at a start at rest, a point toppra rejects)
    ss = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(q, axis=0), axis=1))])
    keep = np.concatenate([[True], np.diff(ss) > 1e-9])
    q, ss = q[keep], ss[keep]
    if len(ss) < 2:
        return math.nan
    d0, sd0 = direction_and_speed(qd[0], q[1] - q[0])
    d1, sd1 = direction_and_speed(qd[-1], q[-1] - q[-2])
    path = toppra.SplineInterpolator(ss, q, bc_type=((1, d0), (1, d1)))
    instance = algo.TOPPRA(
        [
            constraint.JointVelocityConstraint(np.array(velocity_limit, dtype=np.float64)),
            constraint.JointAccelerationConstraint(np.array(acceleration_limit, dtype=np.float64)),
        ],
        path,
        gridpoints=np.linspace(0.0, ss[-1], 2 * samples + 1),
        solver_wrapper="seidel",
    )
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        timed = instance.compute_trajectory(sd0, sd1)
    if timed is None:
        return math.nan
    return float(timed.duration)


def summarize(outcomes: Sequence[RequestOutcome], prefix: str) -> dict:
    """JSON fields ``{prefix}_...`` of a list of outcomes (rates, medians, p90s, status counts)."""

    def stat(values: list[float], q: float) -> float:
        values = [v for v in values if math.isfinite(v)]
        return float(np.percentile(values, q)) if values else math.nan

    n = len(outcomes)
    statuses: Counter = Counter()
    for o in outcomes:
        statuses.update(o.statuses)
    calls = [o.call_ms for o in outcomes]
    loop = [o.loop_ms for o in outcomes]
    ratios = [o.duration_s / o.toppra_duration_s for o in outcomes if o.chosen]
    return {
        f"{prefix}_requests": n,
        f"{prefix}_request_success": sum(o.success for o in outcomes) / max(1, n),
        f"{prefix}_false_feasible": sum(o.false_feasible for o in outcomes),
        f"{prefix}_call_ms_median": stat(calls, 50),
        f"{prefix}_call_ms_p90": stat(calls, 90),
        f"{prefix}_loop_request_ms_median": stat(loop, 50),
        f"{prefix}_loop_request_ms_p90": stat(loop, 90),
        f"{prefix}_filter_ms_median": stat([o.filter_ms for o in outcomes], 50),
        f"{prefix}_select_ms_median": stat([o.select_ms for o in outcomes], 50),
        f"{prefix}_select_ms_p90": stat([o.select_ms for o in outcomes], 90),
        f"{prefix}_duration_s_median": stat([o.duration_s for o in outcomes], 50),
        f"{prefix}_duration_ratio_to_toppra_median": stat(ratios, 50),
        f"{prefix}_candidate_statuses": dict(sorted(statuses.items())),
        f"{prefix}_filter_mismatches": sum(not o.filter_matches for o in outcomes),
    }
