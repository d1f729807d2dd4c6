"""A planning request of the loop, from the information at time t to the plan's delivery.

A plan asked for at t starts from the commanded state at the predicted delivery time (the previous
trajectory sampled there), so q, qd and qdd stay continuous. Pregrasps are filtered and ranked on the
target's predicted pose, then planned (all in one call, or one per call in rank order); the fastest
feasible candidate whose APPROACH, CLOSE and LIFT stay clear is taken. The plan is *delivered* after
the charged planning time (measured wall time, or a fixed nominal time in deterministic mode),
rounded up to whole control periods; until then the arm keeps executing its previous command.
"""

from __future__ import annotations

import dataclasses
import logging
import math
import time

import numpy as np
from numpy.typing import NDArray

from seqspa.framework.belt_model import linear_belt_box, posed_belt_box, ring_belt_boxes, table_box
from seqspa.framework.checks import box_obstacles
from seqspa.framework.context import LoopContext, set_stage
from seqspa.framework.grasp_stages import first_clear_candidate
from seqspa.framework.perception import planning_motion, predicted_pose
from seqspa.framework.requests import ObservedBox, PlanningRequest, call_groups, method_calls
from seqspa.framework.stage import PLANNING, Stage
from seqspa.framework.state import LoopState, Plan, plan_for
from seqspa.planning.obstacles import Obstacle
from seqspa.planning.stage_check import GraspStageCheck

__all__ = [
    "RING_LOOKAHEAD_S",
    "charge",
    "commanded_state",
    "deliver",
    "grasp_stage_check",
    "planning_obstacles",
    "request_plan",
]

_LOG = logging.getLogger("seqspa")

# the turntable ring is modelled near the target's predicted place this far ahead, s
RING_LOOKAHEAD_S = (0.0, 1.5, 3.0)


def linear_belt_slab(ctx: LoopContext) -> Obstacle:
    """A linear condition's belt as a planner obstacle: the default one, or a user's posed one."""
    s, spec = ctx.settings, ctx.spec
    if spec.belt_canonical:
        return linear_belt_box(spec.belt_radius_m, s.belt_clearance_m, spec.belt_width_m, spec.belt_end_x_m)
    return posed_belt_box(spec.belt, s.belt_clearance_m, spec.belt_width_m, spec.belt_end_x_m)


def planning_obstacles(ctx: LoopContext, t: float, q0: NDArray[np.float64]) -> list:
    """What the planner avoids from t (s) on, the arm starting at q0 (rad): the conveyor (for the
    ring, the chord boxes near the arm and the target's predicted path), the target and the
    observed boxes along their predictions (the wander condition: its table)."""
    s, spec, perception = ctx.settings, ctx.spec, ctx.perception
    if spec.path == "linear":
        obstacles = [linear_belt_slab(ctx)]
    elif spec.wander is not None:
        centre_xy, half_xy = spec.wander.table()
        obstacles = [table_box(centre_xy, half_xy, s.belt_clearance_m)]
    else:
        motion = perception.motion("target", t)
        points = [motion.position(t + dt) for dt in RING_LOOKAHEAD_S]
        points += [ctx.robot.frame_pose(q0, frame)[:3, 3] for frame in ("forearm_link", "tool0")]
        azimuths = [math.atan2(p[1], p[0]) for p in points]
        obstacles = ring_belt_boxes(spec.belt_radius_m, azimuths, s.belt_clearance_m, spec.belt_width_m)
    target = perception.latest["target"]
    obstacles.append(
        Obstacle(
            target.half_extents,
            perception.target_pose(t)[:3, :3] @ ctx.target_box_rotation,
            perception.motion("target", t),
            clearance_m=s.target_clearance_m,
            gripper_clearance_m=s.target_gripper_clearance_m or 0.0,
            ignore_gripper=s.target_gripper_clearance_m is None,
        )
    )
    for _, _, half, rotation, motion in perception.obstacles(t):
        obstacles.append(Obstacle(half, rotation, motion, clearance_m=s.obstacle_clearance_m))
    return obstacles


def commanded_state(ctx: LoopContext, st: LoopState, t: float):
    """(q, qd, qdd) (6,) each that the arm is commanded to have at time t (s)."""
    if st.stage is Stage.PREGRASP and st.plan is not None:
        if st.plan.trajectory is None:  # reactive: the last command
            return st.command.q.copy(), st.command.qd.copy(), np.zeros(6)
        return st.plan.trajectory.sample(t)
    if st.command.brake is not None:
        return st.command.braking_state(t, ctx.acceleration_limit)
    return st.command.q.copy(), np.zeros(6), np.zeros(6)


def request_plan(ctx: LoopContext, st: LoopState, t: float) -> None:
    """Plan now from the information at t (s); the result is delivered after the charged time."""
    from seqspa.robot import OrientedBoxes

    r, tally, perception = st.replanning, st.tally, ctx.perception
    r.last_request_s = t
    r.pending_for_collision, r.collision_predicted = r.collision_predicted, False
    tally.n_requests += 1
    tally.request_times.append(t)
    r.replan_flag = False
    r.error_ticks = 0
    r.target_hit_ticks = 0
    steps = max(1, math.ceil(r.estimate_s / ctx.h - 1e-9))
    t_start = t + steps * ctx.h
    q0, qd0, qdd0 = commanded_state(ctx, st, t_start)
    config = ctx.config
    # the target as planned to: its predicted pose, turning only with a significant yaw rate
    motion = planning_motion(
        perception.motion("target", t_start),
        config.planning_yaw_min_observations,
        config.planning_yaw_rate_min_radps,
    )
    T_WO = predicted_pose(motion, perception.latest["target"].rotation, t_start)
    boxes = perception.obstacles(t_start)
    if boxes:
        oriented = OrientedBoxes(
            np.array([m.position(t_start) for *_, m in boxes]),
            np.array([b[3] for b in boxes]),
            np.array([b[2] for b in boxes]),
            tuple(b[0] for b in boxes),
        )
    else:
        oriented = None
    spec = ctx.spec
    support = None if spec.path != "linear" or spec.belt_canonical else spec.belt.frame()
    r.call_start = len(tally.planning_times)
    wall0 = time.perf_counter()
    ranked = ctx.pregrasp_filter.filter_and_rank(T_WO, oriented, ctx.robot.fk(q0), q0, ctx.robot, support)
    plan: Plan | None = None
    if len(ranked) == 0:
        tally.last_failure = "no_ik" if "ik" in ranked.rejected.values() else "no_plan"
        tally.failures[tally.last_failure] += 1
        charge(ctx, st, t, wall0, None)
        return
    if ctx.controller is not None:  # a reactive baseline: the goal is the best-ranked pregrasp
        plan = plan_for(ranked.ranked[0], None, motion)
        tally.n_feasible += 1
        charge(ctx, st, t, wall0, plan)
        return
    rotation = T_WO[:3, :3]
    obstacles = planning_obstacles(ctx, t_start, q0)
    poses = [plan_for(c, None, motion).T_OP for c in ranked.ranked]
    latest = arrival_to_keep(ctx, st, t_start)
    meeting_velocity = perception.meeting_velocity()
    if ctx.requests is not None:
        state = (q0, qd0, qdd0)
        ctx.requests.append(
            _request_record(
                ctx, st, t, t_start, state, motion, boxes, obstacles, ranked.ranked, latest, meeting_velocity
            )
        )
    # all pregrasps in one call; controller mode: the best-f one, next cycle again; one grasp:
    # the best-f one, on failure the next in rank order (METHOD 12.3)
    stages = grasp_stage_check(ctx, t_start, ranked.ranked, motion)
    groups = call_groups(method_calls(ctx.config), len(poses))
    for group in groups:
        remaining = list(group)
        while remaining:
            try:
                result = ctx.trajectory_planner.plan(
                    q0,
                    t_start,
                    motion,
                    rotation,
                    np.array([poses[i] for i in remaining]),
                    obstacles,
                    qd0,
                    qdd0,
                    latest_arrival=latest,
                    grasp_stages=stages.subset(remaining),
                    target_velocity=meeting_velocity,
                )
            except Exception as error:  # a call that raised found nothing: the loop goes on without it
                _LOG.warning("planner call at t=%.3f raised %s: %s", t, type(error).__name__, error)
                tally.planner_errors += 1
                break
            plan = _select(ctx, st, result, [ranked.ranked[i] for i in remaining], motion, t_start)
            if plan is not None:
                break
            # the planner skips candidates a valid one beats; if that one was rejected, their turn
            remaining = [remaining[c.pregrasp_index] for c in result.candidates if c.status == "not_planned"]
        if plan is not None:
            break
        if ctx.config.all_pregrasps or group is groups[-1]:
            break
        # one-grasp methods: each further attempt is its own planner call, charged separately
        charge(ctx, st, t, wall0, None, deliver=False)
        wall0 = time.perf_counter()
    if plan is None:
        tally.last_failure = "no_plan"
        tally.failures["no_plan"] += 1
    else:
        tally.n_feasible += 1
    charge(ctx, st, t, wall0, plan)


def grasp_stage_check(ctx: LoopContext, t_start: float, ranked: list, motion) -> GraspStageCheck:
    """What APPROACH, CLOSE and LIFT after each ranked pregrasp's trajectory must keep clear of: every
    observed box along its prediction from t_start (s), and a linear belt (its slab, for the arm links:
    the gripper reaches down to the belt's top by design; a meeting may leave an upper arm lying just
    above it, which the descent of APPROACH would press into it); none: no check. The method's margin."""
    plans = [plan_for(r, None, motion) for r in ranked]
    boxes = box_obstacles(ctx, t_start) if ctx.has_boxes else []
    if ctx.spec.path == "linear":
        boxes.append(dataclasses.replace(linear_belt_slab(ctx), ignore_gripper=True))
    return GraspStageCheck.of(
        np.array([p.T_OG for p in plans]),
        np.array([p.backoff_m for p in plans], dtype=np.float64),
        boxes,
        ctx.timing,
        ctx.config.collision_check_margin_m,
        motion.yaw_rate if motion.has_yaw else 0.0,
    )


def arrival_to_keep(ctx: LoopContext, st: LoopState, t_start: float) -> float | None:
    """The planner's latest_arrival (s) for a trigger replan while a plan is followed: that plan's
    arrival + ``keep_arrival_slack_s``; None for a first plan, once it has arrived, in controller
    mode (a new plan every cycle) or with the slack off."""
    slack = ctx.config.keep_arrival_slack_s
    if slack is None or ctx.config.control_rate_hz is not None or st.stage is not Stage.PREGRASP:
        return None
    if st.plan is None or st.plan.trajectory is None or st.plan.trajectory.t_end <= t_start:
        return None
    return float(st.plan.trajectory.t_end) + slack


def _request_record(
    ctx: LoopContext,
    st: LoopState,
    t: float,
    t_start: float,
    state,
    motion,
    boxes,
    obstacles,
    ranked,
    latest,
    meeting_velocity,
) -> PlanningRequest:
    """The request being made, as the corpus keeps it."""
    plans = [plan_for(r, None, motion) for r in ranked]
    target = ctx.perception.latest["target"]
    spec = ctx.spec
    return PlanningRequest(
        condition=spec.condition,
        object_name=spec.object_name,
        path=spec.path,
        episode_seed=ctx.seed,
        method=ctx.config.name,
        index=st.tally.n_requests - 1,
        stage=st.stage.value,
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
        calls=method_calls(ctx.config),
        planner_settings=dataclasses.asdict(ctx.planner.settings),
        timing=ctx.timing,
        check_margin_m=ctx.config.collision_check_margin_m,
        latest_arrival=latest,
        target_velocity=meeting_velocity,
    )


def _select(ctx: LoopContext, st: LoopState, result, ranked: list, motion, t_start: float) -> Plan | None:
    """The fastest feasible candidate whose APPROACH, CLOSE and LIFT stay clear of every observed
    obstacle box (predicted along their motions; checked here unless the planner did); None if there
    is none."""
    plans = [plan_for(r, None, motion) for r in ranked]
    boxes = box_obstacles(ctx, t_start) if ctx.has_boxes and not result.stages_checked else []
    chosen, rejected = first_clear_candidate(
        result.candidates,
        plans,
        ctx.planner,
        ctx.perception.target_poses,
        boxes,
        ctx.timing,
        ctx.config.collision_check_margin_m,
    )
    st.tally.rejected_after_trajectory += rejected + sum(
        c.status == "stage_collision" for c in result.candidates
    )
    if chosen is None:
        return None
    candidate = result.candidates[chosen]
    plan = plans[candidate.pregrasp_index]
    plan.trajectory = candidate.trajectory
    return plan


def charge(ctx: LoopContext, st: LoopState, t: float, wall0: float, plan: Plan | None, deliver: bool = True):
    """Book a planner call that began at wall-clock wall0 (s); with ``deliver``, the request's plan
    (or None: none found) becomes pending, due after every call's charged time."""
    wall = time.perf_counter() - wall0
    s, r, tally = ctx.settings, st.replanning, st.tally
    charged = s.fixed_planning_time_s if ctx.deterministic else wall
    tally.planning_times.append(wall)
    tally.charged_times.append(charged)
    if not deliver:
        return
    total = sum(tally.charged_times[r.call_start :])  # every planner call of this request
    steps = max(1, math.ceil(total / ctx.h - 1e-9))
    if not ctx.deterministic:
        r.estimate_s = max(s.fixed_planning_time_s, 0.5 * r.estimate_s + 0.5 * wall)
    r.pending = (t + steps * ctx.h, plan)


def due(st: LoopState, t: float) -> bool:
    """Whether a pending plan is due at t (s)."""
    return st.replanning.pending is not None and t >= st.replanning.pending[0] - 1e-9


def deliver(ctx: LoopContext, st: LoopState, t: float) -> None:
    """Take the pending plan at t (s); none found while the plan in hand would collide: stop."""
    r = st.replanning
    assert r.pending is not None, "nothing to deliver"
    _, plan = r.pending
    r.pending = None
    if plan is None:
        if r.pending_for_collision and st.stage is Stage.PREGRASP and st.plan is not None:
            _stop(ctx, st, t)
        return
    st.command.brake = None
    if ctx.controller is not None and st.stage is Stage.WAIT:
        state = ctx.arm.read()
        ctx.controller.reset(state.q, state.qd)
    st.plan = plan
    if st.tally.first_motion_s is None:
        st.tally.first_motion_s = t
    if st.stage in PLANNING:
        set_stage(ctx, st, Stage.PREGRASP, t)


def _stop(ctx: LoopContext, st: LoopState, t: float) -> None:
    """The plan is predicted to collide and no new plan came: brake along the current command and
    wait for the next plan (METHOD 10.1's replanning has nothing better to offer)."""
    assert st.plan is not None
    q, qd, _ = st.plan.trajectory.sample(t)
    st.command.brake = (t, q, qd)
    st.plan = None
    st.tally.emergency_stops += 1
    st.replanning.replan_flag = True
    set_stage(ctx, st, Stage.WAIT, t)
