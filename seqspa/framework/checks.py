"""The loop's predicted-collision checks: the rest of the plan against the obstacles' and the
target's refitted predictions, and the Cartesian stages after a trajectory (:mod:`grasp_stages`).

Every check runs the seqspa planner's collision model (link OBBs grown by a margin) on predicted
joint configurations; nothing here reads the simulator.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from seqspa.framework.context import LoopContext
from seqspa.framework.grasp_stages import first_hit as _first_hit
from seqspa.framework.grasp_stages import grasp_stage_hit
from seqspa.framework.stage import TRACKING, Stage
from seqspa.framework.state import LoopState, Plan

__all__ = [
    "ALL_BOXES",
    "MOVING_BOXES",
    "box_obstacles",
    "boxes_hit",
    "first_hit",
    "grasp_stages_hit",
    "plan_in_collision",
    "rest_of_trajectory",
    "trajectory_hits_target",
]

Configs = list[tuple[float, NDArray[np.float64]]]

ALL_BOXES = ("static", "belt", "external")
MOVING_BOXES = ("belt", "external")


def box_obstacles(ctx: LoopContext, t: float, kinds: tuple[str, ...] = ALL_BOXES) -> list:
    """The observed obstacle boxes of these kinds as planner obstacles along their predictions."""
    from seqspa.planning.obstacles import Obstacle

    return [Obstacle(half, rot, motion) for _, _, half, rot, motion in ctx.perception.obstacles(t, kinds)]


def first_hit(ctx: LoopContext, configs: Configs, obstacles, margin_m: float | None = None) -> float:
    """Time (s) of the first (t, q) of configs that overlaps an obstacle at t (link OBBs grown by
    margin_m, m; default the method's ``collision_check_margin_m``); inf if none does."""
    margin = ctx.config.collision_check_margin_m if margin_m is None else margin_m
    return _first_hit(ctx.planner, configs, obstacles, margin)


def boxes_hit(ctx: LoopContext, configs: Configs, obstacles, margin_m: float | None = None) -> bool:
    """Whether any (t, q) of configs overlaps an obstacle at t (margin as in :func:`first_hit`)."""
    return first_hit(ctx, configs, obstacles, margin_m) < math.inf


def grasp_stages_hit(
    ctx: LoopContext,
    plan: Plan,
    t_end: float,
    q_end: NDArray[np.float64],
    obstacles,
    t_from: float | None = None,
) -> bool:
    """Whether APPROACH, CLOSE and LIFT after a trajectory that ends at t_end (s) in q_end (6,) rad,
    predicted on the target's current prediction (from t_from on), hit an obstacle
    (:func:`~seqspa.framework.grasp_stages.grasp_stage_hit`)."""
    hit = grasp_stage_hit(
        ctx.planner,
        ctx.perception.target_poses,
        plan,
        t_end,
        q_end,
        obstacles,
        ctx.config.collision_check_margin_m,
        ctx.timing,
        t_from,
    )
    return hit < math.inf


def rest_of_trajectory(ctx: LoopContext, st: LoopState, t: float) -> Configs:
    """(time s, joints (6,) rad) of the current trajectory from t to its end, every
    ``collision_check_step_s``."""
    assert st.plan is not None
    traj = st.plan.trajectory
    times = np.arange(t, traj.t_end + 1e-9, ctx.config.collision_check_step_s)
    return list(zip(times.tolist(), traj.sample(times)[0], strict=True))


def plan_in_collision(ctx: LoopContext, st: LoopState, t: float, rest: Configs | None = None) -> bool:
    """Whether a moving obstacle's refitted prediction hits the rest of the plan: the trajectory
    (PREGRASP; ``rest``: its :func:`rest_of_trajectory` if already sampled) and the predicted
    APPROACH, CLOSE and LIFT after it (or their rest, later)."""
    if st.plan is None or st.plan.trajectory is None:
        return False
    obstacles = box_obstacles(ctx, t, kinds=MOVING_BOXES)
    if not obstacles:
        return False
    traj = st.plan.trajectory
    if st.stage is Stage.PREGRASP:
        if boxes_hit(ctx, rest_of_trajectory(ctx, st, t) if rest is None else rest, obstacles):
            return True
        q_end = traj.sample(traj.t_end)[0]
        return grasp_stages_hit(ctx, st.plan, traj.t_end, q_end, obstacles)
    if st.stage in TRACKING:  # the Cartesian stages: their rest, from here
        approach = ctx.settings.approach_time_s if st.stage is Stage.CLOSE else 0.0
        q_now = st.cartesian.tracker.q_cmd
        return grasp_stages_hit(ctx, st.plan, st.stage_start - approach, q_now, obstacles, t_from=t)
    return False


def trajectory_hits_target(ctx: LoopContext, t: float, rest: Configs) -> bool:
    """Whether the rest of the trajectory (``rest``, :func:`rest_of_trajectory` at t) overlaps the
    target's box on its prediction refitted at t (s). A target that drifts less than the
    prediction-error threshold can still move into the arm's path: the plan kept the gripper only
    5 mm off the box it predicted."""
    from seqspa.planning.obstacles import Obstacle

    perception = ctx.perception
    target = Obstacle(
        perception.latest["target"].half_extents,
        perception.target_pose(t)[:3, :3] @ ctx.target_box_rotation,
        perception.motion("target", t),
    )
    return boxes_hit(ctx, rest, [target], ctx.config.target_check_margin_m)
