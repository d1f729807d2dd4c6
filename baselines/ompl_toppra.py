"""OMPL RRT-Connect + toppra: the sampling-based baseline behind seqspa's planner call (issue 7).

For every pregrasp, in the request's order:

1. **Meeting time and joint goal** from seqspa's own intersection estimate (METHOD 7): the seqspa
   planner is run with ``max_iterations=0`` and only its candidates' ``arrival_time``, ``q_goal``,
   ``qd_goal``, ``pregrasp_pose`` and ``pregrasp_velocity`` are used (the initial spline it also
   builds is discarded; only its ``intersection_time_s`` is charged to this baseline's time).
2. **RRT-Connect** (OMPL 2.x) in joint space (``RealVectorStateSpace`` bounded by the robot's joint
   limits) from q0 to q_goal. A state is valid when the arm's OBBs, grown by
   ``collision_margin_m``, are clear of the *planning snapshot*: every obstacle frozen where it is at
   the meeting time (static boxes are where they always are; the target and the boxes riding with it
   are where the arm meets them).
   The straight segment q0 -> q_goal is tried first (RRT-Connect's own first connection, without
   building the trees); only when it collides does RRT-Connect run.
3. **Shortcutting**: OMPL's ``PathSimplifier``: vertex reduction, partial shortcuts and vertex
   reduction again, each with a fixed number of attempts (``shortcut_steps``); then the path is
   re-subdivided so no segment is longer than ``waypoint_spacing_rad``.
4. **toppra** on a cubic spline through the waypoints (chord-length parameter), joint velocity and
   acceleration limits = ``velocity_scale`` / ``acceleration_scale`` times the robot's limits, with
   the *specified duration* variant (``TOPPRAsd``) so the arm reaches the pregrasp exactly at the
   meeting time. If even the time-optimal parameterization is slower, the candidate is ``"late"``.
5. **Timed check** against the real, moving obstacles (seqspa's OBB check at every
   ``validation_step_s``, OBBs grown by ``validation_margin_m``). On a hit, the colliding obstacle's
   pose at the hit time is added to the snapshot (a moving obstacle) or the waypoint spacing is halved
   (a static one, i.e. the spline left the checked polyline), and steps 2-5 repeat, at most
   ``repair_rounds`` times; then the candidate is ``"collision"``.

Moving start and end states. toppra moves along a fixed path, so velocities can only be set along
it: the spline's end tangents are clamped to the directions of qd0 and qd_goal (unit speed per
chord-length unit) and toppra gets sd_start = |qd0|, sd_end = |qd_goal|. The trajectory therefore
starts with exactly qd0 (blended into the path; not stop-and-go) and ends with exactly qd_goal, the
joint velocity that moves the TCP with the target. Accelerations at the two ends are toppra's, not
qdd0 (a step in acceleration at the start, as any time-optimal parameterization has).

Determinism. Planning is stopped by an iteration count, never by wall time, and OMPL's global seed
generator is re-seeded (``RNG.setSeed``) right before each RRT-Connect / simplifier pair is built, so
the same settings and inputs give the identical trajectory in any process and any order of calls
(tested). OMPL's seed generator is process-global: two planners must not run in parallel threads of
one process (processes are fine).

Times: ``wall_time_s`` is the seqspa intersection searches (their ``intersection_time_s``) plus the
rest of this call. The validity checker is a Python callback into seqspa's C++ OBB check (17-40 us
per state, most of it the check itself), and toppra is pure Python; a C++ integration would be
faster, so the measured ratio favours seqspa by more than the algorithms alone would.
"""

from __future__ import annotations

import dataclasses
import logging
import math
import time
import warnings
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from seqspa.arrays import joint_vector
from seqspa.planning.obstacles import Obstacle
from seqspa.planning.planner import Candidate, Planner, PlanResult
from seqspa.planning.settings import PlannerSettings
from seqspa.planning.stage_check import GraspStageCheck
from seqspa.prediction import Motion
from seqspa.robot import Robot

from .common import require_positive
from .path_trajectory import PathTrajectory

__all__ = ["OMPL_TOPPRA_STATUSES", "OmplToppraPlanner", "OmplToppraSettings", "PathTrajectory"]

logger = logging.getLogger("seqspa")

OMPL_TOPPRA_STATUSES = (
    "ok",
    "no_intersection",  # seqspa's intersection estimate found no meeting time
    "start_in_collision",  # q0 collides (seqspa's start check, or the planning snapshot)
    "goal_in_collision",  # q_goal collides with the planning snapshot
    "no_path",  # RRT-Connect found no path within max_iterations
    "parameterization_failed",  # toppra found no parameterization (e.g. qd0 not controllable)
    "late",  # even the time-optimal parameterization arrives after the meeting time
    "collision",  # the timed trajectory still collides after repair_rounds repairs
    "limit_violation",  # toppra's result still exceeds the robot's limits at fine sampling after retries
    "not_planned",  # skipped: stop_at_first_feasible and an earlier arrival already succeeded
)
"""Candidate statuses of :class:`OmplToppraPlanner`: only "ok" trajectories are feasible."""


@dataclass(frozen=True)
class OmplToppraSettings:
    """RRT-Connect, shortcutting, toppra and checking settings of the baseline."""

    seed: int = 1  # OMPL seed (> 0); same seed + same input -> same trajectory
    max_iterations: int = 3000  # RRT-Connect iterations (termination-condition polls) per plan
    range_rad: float = 1.0  # RRT-Connect extension length in joint space, rad (0 = OMPL's default)
    check_resolution_rad: float = 0.05  # longest joint-space step between two checked states, rad
    collision_margin_m: float = 0.01  # OBB growth in the RRT's validity checker, m
    shortcut_steps: int = 40  # attempts of each shortcutting pass (vertex reduction, partial shortcuts)
    waypoint_spacing_rad: float = 0.3  # longest waypoint gap handed to the spline, rad
    gridpoints: int = 50  # toppra grid size along the path
    limit_retries: int = 2  # toppra re-runs with tighter limits when samples between grid points exceed them
    velocity_scale: float = 0.9  # toppra velocity limit as a fraction of the robot's (seqspa's too)
    acceleration_scale: float = 0.9  # toppra acceleration limit as a fraction of the robot's
    duration_tolerance_s: float = 1e-3  # arrival may be this much later than the meeting time, s
    validation_step_s: float = 0.01  # timed collision check period, s
    validation_margin_m: float = 0.005  # OBB growth in the timed check, m (as seqspa's validation)
    limit_check_step_s: float = 0.001  # period of the limit check of each parameterization, s
    repair_rounds: int = 2  # re-plans after a timed collision before giving up
    selection_window_s: float = 0.05  # arrivals this close to the earliest: the lower index wins
    stop_at_first_feasible: bool = False  # plan in arrival order, stop at the first success

    def __post_init__(self) -> None:
        for name in ("seed", "max_iterations", "shortcut_steps", "gridpoints"):
            if int(getattr(self, name)) < 1:
                raise ValueError(f"OmplToppraSettings.{name} must be >= 1, got {getattr(self, name)}")
        require_positive(
            self,
            (
                "check_resolution_rad",
                "waypoint_spacing_rad",
                "velocity_scale",
                "acceleration_scale",
                "validation_step_s",
                "limit_check_step_s",
            ),
        )
        if self.velocity_scale > 1.0 or self.acceleration_scale > 1.0:
            raise ValueError("OmplToppraSettings velocity_scale and acceleration_scale must be <= 1")
        if (
            self.limit_retries < 0
            or self.repair_rounds < 0
            or self.range_rad < 0.0
            or self.collision_margin_m < 0.0
        ):
            raise ValueError(
                "OmplToppraSettings limit_retries, repair_rounds, range_rad, collision_margin_m must be >= 0"
            )


def _snapshot(obstacle: Obstacle, t: float) -> Obstacle:
    """The obstacle frozen at its pose at time t (s)."""
    return Obstacle(
        half_extents=obstacle.half_extents,
        rotation=obstacle.rotation,
        motion=Motion.static(np.asarray(obstacle.center(t), dtype=np.float64), t),
        clearance_m=obstacle.clearance_m,
        gripper_clearance_m=obstacle.gripper_clearance_m,
        ignore_gripper=obstacle.ignore_gripper,
    )


def _is_static(obstacle: Obstacle) -> bool:
    points = np.asarray(obstacle.motion.control_points)
    return bool(np.all(points == points[0]))


def _densify(points: NDArray[np.float64], spacing: float) -> NDArray[np.float64]:
    """Waypoints (m, 6) with every segment split into pieces of at most ``spacing`` rad (inf-norm)."""
    keep = np.concatenate([[True], np.any(np.diff(points, axis=0) != 0.0, axis=1)])
    points = points[keep]
    out = [points[0]]
    for a, b in zip(points[:-1], points[1:], strict=True):
        pieces = max(1, math.ceil(float(np.max(np.abs(b - a))) / spacing))
        out.extend(a + (b - a) * (k / pieces) for k in range(1, pieces + 1))
    return np.array(out)


def direction_and_speed(
    v: NDArray[np.float64], fallback: NDArray[np.float64]
) -> tuple[NDArray[np.float64], float]:
    """(direction, speed): v's direction and norm, or the fallback's direction and 0 when v ~ 0."""
    speed = float(np.linalg.norm(v))
    if speed > 1e-9:
        return v / speed, speed
    return fallback / max(float(np.linalg.norm(fallback)), 1e-12), 0.0


class OmplToppraPlanner:
    """RRT-Connect + shortcutting + toppra, answering :meth:`seqspa.planning.Planner.plan`'s call.

    Args:
        robot: the arm + gripper model (limits and collision OBBs).
        settings: :class:`OmplToppraSettings`.
        intersection_settings: seqspa planner settings whose intersection search gives the meeting
            times (default: seqspa's defaults, so both methods aim at the same meeting).

    Raises:
        ImportError: naming the missing extra when ``ompl`` or ``toppra`` is not installed.
    """

    def __init__(
        self,
        robot: Robot,
        settings: OmplToppraSettings | None = None,
        intersection_settings: PlannerSettings | None = None,
    ) -> None:
        try:
            import ompl  # noqa: F401
            import toppra  # noqa: F401
        except ImportError as error:  # pragma: no cover - both are dependencies
            raise ImportError(
                f"OmplToppraPlanner needs the ompl and toppra packages (pip install ompl toppra): {error}"
            ) from None
        self.robot = robot
        self.settings = settings or OmplToppraSettings()
        base = intersection_settings or PlannerSettings()
        self._intersection = Planner(robot, dataclasses.replace(base, max_iterations=0))
        limits = robot.limits
        self._vlim = self.settings.velocity_scale * np.asarray(limits.velocity)
        self._alim = self.settings.acceleration_scale * np.asarray(limits.acceleration)

    # -- the planner call ------------------------------------------------------------------------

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
        """Plan to each pregrasp; the earliest feasible arrival wins (as :class:`Planner`).

        Arguments and errors are :meth:`seqspa.planning.Planner.plan`'s. qdd is accepted for the same
        call but not matched (toppra chooses the start acceleration); grasp_stages is accepted and not
        checked here (``stages_checked`` is False: the caller checks the feasible candidates).
        """
        start = time.perf_counter()
        q0 = joint_vector(q, "q")
        qd0 = np.zeros(6) if qd is None else joint_vector(qd, "qd")
        if not self.robot.within_limits(q0):
            raise ValueError(f"q must lie within the joint limits, got {q0}")
        goals = self._intersection.plan(
            q0,
            t_now,
            target_motion,
            target_rotation,
            pregrasps,
            obstacles,
            qd0,
            qdd,
            latest_arrival,
            target_velocity=target_velocity,
        )
        own_start = time.perf_counter()
        obstacles = tuple(obstacles)
        order = sorted(range(len(goals.candidates)), key=lambda k: goals.candidates[k].arrival_time)
        planned: dict[int, Candidate] = {}
        for k in order if self.settings.stop_at_first_feasible else range(len(goals.candidates)):
            planned[k] = self._candidate(q0, qd0, float(t_now), goals.candidates[k], obstacles)
            if self.settings.stop_at_first_feasible and planned[k].feasible:
                break
        candidates = tuple(
            planned[k] if k in planned else self._not_planned(g) for k, g in enumerate(goals.candidates)
        )
        feasible = [k for k, c in enumerate(candidates) if c.feasible]
        best = None
        if feasible:
            earliest = min(candidates[k].arrival_time for k in feasible)
            best = min(
                k
                for k in feasible
                if candidates[k].arrival_time <= earliest + self.settings.selection_window_s
            )
        charged = sum(c.intersection_time_s for c in goals.candidates)
        wall = charged + (time.perf_counter() - own_start)
        logger.debug(
            "ompl_toppra: %d candidates in %.1f ms", len(candidates), (time.perf_counter() - start) * 1e3
        )
        return PlanResult(candidates, best, wall)

    # -- one pregrasp ----------------------------------------------------------------------------

    def _candidate(
        self, q0: NDArray, qd0: NDArray, t_now: float, goal: Candidate, obstacles: tuple[Obstacle, ...]
    ) -> Candidate:
        start = time.perf_counter()
        result: dict = {"status": goal.status, "trajectory": None, "iterations": 0, "evaluations": 0}
        result["cost"] = {}
        if goal.status not in ("no_intersection", "start_in_collision"):
            if goal.arrival_time > t_now:
                result = self._solve(q0, qd0, t_now, goal, obstacles)
            else:  # pragma: no cover - the intersection search starts at t_min > 0
                result["status"] = "no_intersection"
        elapsed = time.perf_counter() - start
        return Candidate(
            status=result["status"],
            pregrasp_index=goal.pregrasp_index,
            trajectory=result["trajectory"],
            arrival_time=goal.arrival_time,
            q_goal=goal.q_goal,
            qd_goal=goal.qd_goal,
            pregrasp_pose=goal.pregrasp_pose,
            pregrasp_velocity=goal.pregrasp_velocity,
            cost=result["cost"],
            iterations=result["iterations"],
            evaluations=result["evaluations"],
            solve_time_s=goal.intersection_time_s + elapsed,
            intersection_time_s=goal.intersection_time_s,
            optimization_time_s=result.get("optimization_time_s", 0.0),
            validation_time_s=result.get("validation_time_s", 0.0),
        )

    @staticmethod
    def _not_planned(goal: Candidate) -> Candidate:
        return dataclasses.replace(
            goal,
            status="not_planned",
            trajectory=None,
            cost={},
            iterations=0,
            evaluations=0,
            solve_time_s=goal.intersection_time_s,
            optimization_time_s=0.0,
            validation_time_s=0.0,
        )

    def _solve(
        self, q0: NDArray, qd0: NDArray, t_now: float, goal: Candidate, obstacles: tuple[Obstacle, ...]
    ) -> dict:
        s = self.settings
        core = self._intersection._core
        arrival = goal.arrival_time
        real = [o.to_core() for o in obstacles]
        snapshot = [_snapshot(o, arrival) for o in obstacles]
        spacing = s.waypoint_spacing_rad
        out: dict = {"iterations": 0, "evaluations": 0, "cost": {}, "trajectory": None}
        out["optimization_time_s"] = 0.0
        out["validation_time_s"] = 0.0
        for _round in range(s.repair_rounds + 1):
            plan_start = time.perf_counter()
            frozen = [o.to_core() for o in snapshot]
            # In a repair round the added snapshot may block an end: the repair has failed.
            if core.in_collision(q0, arrival, frozen, s.collision_margin_m):
                out["status"] = "collision" if _round else "start_in_collision"
                return out
            if core.in_collision(goal.q_goal, arrival, frozen, s.collision_margin_m):
                out["status"] = "collision" if _round else "goal_in_collision"
                return out
            waypoints, iterations, evaluations = self._rrt_connect(q0, goal.q_goal, arrival, frozen)
            out["iterations"] += iterations
            out["evaluations"] += evaluations
            if waypoints is None:
                out["status"] = "no_path"
                out["optimization_time_s"] += time.perf_counter() - plan_start
                return out
            trajectory, status = self._parameterize(
                _densify(waypoints, spacing), qd0, goal.qd_goal, arrival - t_now, t_now
            )
            out["optimization_time_s"] += time.perf_counter() - plan_start
            out["cost"] = {
                "path_length_rad": float(np.sum(np.linalg.norm(np.diff(waypoints, axis=0), axis=1))),
                "waypoints": float(waypoints.shape[0]),
                "repairs": float(_round),
            }
            if trajectory is None:
                out["status"] = status
                return out
            check_start = time.perf_counter()
            hit = self._first_collision(trajectory, real)
            out["validation_time_s"] += time.perf_counter() - check_start
            out["trajectory"] = trajectory
            if hit is None:
                out["status"] = "ok"
                return out
            t_hit, index = hit
            if _is_static(obstacles[index]):
                spacing *= 0.5  # the spline strayed from the checked polyline: hug it closer
            else:
                snapshot.append(_snapshot(obstacles[index], t_hit))
        out["status"] = "collision"
        return out

    def _rrt_connect(
        self, q0: NDArray, q_goal: NDArray, t_snapshot: float, frozen: list
    ) -> tuple[NDArray[np.float64] | None, int, int]:
        """RRT-Connect + simplification against the frozen obstacles; (waypoints (m, 6) or None,
        iterations, validity checks)."""
        from ompl import base as ob
        from ompl import geometric as og
        from ompl import util as ou

        s = self.settings
        core = self._intersection._core
        limits = self.robot.limits
        # setSeed re-seeds OMPL's seed generator, so every RNG created below (the sampler's, the
        # simplifier's) repeats; after the first RNG OMPL logs an error that this "will not lead to
        # deterministic sampling", which holds only for RNGs that already exist (tested).
        ou.setLogLevel(ou.LogLevel.LOG_NONE)
        ou.RNG.setSeed(int(s.seed))
        ou.setLogLevel(ou.LogLevel.LOG_WARN)
        space = ob.RealVectorStateSpace(6)
        bounds = ob.RealVectorBounds(6)
        for j in range(6):
            bounds.setLow(j, float(limits.lower[j]))
            bounds.setHigh(j, float(limits.upper[j]))
        space.setBounds(bounds)
        si = ob.SpaceInformation(space)
        checks = [0]
        margin = s.collision_margin_m

        def valid(state) -> bool:
            checks[0] += 1
            return not core.in_collision(np.array(state[0:6]), t_snapshot, frozen, margin)

        si.setStateValidityChecker(valid)
        si.setStateValidityCheckingResolution(s.check_resolution_rad / space.getMaximumExtent())
        si.setup()
        start, goal = si.allocState(), si.allocState()
        for j in range(6):
            start[j] = float(q0[j])
            goal[j] = float(q_goal[j])
        if si.checkMotion(start, goal):  # the straight segment is free: RRT-Connect's first connection
            return np.array([q0, q_goal]), 0, checks[0]
        problem = ob.ProblemDefinition(si)
        problem.setStartAndGoalStates(start, goal)
        planner = og.RRTConnect(si)
        if s.range_rad > 0.0:
            planner.setRange(s.range_rad)
        planner.setProblemDefinition(problem)
        planner.setup()
        polls = [0]

        def stop_after(limit: int):
            def done() -> bool:
                polls[0] += 1
                return polls[0] > limit

            return ob.PlannerTerminationCondition(done)

        status = planner.solve(stop_after(s.max_iterations))
        iterations = polls[0]
        if not problem.hasExactSolution():
            logger.debug("RRT-Connect: %s after %d iterations", status, iterations)
            return None, iterations, checks[0]
        path = problem.getSolutionPath()
        simplifier = og.PathSimplifier(si)
        steps = s.shortcut_steps
        simplifier.reduceVertices(path, steps, max(1, steps // 4))
        simplifier.partialShortcutPath(path, steps, max(1, steps // 4))
        simplifier.reduceVertices(path, steps, max(1, steps // 4))
        points = np.array([path.getState(k)[0:6] for k in range(path.getStateCount())])
        points[0], points[-1] = q0, q_goal  # exact ends (OMPL copies them; guard the round trip)
        return points, iterations, checks[0]

    def _parameterize(
        self, waypoints: NDArray, qd0: NDArray, qd_goal: NDArray, duration: float, t_now: float
    ) -> tuple[PathTrajectory | None, str]:
        """toppra with the specified duration; (trajectory or None, status).

        toppra enforces the limits at its grid points only. The result is sampled every
        ``limit_check_step_s``; when it exceeds a robot limit by the ratio r between grid points,
        toppra runs again with its limits scaled by 0.98 / r (at most ``limit_retries`` times; the
        first retry also doubles the grid); a path that leaves the position limits is a limit
        violation at once. A failed parameterization is retried once on a grid twice as fine.
        """
        import toppra

        s = self.settings
        ss = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(waypoints, axis=0), axis=1))])
        if waypoints.shape[0] < 2 or ss[-1] < 1e-9:  # already at the goal: no path to time
            return None, "parameterization_failed"
        d0, sd0 = direction_and_speed(qd0, waypoints[1] - waypoints[0])
        d1, sd1 = direction_and_speed(qd_goal, waypoints[-1] - waypoints[-2])
        path = toppra.SplineInterpolator(ss, waypoints, bc_type=((1, d0), (1, d1)))
        scale, grid_size, refined = 1.0, s.gridpoints, False
        for _attempt in range(s.limit_retries + 2):
            grid = np.linspace(0.0, ss[-1], grid_size + 1)
            sd = self._toppra_sd(path, grid, scale, duration, sd0, sd1)
            if sd is None:
                if refined:
                    return None, "parameterization_failed"
                grid_size, refined = 2 * grid_size, True
                continue
            try:
                trajectory = PathTrajectory(path.cspl, grid, sd, t_now)
            except ValueError:
                return None, "parameterization_failed"
            if trajectory.duration > duration + s.duration_tolerance_s:
                return None, "late"
            # TOPPRAsd's bisection stops within its tolerance; finish exactly at the meeting time.
            trajectory = PathTrajectory(path.cspl, grid, sd * (trajectory.duration / duration), t_now)
            ratio = self._limit_ratio(trajectory)
            if ratio <= 1.0:
                return trajectory, "ok"
            if math.isinf(ratio):  # the path itself leaves the position limits: no timing helps
                return None, "limit_violation"
            scale *= 0.98 / ratio
            if not refined:  # the peak sits between grid points: resolve it
                grid_size, refined = 2 * grid_size, True
        return None, "limit_violation"

    def _toppra_sd(
        self, path, grid: NDArray, scale: float, duration: float, sd0: float, sd1: float
    ) -> NDArray[np.float64] | None:
        """Path velocities (N + 1,) at the grid from TOPPRAsd, or None."""
        import toppra.algorithm as algo
        import toppra.constraint as constraint

        instance = algo.TOPPRAsd(
            [
                constraint.JointVelocityConstraint(scale * self._vlim),
                constraint.JointAccelerationConstraint(scale * self._alim),
            ],
            path,
            gridpoints=grid,
            solver_wrapper="seidel",
        )
        instance.set_desired_duration(float(duration))
        with warnings.catch_warnings():
            # toppra reports unreachable durations with logging's deprecated Logger.warn
            warnings.simplefilter("ignore", DeprecationWarning)
            _, sd, _ = instance.compute_parameterization(sd0, sd1)
        if sd is None or not np.all(np.isfinite(sd)):
            return None
        return np.asarray(sd, dtype=np.float64)

    def _limit_ratio(self, trajectory: PathTrajectory) -> float:
        """The largest |qd| / v_max or |qdd| / a_max over samples every ``limit_check_step_s``
        (inf when a joint leaves its position limits)."""
        limits = self.robot.limits
        times = np.append(
            np.arange(trajectory.t_start, trajectory.t_end, self.settings.limit_check_step_s),
            trajectory.t_end,
        )
        q, qd, qdd = trajectory.sample(times)
        if np.any(q < limits.lower) or np.any(q > limits.upper):
            return math.inf
        return float(max(np.max(np.abs(qd) / limits.velocity), np.max(np.abs(qdd) / limits.acceleration)))

    def _first_collision(self, trajectory: PathTrajectory, real: list) -> tuple[float, int] | None:
        """(time, obstacle index) of the first timed collision with the real obstacles, or None."""
        s = self.settings
        core = self._intersection._core
        times = np.append(
            np.arange(trajectory.t_start, trajectory.t_end, s.validation_step_s), trajectory.t_end
        )
        qs, _, _ = trajectory.sample(times)
        for t, q in zip(times, qs, strict=True):
            if core.in_collision(q, float(t), real, s.validation_margin_m):
                for index, obstacle in enumerate(real):
                    if core.in_collision(q, float(t), [obstacle], s.validation_margin_m):
                        return float(t), index
                return float(t), 0  # pragma: no cover - the union collides, so one does
        return None
