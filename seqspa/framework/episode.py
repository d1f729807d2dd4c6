"""One episode of the SeqSPA loop in the pybullet world (METHOD.md sections 1, 10, 11, 12.4).

The loop, once per physics step (240 Hz, which is also the control rate of every stage):

1. **observe**: poll the camera (20 Hz, 50 ms latency, noise; :mod:`seqspa.sim.observations`) and feed
   one :class:`~seqspa.prediction.BezierPredictor` for the target and one per moving obstacle (belt and
   external boxes); static boxes become :meth:`Obstacle.box` at their latest observed pose. The loop
   never reads the simulator's true state except for the harness's own checks (success, failure,
   clearance), which never feed back into decisions.
2. **plan** (PREGRASP stage) when needed: no trajectory yet, the target's prediction error against the
   motion the plan used exceeds 0.02 m on 2 perception ticks in a row, or a moving obstacle's refitted
   prediction hits the rest of the plan (at least 0.1 s between replans); in the no-prediction methods
   at a fixed rate instead (METHOD 10.2). Pregrasps are filtered and ranked
   (:class:`~seqspa.grasping.PregraspFilter`) on the target's pose now, then planned
   (:class:`~seqspa.planning.Planner`): all survivors (``full``), or one at a time in rank order until
   one succeeds (``one_grasp`` methods).
3. **planning costs time**: a plan made from the information at time t is *delivered* at
   t + t_plan, with t_plan the measured wall time of filter + planner (``charge_planning_time =
   "measured"``) or a fixed nominal time (``"fixed"``, deterministic: the planner's wall-clock L-BFGS
   budget is then switched off too, so a seeded episode is reproducible). t_plan is rounded up to whole
   physics steps. In "measured" mode the L-BFGS wall-clock cap is ``planner_time_budget_s`` = 10 ms
   per trajectory (the planner's 2 ms default left most trajectories short of feasible once the
   gripper must keep 5 mm off the target's box; measured on conditions 1-5). Until delivery the arm
   keeps executing its previous command. The plan starts from the commanded state at the predicted
   delivery time (the previous trajectory sampled there), so q, qd and qdd stay continuous; a plan
   that arrives later than predicted is entered where it stands then.
4. **execute**: PREGRASP follows q(t), qd(t) of the trajectory with position control; at its end
   APPROACH tracks X_O(t) T_OP Trans(0, 0, backoff sigma(s)) for 0.5 s with the Cartesian controller
   (:mod:`seqspa.control`), then TRACK + CLOSE holds X_O(t) T_OG for 0.5 s while the fingers close, then
   LIFT raises the TCP 0.2 m in 1.0 s (x, y held) and HOLD keeps it there. X_O(t) is the target's
   predicted pose (the no-prediction methods: the latest observation moved on at its finite-difference
   velocity). A tracking error above 0.03 m in APPROACH or CLOSE aborts: the gripper reopens, the TCP
   rises 8 cm in 0.5 s (RETREAT), and the loop replans from there (at most 3 aborts, then "missed").
   The no-prediction methods switch to APPROACH when the TCP is within 1 cm and 3 deg of the current
   pregrasp and moving with the target within 0.05 m/s (METHOD 10.2); the others at the trajectory's end.
5. **evade** (not in the paper; off for the reactive baselines, which have no obstacle model): in LIFT,
   HOLD and RETREAT, and while resting in WAIT, a moving obstacle predicted to hit the arm makes
   the TCP move to the nearest clear place instead (:mod:`seqspa.framework.evasion`); an abort's
   retreat goes straight up unless that is in the way. In PREGRASP, besides the triggers of step 2, the
   target's refitted prediction hitting the rest of the trajectory (2 ticks in a row) replans too.

Outcome (the harness's true-state checks):

- **success**: the target's lowest point >= 0.10 m above the belt for 1 s, no robot-obstacle contact.
- **collision**: any contact of a robot link with an obstacle (static, belt box, external box), or of
  an *arm* link (base to wrist 3) with the belt surface or the floor. Contacts of the gripper (palm,
  fingers) with the belt surface are *not* collisions: the fingers of a low grasp brush the belt
  (our choice; the planner keeps the gripper 1 cm off the belt anyway).
- **knocked_over**: the target tilts more than 0.5 rad, or falls off the belt, before it is lifted.
- **missed**: the gripper closed and lifted but the target never reached 0.10 m.
- **dropped**: the target reached 0.10 m but fell below it within the 1 s hold.
- **timeout**: the time limit (30 s) or the target passing |x| = 1.0 m (linear belt) while a plan
  existed; **no_ik** / **no_plan** instead when the loop never got a feasible trajectory: no pregrasp
  survived the filter's IK test on any request (no_ik), or the planner was asked and found no
  feasible candidate (no_plan).

The dynamic grasping time (METHOD 12.4) runs from the first commanded motion (the delivery of the first
trajectory) to the end of gripper closing, successful trials only.
"""

from __future__ import annotations

import dataclasses
import logging
import math
import time
from dataclasses import dataclass, field
from functools import cache
from typing import Any

import numpy as np
from numpy.typing import NDArray

from seqspa.control.linear_move import LinearMove
from seqspa.control.tracking import CartesianTracker, TrackingSettings, min_jerk_ramp_rate
from seqspa.framework.evasion import EVASION_DOWN_M, evasion_duration_s, evasive_positions
from seqspa.framework.grasp_stages import (
    StageTiming,
    cartesian_goal,
    first_clear_candidate,
    first_hit,
    grasp_stage_hit,
)
from seqspa.framework.methods import MethodConfig, get_method, planner_settings
from seqspa.framework.perception import Perception
from seqspa.framework.requests import ObservedBox, PlanningRequest, call_groups, method_calls
from seqspa.framework.trace import EpisodeTrace
from seqspa.sim.conditions import BELT_END_X_M, EpisodeSpec

_LOG = logging.getLogger("seqspa")

__all__ = ["FAILURE_CAUSES", "EpisodeResult", "EpisodeSettings", "run_episode"]

FAILURE_CAUSES = ("collision", "missed", "dropped", "knocked_over", "timeout", "no_ik", "no_plan")
"""The failure causes an :class:`EpisodeResult` can carry."""

STAGES = ("wait", "pregrasp", "approach", "close", "lift", "hold", "retreat")
"""Execution stages; ``wait`` = no trajectory yet (the predictor warms up, or planning after an abort);
``retreat`` = the TCP backs off upwards after a tracking abort, before replanning."""

_GRIPPER_LINKS = frozenset({"gripper_palm", "gripper_left_finger", "gripper_right_finger", "gripper_tcp"})
_SYMMETRY = np.diag([-1.0, -1.0, 1.0, 1.0])  # S: the gripper turned half a turn about z_G
# the turntable ring is modelled near the target's predicted place this far ahead, s
RING_LOOKAHEAD_S = (0.0, 1.5, 3.0)


@dataclass(frozen=True)
class EpisodeSettings:
    """Harness and execution settings of one episode (units on every field)."""

    charge_planning_time: str = "measured"  # "measured" wall time, or "fixed" (deterministic)
    fixed_planning_time_s: float = 0.005  # nominal time charged per plan in "fixed" mode, s
    planner_time_budget_s: float = 0.01  # L-BFGS wall-clock cap per trajectory ("measured" mode), s
    initial_planning_estimate_s: float = 0.05  # delivery-time guess before the first measured plan, s
    approach_time_s: float = 0.5  # T_app, s (METHOD 11)
    close_time_s: float = 0.5  # T_close, s
    # lift distance, m: 0.2 as in the grasp database's physics test, which accepts a grasp that lets
    # the object slip <= 5 cm ([R]; METHOD 11's 0.15 m left no margin for that slip above 0.10 m)
    lift_height_m: float = 0.2
    lift_time_s: float = 1.0  # lift duration, s
    success_height_m: float = 0.10  # the target's lowest point above the belt for success, m
    success_hold_s: float = 1.0  # ... held this long, s
    knocked_over_tilt_rad: float = 0.5  # tilt that counts as knocked over, rad
    belt_clearance_m: float = 0.02  # arm clearance kept from the belt slab by the planner, m
    target_clearance_m: float = 0.03  # arm-link clearance from the target, m
    target_gripper_clearance_m: float | None = (
        0.005  # gripper clearance from the target box, m (None: ignore)
    )
    obstacle_clearance_m: float = 0.05  # arm clearance from the obstacles, m
    max_aborts: int = 3  # tracking aborts back to PREGRASP before the episode stops trying
    retreat_height_m: float = 0.08  # after an abort the TCP rises this much before replanning, m
    retreat_time_s: float = 0.5  # ... in this time, s
    post_check_step_s: float = 0.05  # time step of the obstacle check of APPROACH..LIFT after a trajectory, s
    rest_horizon_s: float = 1.0  # RETREAT / WAIT at rest: how far ahead a resting pose must stay clear, s
    time_limit_s: float | None = None  # None: the spec's (30 s)
    tracking: TrackingSettings = field(default_factory=TrackingSettings)

    def __post_init__(self) -> None:
        if self.charge_planning_time not in ("measured", "fixed"):
            raise ValueError(
                "EpisodeSettings.charge_planning_time must be 'measured' or 'fixed', "
                f"got {self.charge_planning_time!r}"
            )
        if not self.fixed_planning_time_s >= 0.0:
            raise ValueError("EpisodeSettings.fixed_planning_time_s must be >= 0")
        if not 1e-3 <= self.post_check_step_s <= 1.0:
            raise ValueError("EpisodeSettings.post_check_step_s must be in [0.001, 1] s")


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
        stage_times_s: simulated time spent in each stage of :data:`STAGES`, s.
        aborts: aborts of APPROACH / CLOSE back to PREGRASP (tracking error, or an obstacle predicted
            to hit the rest of the grasp).
        obstacle_aborts: those of them caused by an obstacle's prediction.
        emergency_stops: times the arm braked to rest because its plan was predicted to hit a moving
            obstacle and the replan found nothing (it then waits for a new plan).
        rejected_after_trajectory: feasible trajectories not taken because the APPROACH, CLOSE or LIFT
            after them was predicted to hit an obstacle box.
        evasions: moves of the TCP away from a moving obstacle predicted to hit the arm in LIFT, HOLD,
            RETREAT or at rest in WAIT (:mod:`seqspa.framework.evasion`).
        request_times_s: simulated time of every planning request, s.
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

    def to_dict(self) -> dict[str, Any]:
        """A JSON-ready dict (tuples become lists)."""
        out = dataclasses.asdict(self)
        for key in ("planning_times_s", "charged_times_s", "request_times_s"):
            out[key] = list(out[key])
        return out


# -- cached per-object and per-settings resources ---------------------------------------------------


@cache
def _robot():
    from seqspa.robot import Robot

    return Robot()


@cache
def _planner(settings):
    """The seqspa planner of these PlannerSettings (one per settings, kept)."""
    from seqspa.planning.planner import Planner

    return Planner(_robot(), settings)


@cache
def _ompl_toppra_planner():
    from baselines import OmplToppraPlanner

    return OmplToppraPlanner(_robot())


def _reactive_controller(name: str):
    """A fresh reactive baseline (it keeps state over an episode)."""
    from baselines import Pbvs, RuckigReactive

    return RuckigReactive(_robot()) if name == "ruckig" else Pbvs(_robot())


@cache
def _pregrasp_filter(object_name: str):
    from seqspa.grasping import PregraspFilter, load_object, load_pregrasps

    return PregraspFilter(load_pregrasps(object_name), obj=load_object(object_name))


# -- the episode ------------------------------------------------------------------------------------


@dataclass
class _Plan:
    trajectory: Any
    target_motion: Any
    T_OP: NDArray[np.float64]
    T_OG: NDArray[np.float64]
    backoff_m: float
    pregrasp_index: int


def _plan_for(ranked_pregrasp, trajectory, motion) -> _Plan:
    """The plan to a ranked pregrasp (turned half a turn about z_G when the filter flipped it)."""
    pregrasp = ranked_pregrasp.pregrasp
    symmetry = _SYMMETRY if ranked_pregrasp.flipped else np.eye(4)
    return _Plan(
        trajectory=trajectory,
        target_motion=motion,
        T_OP=pregrasp.T_OP @ symmetry,
        T_OG=pregrasp.T_OG @ symmetry,
        backoff_m=pregrasp.backoff_m,
        pregrasp_index=ranked_pregrasp.index,
    )


def run_episode(
    spec: EpisodeSpec,
    method: str | MethodConfig = "full",
    seed: int | None = None,
    settings: EpisodeSettings | None = None,
    trace: EpisodeTrace | None = None,
    requests: list | None = None,
) -> EpisodeResult:
    """Run one episode of ``method`` on ``spec`` in a headless pybullet world.

    Args:
        spec: the episode (:func:`seqspa.sim.conditions.make_episode`).
        method: a name of :data:`seqspa.framework.methods.METHODS` or a :class:`MethodConfig`.
        seed: the camera-noise seed (default: ``spec.seed``; common random numbers across methods).
        settings: harness settings (``charge_planning_time="fixed"`` for reproducible runs).
        trace: an :class:`~seqspa.framework.trace.EpisodeTrace` to fill (samples, plans, pictures).
        requests: a list to which every planner request is appended as a
            :class:`~seqspa.framework.requests.PlanningRequest` (the request corpus).

    Returns:
        The :class:`EpisodeResult`.
    """
    from seqspa.sim.observations import Camera
    from seqspa.sim.world import World

    config = get_method(method)
    settings = settings or EpisodeSettings()
    seed = spec.seed if seed is None else int(seed)
    with World(spec, robot=_robot()) as world:
        camera = Camera(seed=seed)
        world.attach_camera(camera)
        loop = _Loop(spec, config, settings, world, camera, seed, trace, requests)
        return loop.run()


class _Loop:
    """The state machine of one episode (see the module docstring)."""

    def __init__(
        self,
        spec,
        config: MethodConfig,
        settings: EpisodeSettings,
        world,
        camera,
        seed: int,
        trace=None,
        requests: list | None = None,
    ):
        self.spec, self.config, self.settings, self.trace = spec, config, settings, trace
        self.world, self.camera, self.seed = world, camera, seed
        self.robot = _robot()
        self.deterministic = settings.charge_planning_time == "fixed"
        self.timing = StageTiming.of(settings)
        self.requests = requests  # every planning request is appended here when given
        self.planner = _planner(
            planner_settings(0.0 if self.deterministic else settings.planner_time_budget_s)
        )
        # the trajectory planner (a baseline by name); self.planner also serves the collision checks
        self.trajectory_planner = _ompl_toppra_planner() if config.planner == "ompl_toppra" else self.planner
        self.controller = None if config.controller is None else _reactive_controller(config.controller)
        self.filter = _pregrasp_filter(spec.object_name)
        self.perception = Perception(config.use_prediction)
        self.h = world.settings.time_step_s
        self.time_limit = settings.time_limit_s if settings.time_limit_s is not None else spec.time_limit_s
        self.stage = "wait"
        self.stage_start = 0.0
        self.stage_times = dict.fromkeys(STAGES, 0.0)
        q, _ = world.arm_state()
        self.q_cmd, self.qd_cmd, self.qdd_cmd = q.copy(), np.zeros(6), np.zeros(6)
        self.plan: _Plan | None = None
        self.pending: tuple[float, _Plan | None] | None = None  # (delivery time, plan)
        self.planning_times: list[float] = []
        self.charged_times: list[float] = []
        self.n_feasible = 0
        self.last_plan_request = -math.inf
        self.last_failure: str | None = None  # "no_ik" / "no_plan" of the last request
        self.failures = {"no_ik": 0, "no_plan": 0}  # failed requests by cause
        self.error_ticks = 0
        self.target_hit_ticks = 0  # consecutive perception ticks the target's prediction hit the plan
        self.replan_flag = False
        self.first_motion_s: float | None = None
        self.close_end_s: float | None = None
        self.tracker: CartesianTracker | None = None
        self.lift_start_pose: NDArray[np.float64] | None = None  # TCP pose (4, 4) at LIFT / RETREAT start
        self.move: LinearMove | None = None  # the TCP position's move in LIFT, HOLD and RETREAT
        self.evasions = 0
        self.height_since: float | None = None
        self.reached_height = False
        self.aborts = 0
        self.min_clearance = 0.3
        self.has_boxes = bool(spec.obstacles)
        self.contacts_seen = 0
        self.call_start = 0
        self.n_requests = 0
        self.next_plan_due = 0.0  # controller mode: when the next cycle is due, s
        self.first_target_contact: tuple[str, float] | None = None
        self.request_times: list[float] = []
        self.collision_predicted = False  # the next request is made because the plan would collide
        self.pending_for_collision = False  # ... and the pending one was
        self.brake: tuple[float, NDArray[np.float64], NDArray[np.float64]] | None = None  # t0, q0, qd0
        self.emergency_stops = 0
        self.rejected_after_trajectory = 0  # feasible candidates dropped: APPROACH..LIFT would collide
        self.obstacle_aborts = 0  # aborts of APPROACH / CLOSE because an obstacle would hit the grasp
        self.estimate_s = (
            settings.fixed_planning_time_s if self.deterministic else settings.initial_planning_estimate_s
        )

    # -- bookkeeping --------------------------------------------------------------------------------
    def _set_stage(self, stage: str, t: float) -> None:
        _LOG.debug(
            "episode %s seed %d: %s -> %s at t=%.3f", self.spec.condition, self.seed, self.stage, stage, t
        )
        self.stage, self.stage_start = stage, t

    def _result(self, failure: str | None, t: float, detail: str) -> EpisodeResult:
        grasp_time = None
        if failure is None and self.first_motion_s is not None and self.close_end_s is not None:
            grasp_time = self.close_end_s - self.first_motion_s
        return EpisodeResult(
            condition=self.spec.condition,
            object_name=self.spec.object_name,
            seed=self.seed,
            method=self.config.name,
            success=failure is None,
            failure=failure,
            grasp_time_s=grasp_time,
            end_time_s=t,
            n_plans=len(self.planning_times),
            n_requests=self.n_requests,
            n_feasible_plans=self.n_feasible,
            planning_times_s=tuple(self.planning_times),
            charged_times_s=tuple(self.charged_times),
            chosen_pregrasp=None if self.plan is None else self.plan.pregrasp_index,
            min_clearance_m=self.min_clearance,
            stage_times_s=dict(self.stage_times),
            aborts=self.aborts,
            first_target_contact=self.first_target_contact,
            detail=detail,
            obstacle_aborts=self.obstacle_aborts,
            emergency_stops=self.emergency_stops,
            rejected_after_trajectory=self.rejected_after_trajectory,
            request_times_s=tuple(self.request_times),
            evasions=self.evasions,
        )

    def _never_planned_cause(self) -> str:
        """timeout once a trajectory was delivered; else no_plan if the planner ever failed, else no_ik."""
        if self.first_motion_s is not None:
            return "timeout"
        if self.failures["no_plan"]:
            return "no_plan"
        return "no_ik" if self.failures["no_ik"] else "timeout"

    def _collision(self) -> str | None:
        log = self.world.contact_log
        for contact in log[self.contacts_seen :]:
            if contact.kind in ("static", "belt", "external"):
                return f"{contact.robot_link} touched {contact.obstacle} at t={contact.time_s:.3f}"
            if contact.robot_link not in _GRIPPER_LINKS:
                return f"{contact.robot_link} touched the {contact.obstacle} at t={contact.time_s:.3f}"
        self.contacts_seen = len(log)
        return None

    # -- planning -----------------------------------------------------------------------------------
    def _planning_obstacles(self, t: float, q0: NDArray[np.float64]):
        """What the planner avoids from t (s) on, the arm starting at q0 (rad): the conveyor (for the
        ring, the chord boxes near the arm and the target's predicted path), the target and the
        observed boxes along their predictions."""
        from seqspa.framework.belt_model import linear_belt_box, ring_belt_boxes
        from seqspa.planning.obstacles import Obstacle

        s = self.settings
        if self.spec.path == "linear":
            obstacles = [linear_belt_box(self.spec.belt_radius_m, s.belt_clearance_m)]
        else:
            motion = self.perception.motion("target", t)
            points = [motion.position(t + dt) for dt in RING_LOOKAHEAD_S]
            points += [self.robot.frame_pose(q0, frame)[:3, 3] for frame in ("forearm_link", "tool0")]
            azimuths = [math.atan2(p[1], p[0]) for p in points]
            obstacles = ring_belt_boxes(self.spec.belt_radius_m, azimuths, s.belt_clearance_m)
        target = self.perception.latest["target"]
        obstacles.append(
            Obstacle(
                target.half_extents,
                self.perception.target_pose(t)[:3, :3],
                self.perception.motion("target", t),
                clearance_m=s.target_clearance_m,
                gripper_clearance_m=s.target_gripper_clearance_m or 0.0,
                ignore_gripper=s.target_gripper_clearance_m is None,
            )
        )
        for _, _, half, rotation, motion in self.perception.obstacles(t):
            obstacles.append(Obstacle(half, rotation, motion, clearance_m=s.obstacle_clearance_m))
        return obstacles

    def _request_plan(self, t: float) -> None:
        """Plan now from the information at t; the result is delivered after the charged time."""
        from seqspa.robot import OrientedBoxes

        self.last_plan_request = t
        self.pending_for_collision, self.collision_predicted = self.collision_predicted, False
        self.n_requests += 1
        self.request_times.append(t)
        self.replan_flag = False
        self.error_ticks = 0
        self.target_hit_ticks = 0
        steps = max(1, math.ceil(self.estimate_s / self.h - 1e-9))
        t_start = t + steps * self.h
        q0, qd0, qdd0 = self._commanded_state(t_start)
        T_WO = self.perception.target_pose(t_start)
        boxes = self.perception.obstacles(t_start)
        if boxes:
            oriented = OrientedBoxes(
                np.array([m.position(t_start) for *_, m in boxes]),
                np.array([b[3] for b in boxes]),
                np.array([b[2] for b in boxes]),
                tuple(b[0] for b in boxes),
            )
        else:
            oriented = None
        self.call_start = len(self.planning_times)
        wall0 = time.perf_counter()
        ranked = self.filter.filter_and_rank(T_WO, oriented, self.robot.fk(q0), q0, self.robot)
        plan: _Plan | None = None
        if len(ranked) == 0:
            self.last_failure = "no_ik" if "ik" in ranked.rejected.values() else "no_plan"
            self.failures[self.last_failure] += 1
            self._charge(t, wall0, None)
            return
        motion = self.perception.motion("target", t_start)
        if self.controller is not None:  # a reactive baseline: the goal is the best-ranked pregrasp
            plan = _plan_for(ranked.ranked[0], None, motion)
            self.n_feasible += 1
            self._charge(t, wall0, plan)
            return
        rotation = T_WO[:3, :3]
        obstacles = self._planning_obstacles(t_start, q0)
        poses = [_plan_for(r, None, motion).T_OP for r in ranked.ranked]
        if self.requests is not None:
            self._record_request(t, t_start, (q0, qd0, qdd0), motion, boxes, obstacles, ranked.ranked)
        # all pregrasps in one call; controller mode: the best-f one, next cycle again; one grasp:
        # the best-f one, on failure the next in rank order (METHOD 12.3)
        groups = call_groups(method_calls(self.config), len(poses))
        for group in groups:
            remaining = list(group)
            while remaining:
                result = self.trajectory_planner.plan(
                    q0,
                    t_start,
                    motion,
                    rotation,
                    np.array([poses[i] for i in remaining]),
                    obstacles,
                    qd0,
                    qdd0,
                )
                plan = self._select(result, [ranked.ranked[i] for i in remaining], motion, t_start)
                if plan is not None:
                    break
                # the planner skips candidates a valid one beats; if that one was rejected, their turn
                remaining = [
                    remaining[c.pregrasp_index] for c in result.candidates if c.status == "not_planned"
                ]
            if plan is not None:
                break
            if self.config.all_pregrasps or group is groups[-1]:
                break
            # one-grasp methods: each further attempt is its own planner call, charged separately
            self._charge(t, wall0, None, deliver=False)
            wall0 = time.perf_counter()
        if plan is None:
            self.last_failure = "no_plan"
            self.failures["no_plan"] += 1
        else:
            self.n_feasible += 1
        self._charge(t, wall0, plan)

    def _record_request(self, t: float, t_start: float, state, motion, boxes, obstacles, ranked) -> None:
        """Append the request being made to ``self.requests``."""
        plans = [_plan_for(r, None, motion) for r in ranked]
        target = self.perception.latest["target"]
        self.requests.append(
            PlanningRequest(
                condition=self.spec.condition,
                object_name=self.spec.object_name,
                path=self.spec.path,
                episode_seed=self.seed,
                method=self.config.name,
                index=self.n_requests - 1,
                stage=self.stage,
                t_request=t,
                t_start=t_start,
                q=np.array(state[0], dtype=np.float64),
                qd=np.array(state[1], dtype=np.float64),
                qdd=np.array(state[2], dtype=np.float64),
                target_motion=motion,
                target_rotation=np.array(target.rotation, dtype=np.float64),
                target_half_extents=np.array(target.half_extents, dtype=np.float64),
                boxes=tuple(ObservedBox(n, k, np.array(h), np.array(r), m) for n, k, h, r, m in boxes),
                obstacles=tuple(obstacles),
                pregrasp_index=tuple(p.pregrasp_index for p in plans),
                T_OP=np.array([p.T_OP for p in plans]),
                T_OG=np.array([p.T_OG for p in plans]),
                backoff_m=np.array([p.backoff_m for p in plans], dtype=np.float64),
                f=np.array([r.f for r in ranked], dtype=np.float64),
                calls=method_calls(self.config),
                planner_settings=dataclasses.asdict(self.planner.settings),
                timing=self.timing,
                check_margin_m=self.config.collision_check_margin_m,
            )
        )

    def _select(self, result, ranked: list, motion, t_start: float) -> _Plan | None:
        """The fastest feasible candidate whose APPROACH, CLOSE and LIFT stay clear of every observed
        obstacle box (predicted along their motions); None if there is none."""
        plans = [_plan_for(r, None, motion) for r in ranked]
        boxes = self._box_obstacles(t_start) if self.has_boxes else []
        chosen, rejected = first_clear_candidate(
            result.candidates,
            plans,
            self.planner,
            self.perception.target_poses,
            boxes,
            self.timing,
            self.config.collision_check_margin_m,
        )
        self.rejected_after_trajectory += rejected
        if chosen is None:
            return None
        candidate = result.candidates[chosen]
        plan = plans[candidate.pregrasp_index]
        plan.trajectory = candidate.trajectory
        return plan

    def _charge(self, t: float, wall0: float, plan: _Plan | None, deliver: bool = True) -> None:
        wall = time.perf_counter() - wall0
        charged = self.settings.fixed_planning_time_s if self.deterministic else wall
        self.planning_times.append(wall)
        self.charged_times.append(charged)
        if not deliver:
            return
        total = sum(self.charged_times[self.call_start :])  # every planner call of this request
        steps = max(1, math.ceil(total / self.h - 1e-9))
        if not self.deterministic:
            self.estimate_s = max(self.settings.fixed_planning_time_s, 0.5 * self.estimate_s + 0.5 * wall)
        self.pending = (t + steps * self.h, plan)

    def _commanded_state(self, t: float):
        """(q, qd, qdd) the arm is commanded to have at time t (s)."""
        if self.stage == "pregrasp" and self.plan is not None:
            if self.plan.trajectory is None:  # reactive: the last command
                return self.q_cmd.copy(), self.qd_cmd.copy(), np.zeros(6)
            return self.plan.trajectory.sample(t)
        if self.brake is not None:
            return self._braking_state(t)
        return self.q_cmd.copy(), np.zeros(6), np.zeros(6)

    def _braking_state(self, t: float):
        """(q, qd, qdd) at t (s) of the stop that began at brake[0]: every joint decelerates at its
        acceleration limit until it rests."""
        t0, q0, qd0 = self.brake
        a = np.asarray(self.robot.spec.acceleration_limit, dtype=np.float64)
        t_stop = np.abs(qd0) / a
        tau = np.minimum(max(t - t0, 0.0), t_stop)
        decel = -np.sign(qd0) * a
        q = q0 + qd0 * tau + 0.5 * decel * tau**2
        moving = tau < t_stop
        return q, np.where(moving, qd0 + decel * tau, 0.0), np.where(moving, decel, 0.0)

    def _stop(self, t: float) -> None:
        """The plan is predicted to collide and no new plan came: brake along the current command and
        wait for the next plan (METHOD 10.1's replanning has nothing better to offer)."""
        q, qd, _ = self.plan.trajectory.sample(t)
        self.brake = (t, q, qd)
        self.plan = None
        self.emergency_stops += 1
        self.replan_flag = True
        self._set_stage("wait", t)

    def _deliver(self, t: float) -> None:
        _, plan = self.pending
        self.pending = None
        if plan is None:
            if self.pending_for_collision and self.stage == "pregrasp" and self.plan is not None:
                self._stop(t)
            return
        self.brake = None
        if self.controller is not None and self.stage == "wait":
            self.controller.reset(*self.world.arm_state())
        self.plan = plan
        if self.first_motion_s is None:
            self.first_motion_s = t
        if self.stage in ("wait", "pregrasp"):
            self._set_stage("pregrasp", t)

    def _rest_of_trajectory(self, t: float) -> list[tuple[float, NDArray[np.float64]]]:
        """(time s, joints (6,) rad) of the current trajectory from t to its end, every
        ``collision_check_step_s``."""
        traj = self.plan.trajectory
        times = np.arange(t, traj.t_end + 1e-9, self.config.collision_check_step_s)
        return [(float(tc), traj.sample(float(tc))[0]) for tc in times]

    def _plan_in_collision(self, t: float, rest=None) -> bool:
        """Whether a moving obstacle's refitted prediction hits the rest of the plan: the trajectory
        (PREGRASP; ``rest``: its :meth:`_rest_of_trajectory` if already sampled) and the predicted
        APPROACH, CLOSE and LIFT after it (or their rest, later)."""
        if self.plan is None or self.plan.trajectory is None:
            return False
        obstacles = self._box_obstacles(t, kinds=("belt", "external"))
        if not obstacles:
            return False
        traj = self.plan.trajectory
        if self.stage == "pregrasp":
            if self._boxes_hit(self._rest_of_trajectory(t) if rest is None else rest, obstacles):
                return True
            q_end = traj.sample(traj.t_end)[0]
            return self._grasp_stages_hit(self.plan, traj.t_end, q_end, obstacles)
        if self.stage in ("approach", "close"):  # the Cartesian stages: their rest, from here
            start = self.stage_start - (self.settings.approach_time_s if self.stage == "close" else 0.0)
            q_now = self.tracker.q_cmd
            return self._grasp_stages_hit(self.plan, start, q_now, obstacles, t_from=t)
        return False

    # -- perception tick ----------------------------------------------------------------------------
    def _perceive(self, t: float) -> None:
        updates = self.perception.update(self.camera.poll(t))
        if not updates:
            return
        if self.has_boxes:
            self.min_clearance = min(self.min_clearance, self.world.min_clearance())
        if self.stage in ("approach", "close") and self.has_boxes and self._plan_in_collision(t):
            self.obstacle_aborts += 1
            self._abort(t, "an obstacle's prediction hits the rest of the grasp")
            return
        if self.has_boxes and self.config.evade_obstacles and self._cartesian_rest(t):
            self._guard_cartesian_hold(t)
            if self.stage != "wait":
                return
        if self.stage != "pregrasp" or self.plan is None or not self.config.use_prediction:
            return
        for stamp, position in updates:
            error = self.plan.target_motion.prediction_error(stamp, position)
            self.error_ticks = self.error_ticks + 1 if error > self.config.prediction_error_threshold_m else 0
            if self.error_ticks >= self.config.prediction_error_ticks:
                self.replan_flag = True
        if self.replan_flag or self.plan.trajectory is None:
            return
        rest = self._rest_of_trajectory(t)  # sampled once for both checks below
        if self.config.replan_on_target_hit:  # the target's prediction hits it, 2 ticks in a row
            hit = self._trajectory_hits_target(t, rest)
            self.target_hit_ticks = self.target_hit_ticks + 1 if hit else 0
            if self.target_hit_ticks >= self.config.prediction_error_ticks:
                self.replan_flag = True
                self.collision_predicted = True
        if not self.replan_flag and self._plan_in_collision(t, rest):
            self.replan_flag = True
            self.collision_predicted = True

    def _needs_plan(self, t: float) -> bool:
        if self.pending is not None or self.stage not in ("wait", "pregrasp"):
            return False
        if not self.perception.target_ready():
            return False
        if self.config.control_rate_hz is not None:
            # a fixed schedule, so the mean rate holds although requests fall on whole physics steps
            if t < self.next_plan_due - 1e-9:
                return False
            period = 1.0 / self.config.control_rate_hz
            self.next_plan_due = max(self.next_plan_due + period, t - period + 1e-9)
            return True
        if t - self.last_plan_request < self.config.min_replan_interval_s:
            return False
        return self.plan is None or self.replan_flag

    # -- stages -------------------------------------------------------------------------------------
    def _cartesian_goal(
        self,
        stage: str,
        elapsed: float,
        X_O: NDArray[np.float64],
        plan: _Plan,
        lift_start: NDArray[np.float64] | None,
    ) -> NDArray[np.float64]:
        """Desired TCP pose (4, 4) ``elapsed`` s into a Cartesian stage, the target at X_O."""
        return cartesian_goal(stage, elapsed, X_O, plan, lift_start, self.timing)

    def _desired(self, t: float) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Desired TCP pose (4, 4) and its twist (6,) for the current Cartesian stage."""
        X_O = self.perception.target_pose(t)
        twist_O = self.perception.target_twist(t)
        plan, s, elapsed = self.plan, self.settings, t - self.stage_start
        if self.stage in ("approach", "close"):
            X_d = self._cartesian_goal(self.stage, elapsed, X_O, plan, self.lift_start_pose)
            twist = twist_O.copy()
            if self.stage == "approach":
                rate = plan.backoff_m * min_jerk_ramp_rate(elapsed / s.approach_time_s) / s.approach_time_s
                twist[:3] += rate * X_d[:3, 2]
            # the grasp point's velocity includes the target's spin about z
            twist[:3] += np.cross(twist_O[3:], X_d[:3, 3] - X_O[:3, 3])
            return X_d, twist
        # lift / hold / retreat: the TCP's straight move, orientation held
        X_d = self.lift_start_pose.copy()
        X_d[:3, 3] = self.move.position(t)
        twist = np.zeros(6)
        twist[:3] = self.move.velocity(t)
        return X_d, twist

    def _start_vertical_move(self, t: float, height_m: float, duration_s: float) -> None:
        """LIFT or RETREAT: from the TCP's commanded pose, straight up height_m (m) in duration_s (s)."""
        self.lift_start_pose = self.robot.fk(self.tracker.q_cmd)
        p0 = self.lift_start_pose[:3, 3]
        self.move = LinearMove.between(t, p0, p0 + np.array([0.0, 0.0, height_m]), duration_s)

    def _move_configs(self, move: LinearMove, t_from: float, t_to: float, seed, pose):
        """Predicted (time s, joints (6,) rad) of the TCP following move from t_from to t_to (s), every
        ``post_check_step_s``, at the orientation of pose (4, 4), through IK seeded along the way from
        seed (6,); None if a pose is out of reach."""
        out = []
        q = seed
        X = np.array(pose, dtype=np.float64)
        for tc in np.arange(t_from, t_to + 1e-9, self.settings.post_check_step_s):
            X[:3, 3] = move.position(float(tc))
            q = self.robot.ik_nearest(X, seed=q)
            if q is None:
                return None
            out.append((float(tc), q))
        return out

    def _cartesian_rest(self, t: float) -> bool:
        """Whether the TCP follows a straight move (LIFT, HOLD, RETREAT) or the arm rests (WAIT, not
        braking), at t (s)."""
        if self.stage in ("lift", "hold", "retreat"):
            return True
        if self.stage != "wait":
            return False
        return self.brake is None or not np.any(self._braking_state(t)[1])  # the stop has ended

    def _clear_move(
        self,
        t: float,
        nominal: LinearMove,
        window_end: float,
        seed: NDArray[np.float64],
        pose,
        min_z: float,
    ) -> LinearMove | None:
        """``nominal`` if its rest, held until window_end (s), stays clear of the moving obstacles'
        predictions; else the nearest evasive move (:func:`evasive_positions` around its goal, none
        below min_z, m) clear of every box by ``evasion_margin_m``; with none, the one hit last (later
        than nominal); None if no move is better. IK from the joints seed (6,), rad, at the
        orientation of pose (4, 4)."""
        moving = self._box_obstacles(t, kinds=("belt", "external"))
        configs = self._move_configs(nominal, t, max(window_end, nominal.t_end_s), seed, pose)
        if not moving or (configs is not None and not self._boxes_hit(configs, moving)):
            return nominal
        every = self._box_obstacles(t)
        best, best_hit = None, -math.inf if configs is None else self._first_hit(configs, every)
        p_now = nominal.position(t)
        for goal in evasive_positions(nominal.p1):
            if goal[2] < min_z - 1e-9:
                continue
            duration = evasion_duration_s(float(np.linalg.norm(goal - p_now)))
            move = LinearMove.between(t, p_now, goal, duration)
            configs = self._move_configs(move, t, max(window_end, move.t_end_s), seed, pose)
            if configs is None:
                continue
            if not self._boxes_hit(configs, every, self.config.evasion_margin_m):
                _LOG.debug("t=%.3f: %s evades to %s", t, self.stage, np.round(goal, 3))
                self.evasions += 1
                return move
            hit = self._first_hit(configs, every)
            if hit > best_hit:
                best, best_hit = move, hit
        if best is not None:
            _LOG.debug(
                "t=%.3f: %s evades to %s, hit later (%.3f s)", t, self.stage, np.round(best.p1, 3), best_hit
            )
            self.evasions += 1
        return best

    def _first_hit(self, configs, obstacles, margin_m: float | None = None) -> float:
        """Time (s) of the first (t, q) of configs that overlaps an obstacle at t (link OBBs grown by
        margin_m, m; default the method's ``collision_check_margin_m``); inf if none does."""
        margin = self.config.collision_check_margin_m if margin_m is None else margin_m
        return first_hit(self.planner, configs, obstacles, margin)

    def _guard_cartesian_hold(self, t: float) -> None:
        """LIFT / HOLD / RETREAT, and WAIT at rest: when a moving obstacle's prediction hits the rest
        of the TCP's move (LIFT / HOLD: until the success window ends; else for the next
        ``rest_horizon_s``), move to the nearest clear place instead (WAIT: as a new RETREAT)."""
        s = self.settings
        if self.stage == "wait":  # at rest: a move that stays where it is
            pose = self.robot.fk(self.q_cmd)
            nominal = LinearMove.between(t, pose[:3, 3], pose[:3, 3], s.post_check_step_s)
            seed, window_end = self.q_cmd, t + s.rest_horizon_s
        else:
            nominal, seed, pose = self.move, self.tracker.q_cmd, self.lift_start_pose
            if self.stage in ("lift", "hold"):
                since = self.height_since if self.height_since is not None else self.move.t_end_s
                window_end = max(since, t) + s.success_hold_s
            else:
                window_end = max(t, self.move.t_end_s) + s.rest_horizon_s
        # never lower than now, and a held object never below 5 cm under its nominal lift
        min_z = float(nominal.position(t)[2])
        if self.stage in ("lift", "hold"):
            min_z = min(min_z, float(self.lift_start_pose[2, 3]) + s.lift_height_m - EVASION_DOWN_M)
        move = self._clear_move(t, nominal, window_end, seed, pose, min_z)
        if move is None or move is nominal:
            return
        self.move = move
        if self.stage == "wait":
            self.tracker = CartesianTracker(self.robot, self.q_cmd, s.tracking)
            self.lift_start_pose = pose
            self.brake = None
            self.pending = None  # planned from a start the box is about to reach
            self.replan_flag = True
            self._set_stage("retreat", t)

    def _grasp_stages_hit(
        self, plan: _Plan, t_end: float, q_end: NDArray[np.float64], obstacles, t_from: float | None = None
    ) -> bool:
        """Whether APPROACH, CLOSE and LIFT after a trajectory that ends at t_end in q_end, predicted on
        the target's current prediction (from t_from on), hit an obstacle (:func:`grasp_stage_hit`)."""
        margin = self.config.collision_check_margin_m
        hit = grasp_stage_hit(
            self.planner,
            self.perception.target_poses,
            plan,
            t_end,
            q_end,
            obstacles,
            margin,
            self.timing,
            t_from,
        )
        return hit < math.inf

    def _boxes_hit(self, configs, obstacles, margin_m: float | None = None) -> bool:
        """Whether any (t, q) of configs overlaps an obstacle at t (margin as in :meth:`_first_hit`)."""
        return self._first_hit(configs, obstacles, margin_m) < math.inf

    def _trajectory_hits_target(self, t: float, rest) -> bool:
        """Whether the rest of the trajectory (``rest``, :meth:`_rest_of_trajectory` at t) overlaps the
        target's box on its prediction refitted at t (s). A target that drifts less than the
        prediction-error threshold can still move into the arm's path: the plan kept the gripper only
        5 mm off the box it predicted."""
        from seqspa.planning.obstacles import Obstacle

        target = Obstacle(
            self.perception.latest["target"].half_extents,
            self.perception.target_pose(t)[:3, :3],
            self.perception.motion("target", t),
        )
        return self._boxes_hit(rest, [target], self.config.target_check_margin_m)

    def _box_obstacles(self, t: float, kinds: tuple[str, ...] = ("static", "belt", "external")) -> list:
        from seqspa.planning.obstacles import Obstacle

        return [
            Obstacle(half, rot, motion) for _, _, half, rot, motion in self.perception.obstacles(t, kinds)
        ]

    def _at_pregrasp(self, t: float, q: NDArray[np.float64], qd: NDArray[np.float64]) -> bool:
        """No-prediction methods: the TCP is at the current pregrasp, moving with the target."""
        plan = self.plan
        X_P = self.perception.target_pose(t) @ plan.T_OP
        pose = self.robot.fk(q)
        dp = float(np.linalg.norm(X_P[:3, 3] - pose[:3, 3]))
        c = self.config
        if dp > c.approach_tolerance_m:
            return False
        cos = 0.5 * (np.trace(X_P[:3, :3] @ pose[:3, :3].T) - 1.0)
        if math.acos(min(1.0, max(-1.0, cos))) > c.approach_tolerance_rad:
            return False
        v = (self.robot.jacobian(q) @ qd)[:3]
        return (
            float(np.linalg.norm(v - self.perception.target_twist(t)[:3])) <= c.approach_speed_tolerance_mps
        )

    def _control(self, t: float) -> None:
        """Command the arm for the step that starts at t."""
        world = self.world
        if self.stage == "wait":
            if self.brake is not None:
                q, qd, _ = self._braking_state(t)
                self.q_cmd = q
                world.command_positions(q, qd)
                return
            world.command_positions(self.q_cmd)
            return
        if self.stage == "pregrasp" and self.plan.trajectory is None:
            self._react(t)
            return
        if self.stage == "pregrasp":
            traj = self.plan.trajectory
            q, qd, qdd = traj.sample(t)
            self.q_cmd, self.qd_cmd, self.qdd_cmd = q, qd, qdd
            world.command_positions(q, qd)
            arrived = t >= traj.t_end - 1e-9
            if self.config.control_rate_hz is not None:
                q_meas, qd_meas = world.arm_state()
                arrived = self._at_pregrasp(t, q_meas, qd_meas)
            if arrived:
                self.tracker = CartesianTracker(self.robot, q, self.settings.tracking)
                self.pending = None
                self._set_stage("approach", t)
            return
        q_meas, _ = world.arm_state()
        X_d, twist = self._desired(t)
        if self.stage in ("approach", "close"):
            error, _ = self.tracker.pose_error(q_meas, X_d)
            if error > self.config.max_tracking_error_m:
                self._abort(t, f"tracking error {error:.3f} m")
                return
        q_cmd, qd_cmd = self.tracker.step(q_meas, X_d, twist, self.h)
        self.q_cmd, self.qd_cmd = q_cmd, qd_cmd
        world.command_positions(q_cmd, qd_cmd)

    def _react(self, t: float) -> None:
        """PREGRASP of a reactive baseline: one controller step toward the moving pregrasp pose."""
        q_meas, qd_meas = self.world.arm_state()
        X_O = self.perception.target_pose(t)
        twist_O = self.perception.target_twist(t)
        X_goal = X_O @ self.plan.T_OP
        twist = twist_O.copy()
        twist[:3] += np.cross(twist_O[3:], X_goal[:3, 3] - X_O[:3, 3])
        q_cmd, qd_cmd = self.controller.command(t, q_meas, qd_meas, X_goal, twist, self.h)
        self.q_cmd, self.qd_cmd = np.asarray(q_cmd, dtype=np.float64), np.asarray(qd_cmd, dtype=np.float64)
        self.world.command_positions(self.q_cmd, self.qd_cmd)
        if self.controller.at_goal(q_meas, qd_meas, X_goal, twist):
            self.tracker = CartesianTracker(self.robot, q_meas, self.settings.tracking)
            self.pending = None
            self._set_stage("approach", t)

    def _abort(self, t: float, reason: str) -> None:
        _LOG.debug("abort at t=%.3f (%s): back to PREGRASP", t, reason)
        self.aborts += 1
        self.world.gripper_open()
        self.plan = None
        self.replan_flag = True
        self.last_plan_request = -math.inf
        self._start_vertical_move(t, self.settings.retreat_height_m, self.settings.retreat_time_s)
        if self.config.evade_obstacles and self.has_boxes:  # straight up, unless that is in the way
            window_end = self.move.t_end_s + self.settings.rest_horizon_s
            seed, pose = self.tracker.q_cmd, self.lift_start_pose
            min_z = float(pose[2, 3])
            self.move = self._clear_move(t, self.move, window_end, seed, pose, min_z) or self.move
        self._set_stage("retreat", t)

    def _advance_stage(self, t: float) -> None:
        s = self.settings
        elapsed = t - self.stage_start
        if self.stage == "approach" and elapsed >= s.approach_time_s:
            self.world.gripper_close()
            self._set_stage("close", t)
        elif self.stage == "close" and elapsed >= s.close_time_s:
            self.close_end_s = t
            self._start_vertical_move(t, s.lift_height_m, s.lift_time_s)
            self._set_stage("lift", t)
        elif self.stage == "lift" and elapsed >= s.lift_time_s:
            self._set_stage("hold", t)
        elif self.stage == "retreat" and t >= self.move.t_end_s - 1e-9:
            self.q_cmd = self.tracker.q_cmd.copy()
            self._set_stage("wait", t)

    # -- main loop ----------------------------------------------------------------------------------
    def run(self) -> EpisodeResult:
        s, world = self.settings, self.world
        while True:
            t = world.time
            detail = self._collision()
            if detail is not None:
                return self._result("collision", t, detail)
            if self.stage in ("lift", "hold"):
                height = world.target_height_above_belt()
                if height >= s.success_height_m:
                    self.reached_height = True
                    if self.height_since is None:
                        self.height_since = t
                    if t - self.height_since >= s.success_hold_s - 1e-9:
                        return self._result(None, t, f"held {height:.3f} m above the belt")
                elif self.height_since is not None:
                    return self._result("dropped", t, f"fell to {height:.3f} m during the hold")
                # HOLD lasts success_hold_s, or until the success window that began ends (an
                # evasion can delay reaching the height)
                if (
                    self.stage == "hold"
                    and self.height_since is None
                    and t - self.stage_start >= s.success_hold_s
                ):
                    return self._result("missed", t, f"target at {height:.3f} m after the lift")
            else:
                tilt = world.target_tilt()
                position = world.target_pose()[:3, 3]
                if tilt > s.knocked_over_tilt_rad or position[2] < -0.05:
                    return self._result("knocked_over", t, f"target tilted {tilt:.2f} rad")
                if self.stage in ("wait", "pregrasp"):
                    out = self.spec.path == "linear" and abs(position[0]) > BELT_END_X_M
                    if out or t >= self.time_limit:
                        cause = self._never_planned_cause()
                        return self._result(cause, t, "target left the belt" if out else "time limit")
                    if self.aborts > s.max_aborts:
                        return self._result("missed", t, f"{self.aborts} tracking aborts")
            if t >= self.time_limit + 5.0:  # a Cartesian stage that never ends (safety net)
                return self._result("timeout", t, "time limit during a Cartesian stage")
            if self.first_target_contact is None and world.target_robot_contact():
                self.first_target_contact = (self.stage, t)
            self._perceive(t)
            if self.pending is not None and t >= self.pending[0] - 1e-9:
                self._deliver(t)
            if self._needs_plan(t):
                self._request_plan(t)
                if self.pending is not None and t >= self.pending[0] - 1e-9:
                    self._deliver(t)
            self._control(t)
            self._advance_stage(t)
            self.stage_times[self.stage] += self.h
            world.step(self.h)
            if self.trace is not None:
                self.trace.record(self, world.time)
