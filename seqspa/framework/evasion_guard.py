"""The loop's evasion guard: in LIFT, HOLD and RETREAT, and in WAIT (at rest, or braking to rest after
an emergency stop), a moving obstacle predicted to hit the arm makes the TCP move to the nearest clear
place (:mod:`evasion` gives the candidate places); an abort's retreat goes straight up unless that is
in the way. An evasion begun while the arm brakes starts at the TCP's velocity then.
"""

from __future__ import annotations

import logging
import math

import numpy as np
from numpy.typing import NDArray

from seqspa.arrays import joint_vector, pose_matrix
from seqspa.control.linear_move import LinearMove
from seqspa.control.tracking import CartesianTracker
from seqspa.framework.checks import MOVING_BOXES, Configs, box_obstacles, boxes_hit, first_hit
from seqspa.framework.context import LoopContext, set_stage
from seqspa.framework.evasion import EVASION_DOWN_M, evasion_duration_s, evasive_positions
from seqspa.framework.stage import HOLDING, MOVING, Stage
from seqspa.framework.state import LoopState

_LOG = logging.getLogger("seqspa")

__all__ = ["GUARDED", "braking_configs", "clear_move", "guard_cartesian_hold", "move_configs"]


GUARDED = MOVING | {Stage.WAIT}
"""The stages in which the guard watches the arm: the TCP follows a straight move (LIFT, HOLD,
RETREAT), or the arm rests or brakes to rest (WAIT)."""


def braking_configs(ctx: LoopContext, st: LoopState, t: float, t_to: float) -> Configs:
    """(time s, joints (6,) rad) of WAIT's arm from t to t_to (s), every ``post_check_step_s``: along
    the emergency stop under way, then at rest (or at rest throughout)."""
    times = np.arange(t, t_to + 1e-9, ctx.settings.post_check_step_s)
    if st.command.brake is None:
        return [(float(tc), st.command.q) for tc in times]
    return [(float(tc), st.command.braking_state(float(tc), ctx.acceleration_limit)[0]) for tc in times]


MAX_IK_STEP_RAD = 0.5
"""A joint moving more than this between two samples of a move (0.05 s apart) is an IK branch jump
(near a singularity the nearest branch can vanish): the tracker, which follows the move from the
arm's joints, would not go there."""


def move_configs(
    ctx: LoopContext, move: LinearMove, t_from: float, t_to: float, seed, pose, hold: bool = False
):
    """Predicted (time s, joints (6,) rad) of the TCP following move from t_from to t_to (s), every
    ``post_check_step_s``, at the orientation of pose (4, 4), through IK seeded along the way from
    seed (6,), the arm's joints now (the first sample is seed itself where IK finds no nearby
    solution: at the stretched arm's singularity); None if a later pose is out of reach or the path
    jumps to another IK branch (``hold``: the arm is taken to stay at the last reachable
    configuration instead, as the tracker does at the edge of the workspace)."""
    out: list[tuple[float, NDArray[np.float64]]] = []
    q, X = joint_vector(seed, "seed"), pose_matrix(pose).copy()  # (checked once: IK unchecked below)
    times = np.arange(t_from, t_to + 1e-9, ctx.settings.post_check_step_s)
    positions = move.positions(times)
    for i, tc in enumerate(times):
        X[:3, 3] = positions[i]
        q_next = ctx.robot.ik_nearest_checked_inputs(X, q)
        if q_next is None or np.max(np.abs(q_next - q)) > MAX_IK_STEP_RAD:
            if i == 0:
                q_next = q  # (the seed)
            elif hold:
                return out + [(float(rest), q) for rest in times[i:]]
            else:
                return None
        q = q_next
        out.append((float(tc), q))
    return out


def clear_move(
    ctx: LoopContext,
    st: LoopState,
    t: float,
    nominal: LinearMove,
    window_end: float,
    seed: NDArray[np.float64],
    pose,
    min_z: float,
    nominal_configs: Configs | None = None,
    velocity: NDArray[np.float64] | None = None,
) -> LinearMove | None:
    """``nominal`` if its rest, held until window_end (s), stays clear of the moving obstacles'
    predictions; else the nearest evasive move (:func:`evasive_positions` around its goal, none
    below min_z, m) clear of every box by ``evasion_margin_m`` and of the arm itself; with none,
    the one hit last, later than nominal (:func:`_hit_times`: the predicted contact first, then the
    check margin); None if no move is better. IK from the joints seed
    (6,), rad, at the orientation of pose (4, 4). ``nominal_configs``: the arm's predicted path if
    it is not the nominal move's (a stop under way); ``velocity``: the TCP's (3,) m/s, where the
    evasive moves start (default at rest)."""
    moving = box_obstacles(ctx, t, kinds=MOVING_BOXES)
    # a nominal move that leaves the workspace (a lift from the stretched arm) is still checked: the
    # arm stays where it can no longer follow it
    configs = nominal_configs
    if configs is None:
        configs = move_configs(ctx, nominal, t, max(window_end, nominal.t_end_s), seed, pose, hold=True)
    # (the margin an evasive move keeps: a box predicted nearer than that after a speed step is
    # often already on its way in)
    if not moving or (
        configs is not None and not boxes_hit(ctx, configs, moving, ctx.config.evasion_margin_m)
    ):
        return nominal
    every = box_obstacles(ctx, t)
    best, best_hit = None, (-math.inf, -math.inf) if configs is None else _hit_times(ctx, configs, every)
    p_now = nominal.position(t)
    spec, along = ctx.spec, None
    if spec.path == "linear" and not spec.belt_canonical:  # along a user's belt, level
        yaw = spec.belt.yaw_rad
        along = np.array([math.cos(yaw), math.sin(yaw), 0.0])
    for goal in evasive_positions(nominal.p1, along):
        if goal[2] < min_z - 1e-9:
            continue
        duration = evasion_duration_s(float(np.linalg.norm(goal - p_now)))
        move = LinearMove.between(t, p_now, goal, duration, velocity)
        configs = move_configs(ctx, move, t, max(window_end, move.t_end_s), seed, pose)
        if configs is None:
            continue  # out of reach
        # (the boxes first: one C++ call; the arm's own clearance, a call per sample, only for a move
        # that would be taken)
        clear = not boxes_hit(ctx, configs, every, ctx.config.evasion_margin_m)
        hit = best_hit if clear else _hit_times(ctx, configs, every)
        if not clear and not hit > best_hit:
            continue
        if not all(ctx.robot.self_clear(q) for _, q in configs):
            continue  # the arm would fold into itself on the way
        if clear:
            _LOG.debug("t=%.3f: %s evades to %s", t, st.stage, np.round(goal, 3))
            st.tally.evasions += 1
            return move
        best, best_hit = move, hit
    if best is not None:
        _LOG.debug(
            "t=%.3f: %s evades to %s, hit later (%.3f s)", t, st.stage, np.round(best.p1, 3), best_hit[0]
        )
        st.tally.evasions += 1
    return best


def _hit_times(ctx: LoopContext, configs: Configs, obstacles) -> tuple[float, float]:
    """When configs first touch an obstacle's prediction (s: margin 0), and first come within the
    check margin (s): the order in which moves that are all hit are ranked (later contact first)."""
    return first_hit(ctx, configs, obstacles, 0.0), first_hit(ctx, configs, obstacles)


def guard_cartesian_hold(ctx: LoopContext, st: LoopState, t: float, success_since: float | None) -> None:
    """LIFT / HOLD / RETREAT, and WAIT: when a moving obstacle's prediction hits the rest of the
    TCP's move (LIFT / HOLD: until the success window that began at success_since (s, None: not yet)
    ends; else for the next ``rest_horizon_s``; WAIT: the stop under way, then the rest), move to the
    nearest clear place instead (WAIT: as a new RETREAT, from the braking arm's TCP velocity)."""
    s, cart = ctx.settings, st.cartesian
    nominal_configs, velocity = None, None
    if st.stage is Stage.WAIT:  # at rest: a move that stays where it is (after the stop, if braking)
        seed, window_end = st.command.q, t + s.rest_horizon_s
        if st.command.brake is not None:
            seed, qd, _ = st.command.braking_state(t, ctx.acceleration_limit)
            velocity = (ctx.robot.jacobian(seed) @ qd)[:3]
        pose = ctx.robot.fk(seed)
        nominal = LinearMove.between(t, pose[:3, 3], pose[:3, 3], s.post_check_step_s)
        nominal_configs = braking_configs(ctx, st, t, window_end)
    else:
        nominal, seed, pose = cart.move, cart.tracker.q_cmd, cart.start_pose
        if st.stage in HOLDING:
            since = success_since if success_since is not None else cart.move.t_end_s
            window_end = max(since, t) + s.success_hold_s
        else:
            window_end = max(t, cart.move.t_end_s) + s.rest_horizon_s
    # never lower than now, and a held object never below 5 cm under its nominal lift
    min_z = float(nominal.position(t)[2])
    if st.stage in HOLDING:
        assert cart.start_pose is not None
        min_z = min(min_z, float(cart.start_pose[2, 3]) + s.lift_height_m - EVASION_DOWN_M)
    move = clear_move(ctx, st, t, nominal, window_end, seed, pose, min_z, nominal_configs, velocity)
    if move is None or move is nominal:
        return
    cart.move = move
    if st.stage is Stage.WAIT:
        cart.tracker = CartesianTracker(ctx.robot, seed, s.tracking)
        cart.start_pose = pose
        st.command.brake = None
        st.replanning.pending = None  # planned from a start the box is about to reach
        st.replanning.replan_flag = True
        set_stage(ctx, st, Stage.RETREAT, t)
