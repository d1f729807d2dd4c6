"""Multi-pregrasp motion generation over the C++ core (METHOD 7-9).

For every pregrasp: the meeting time with the moving target (min-jerk primitives + IK), a B-spline
from the primitives, L-BFGS on smoothness + gradient-field collision + feasibility (+ terminal) cost,
then an independent validation. The earliest valid arrival wins.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from seqspa import _core
from seqspa.arrays import joint_vector, real_array
from seqspa.planning.obstacles import Obstacle, body_motion
from seqspa.planning.settings import PlannerSettings
from seqspa.planning.stage_check import GraspStageCheck
from seqspa.planning.trajectory import Trajectory
from seqspa.prediction import Motion
from seqspa.robot import Robot

STATUSES = (
    "ok",
    "no_intersection",
    "start_in_collision",
    "collision",
    "limit_violation",
    "terminal_mismatch",
    "not_planned",
    "stage_collision",
    "self_collision",
)
"""Candidate statuses: only "ok" trajectories are feasible. "not_planned": the candidate has a meeting
time but was not optimized, because a valid candidate it cannot beat was found first
(``PlannerSettings.plan_all=False``); its ``trajectory`` is None. "stage_collision": the meeting is
reachable, but APPROACH, CLOSE or LIFT after it (and after every later meeting tried,
``PlannerSettings.stage_retries``) would hit a box of the call's
:class:`~seqspa.planning.stage_check.GraspStageCheck`; not optimized. "self_collision": the optimized
trajectory brings two links of the arm nearer than ``PlannerSettings.self_collision_margin_m``."""


@dataclass(frozen=True)
class Candidate:
    """The planner's result for one pregrasp.

    Attributes:
        status: one of :data:`STATUSES`.
        pregrasp_index: index into the request's pregrasps.
        trajectory: the optimized trajectory (also for failed candidates that got that far), or None.
        arrival_time: absolute meeting time, s (0 without an intersection).
        q_goal, qd_goal: joint goal (6,) rad and velocity (6,) rad/s at the meeting time.
        pregrasp_pose: (4, 4) world_T_tool at the meeting time; pregrasp_velocity (3,) m/s.
        cost: weighted cost terms at the optimum.
        iterations, evaluations: L-BFGS iterations and cost evaluations.
        solve_time_s: wall time of this candidate, s; of which intersection_time_s in the
            intersection search, optimization_time_s in L-BFGS, validation_time_s in validation,
            stage_check_time_s in the grasp-stage check.
    """

    status: str
    pregrasp_index: int
    trajectory: Trajectory | None
    arrival_time: float
    q_goal: NDArray[np.float64]
    qd_goal: NDArray[np.float64]
    pregrasp_pose: NDArray[np.float64]
    pregrasp_velocity: NDArray[np.float64]
    cost: dict[str, float]
    iterations: int
    evaluations: int
    solve_time_s: float
    intersection_time_s: float
    optimization_time_s: float
    validation_time_s: float
    stage_check_time_s: float = 0.0

    @property
    def feasible(self) -> bool:
        return self.status == "ok"


@dataclass(frozen=True)
class PlanResult:
    """All candidates (request order), the index of the fastest feasible one, and the wall time (s).
    ``stages_checked``: every feasible candidate passed the call's grasp-stage check."""

    candidates: tuple[Candidate, ...]
    best: int | None
    wall_time_s: float
    stages_checked: bool = False

    @property
    def trajectory(self) -> Trajectory | None:
        """The chosen trajectory, or None when no candidate is feasible."""
        return None if self.best is None else self.candidates[self.best].trajectory


COST_TERMS = ("smoothness", "collision", "feasibility", "terminal", "joint_limits", "total")
"""The keys of ``Candidate.cost``, in the order of the C++ result's cost columns."""


def _candidates(core: _core.PlanResult, t_now: float) -> tuple[Candidate, ...]:
    """The Python candidates of a C++ result (its fields as arrays: one crossing per result)."""
    (statuses, index, arrival, q_goal, qd_goal, poses, velocity, cost, counts, times, points, dt) = (
        core.arrays()
    )
    # scalars as Python lists at once (indexing numpy arrays element by element costs more)
    index_, arrival_, cost_, counts_, times_, dt_ = (
        a.tolist() for a in (index, arrival, cost, counts, times, dt)
    )
    out = []
    for k, status in enumerate(statuses):
        spent = times_[k]
        # (the frozen dataclass's __init__ sets its 16 fields one object.__setattr__ at a time; the
        # fields are set at once instead, a third of the conversion of a result)
        candidate = object.__new__(Candidate)
        candidate.__dict__.update(
            status=status,
            pregrasp_index=index_[k],
            trajectory=None if points[k] is None else Trajectory.from_planner(points[k], dt_[k], t_now),
            arrival_time=arrival_[k],
            q_goal=q_goal[k],
            qd_goal=qd_goal[k],
            pregrasp_pose=poses[k],
            pregrasp_velocity=velocity[k],
            cost=dict(zip(COST_TERMS, cost_[k], strict=True)),
            iterations=counts_[k][0],
            evaluations=counts_[k][1],
            solve_time_s=spent[0],
            intersection_time_s=spent[1],
            optimization_time_s=spent[2],
            validation_time_s=spent[3],
            stage_check_time_s=spent[4],
        )
        out.append(candidate)
    return tuple(out)


class Planner:
    """The seqspa motion generator for one robot.

    Args:
        robot: the arm + gripper model.
        settings: :class:`PlannerSettings` (defaults: METHOD.md's values).
    """

    def __init__(self, robot: Robot, settings: PlannerSettings | None = None) -> None:
        self.robot = robot
        self.settings = settings or PlannerSettings()
        self._core = _core.Planner(robot._core, self.settings.to_core())

    def plan(
        self,
        q: ArrayLike,
        t_now: float,
        target_motion: Motion,
        target_rotation: ArrayLike,
        pregrasps: ArrayLike,
        obstacles: Sequence[Obstacle] = (),
        qd: ArrayLike | None = None,
        qdd: ArrayLike | None = None,
        latest_arrival: float | None = None,
        grasp_stages: GraspStageCheck | None = None,
        target_velocity: ArrayLike | None = None,
    ) -> PlanResult:
        """Plan a trajectory to each pregrasp and pick the fastest feasible one.

        Args:
            q, qd, qdd: the arm's state at t_now, (6,) each: rad, rad/s (default 0), rad/s^2 (default 0).
            t_now: absolute time, s.
            target_motion: the target's predicted motion (its centre).
            target_rotation: (3, 3) world_R_object, held over the motion.
            pregrasps: (k, 4, 4) object_T_tool of the pregrasps, in the order to try (best f first).
            obstacles: the obstacles, the belt and the target itself (``ignore_gripper=True``).
            latest_arrival: absolute time (s); a meeting after it is chosen only when no earlier one
                can be (a replan that keeps the arrival of the plan it replaces). None: no preference.
            grasp_stages: APPROACH, CLOSE and LIFT after each meeting, checked before the candidate is
                optimized (one grasp per pregrasp); a hit makes it ``stage_collision``. None: no check.
            target_velocity: (3,) m/s, the velocity the pregrasp is met with instead of the motion's
                (METHOD 7.3's no-prediction case: the target at rest at its current pose, met with
                its measured velocity). None: the motion's velocity at the meeting.

        Raises:
            SeqspaError: (a ValueError) for invalid input: non-finite values, wrong shapes, a start
                outside the joint limits, a bad obstacle, no pregrasps.
        """
        zeros = np.zeros(6)
        poses = real_array(pregrasps, "pregrasps")
        if poses.ndim == 2:
            poses = poses[None]
        if poses.ndim != 3 or poses.shape[1:] != (4, 4) or poses.shape[0] == 0:
            raise ValueError(f"pregrasps must have shape (k >= 1, 4, 4), got {poses.shape}")
        rotation = real_array(target_rotation, "target_rotation")
        if rotation.shape != (3, 3):
            raise ValueError(f"target_rotation must have shape (3, 3), got {rotation.shape}")
        if not np.isfinite(t_now):
            raise ValueError("t_now must be finite")
        latest = math.inf if latest_arrival is None else float(latest_arrival)
        if math.isnan(latest):
            raise ValueError("latest_arrival must be a time in s or None, got NaN")
        stages = None
        if grasp_stages is not None:
            if len(grasp_stages.T_OG) != poses.shape[0]:
                raise ValueError(
                    f"grasp_stages has {len(grasp_stages.T_OG)} grasps for {poses.shape[0]} pregrasps"
                )
            stages = grasp_stages.to_core() if grasp_stages.boxes else None
        core = self._core.plan(
            joint_vector(q, "q"),
            zeros if qd is None else joint_vector(qd, "qd"),
            zeros if qdd is None else joint_vector(qdd, "qdd"),
            float(t_now),
            body_motion(target_motion),
            rotation,
            poses,
            [obstacle.to_core() for obstacle in obstacles],
            latest,
            stages,
            None if target_velocity is None else real_array(target_velocity, "target_velocity").reshape(3),
        )
        candidates = _candidates(core, float(t_now))
        best = None if core.best < 0 else int(core.best)
        return PlanResult(candidates, best, float(core.wall_time_s), stages_checked=stages is not None)

    def in_collision(
        self, q: ArrayLike, t: float, obstacles: Sequence[Obstacle], inflation_m: float = 0.0
    ) -> bool:
        """True when the arm's OBBs at q (grown by inflation_m, m) overlap an obstacle at time t (s)."""
        return bool(
            self._core.in_collision(
                joint_vector(q, "q"), float(t), [o.to_core() for o in obstacles], inflation_m
            )
        )

    def clearance_bound(self, q: ArrayLike, t: float, obstacles: Sequence[Obstacle]) -> float:
        """The gap (m) that the validation certifies beyond validation_margin_m between the arm at q
        (rad) and the obstacles at time t (s): the OBBs' separation, refined by each link's convex hull
        where the boxes come nearer than validation_min_gap_m; -1 below that (a collision)."""
        return float(
            self._core.clearance_bound(joint_vector(q, "q"), float(t), [o.to_core() for o in obstacles])
        )

    def first_hit(
        self, qs: ArrayLike, times: ArrayLike, obstacles: Sequence[Obstacle], inflation_m: float = 0.0
    ) -> float:
        """The first of times (k,) s at which the arm at qs (k, 6) rad overlaps an obstacle placed at
        that time (link OBBs grown by inflation_m, m); inf if none does. One call for a whole path."""
        return float(
            self._core.first_hit(
                real_array(qs, "qs").reshape(-1, 6),
                real_array(times, "times").reshape(-1),
                [o.to_core() for o in obstacles],
                inflation_m,
            )
        )

    def first_hit_along(
        self,
        poses: ArrayLike,
        times: ArrayLike,
        seed: ArrayLike,
        t_from: float,
        obstacles: Sequence[Obstacle],
        inflation_m: float = 0.0,
    ) -> float:
        """Follow tool poses (k, 4, 4) at times (k,) s through IK (each the branch nearest the last,
        from seed (6,) rad; at an unreachable pose the arm stays at its last configuration): the first
        time >= t_from (s) whose link OBBs, grown by inflation_m (m), overlap an obstacle, whose arm
        comes within its self-collision margin, or whose elbow within ``min_abs_sin_elbow`` of
        straight (|sin q3|); inf if none does."""
        return float(
            self._core.first_hit_along(
                real_array(poses, "poses"),
                real_array(times, "times"),
                joint_vector(seed, "seed"),
                float(t_from),
                [o.to_core() for o in obstacles],
                inflation_m,
            )
        )
