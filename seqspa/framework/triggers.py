"""When the loop plans (METHOD.md 10.1, 10.2).

With prediction, a plan is replaced only on a trigger, checked at every perception tick in PREGRASP:
the target's prediction error against the motion the plan used exceeds the threshold on
``prediction_error_ticks`` ticks in a row; the target's refitted prediction hits the rest of the
trajectory on as many ticks in a row; or a moving obstacle's refitted prediction hits the rest of the
plan. At least ``min_replan_interval_s`` lies between two trigger replans. Without prediction the
planner runs as a controller at the method's fixed ``control_rate_hz``.
"""

from __future__ import annotations

from seqspa.framework.checks import plan_in_collision, rest_of_trajectory, trajectory_hits_target
from seqspa.framework.context import LoopContext
from seqspa.framework.stage import PLANNING, Stage
from seqspa.framework.staleness import stale_bodies
from seqspa.framework.state import LoopState

__all__ = ["needs_plan", "update_replan_triggers"]


def update_replan_triggers(ctx: LoopContext, st: LoopState, t: float, target_updates: list) -> None:
    """Fold this tick's target observations ((stamp s, position (3,) m) pairs) into the triggers of
    the plan being followed; sets ``replan_flag`` (and ``collision_predicted``) when one fires."""
    config, r, plan = ctx.config, st.replanning, st.plan
    if st.stage is not Stage.PREGRASP or plan is None or not config.use_prediction:
        return
    for stamp, position in target_updates:
        error = plan.target_motion.prediction_error(stamp, position)
        r.error_ticks = r.error_ticks + 1 if error > config.prediction_error_threshold_m else 0
        if r.error_ticks >= config.prediction_error_ticks:
            r.replan_flag = True
    if r.replan_flag or plan.trajectory is None:
        return
    rest = rest_of_trajectory(ctx, st, t)  # sampled once for both checks below
    if config.replan_on_target_hit:  # the target's prediction hits it, 2 ticks in a row
        hit = trajectory_hits_target(ctx, t, rest)
        r.target_hit_ticks = r.target_hit_ticks + 1 if hit else 0
        if r.target_hit_ticks >= config.prediction_error_ticks:
            r.replan_flag = True
            r.collision_predicted = True
    if not r.replan_flag and plan_in_collision(ctx, st, t, rest):
        r.replan_flag = True
        r.collision_predicted = True


def needs_plan(ctx: LoopContext, st: LoopState, t: float) -> bool:
    """Whether to ask for a plan at t (s): none pending, in WAIT or PREGRASP, the target seen (and
    predicted), and a trigger fired or no plan yet (controller mode: the next cycle is due)."""
    config, r = ctx.config, st.replanning
    if r.pending is not None or st.stage not in PLANNING:
        return False
    if not ctx.perception.target_ready() or stale_bodies(ctx, t):
        return False  # nothing to plan on yet, or information missing (seqspa.framework.staleness)
    if config.control_rate_hz is not None:
        # a fixed schedule, so the mean rate holds although requests fall on whole control periods
        if t < r.next_due_s - 1e-9:
            return False
        period = 1.0 / config.control_rate_hz
        r.next_due_s = max(r.next_due_s + period, t - period + 1e-9)
        return True
    if t - r.last_request_s < config.min_replan_interval_s:
        return False
    return st.plan is None or r.replan_flag
