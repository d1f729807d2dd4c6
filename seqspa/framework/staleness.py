"""Missing information: the loop does not move on observations that have stopped coming.

The newest observation of the target or of a moving obstacle (belt and external boxes; static boxes
do not move) older than ``EpisodeSettings.stale_observation_s`` is *stale* (normally an observation is
at most the camera latency plus one frame interval old, 0.1 s). While any is stale the loop asks the
planner for nothing (:func:`seqspa.framework.triggers.needs_plan`). A trajectory being followed in
PREGRASP is braked to rest at the joints' acceleration limits (an emergency stop; WAIT, with a
replan asked for once the observations return) when a moving *obstacle* is stale: the loop can no
longer tell whether the rest of the plan stays clear. A stale target alone does not stop it: the
plan's collision checks still run on fresh obstacle predictions, and the arm goes on to meet the
target's prediction, as the Cartesian stages after PREGRASP do (a stop there would leave the arm in
the target's path, where the belt drives the object into it), unless those checks predict a
collision: the replan that would avoid it cannot be asked for (also while the target's predictor
restarts after a gap in its observations), so the arm brakes.
"""

from __future__ import annotations

from seqspa.framework.context import LoopContext, set_stage
from seqspa.framework.stage import Stage
from seqspa.framework.state import LoopState

__all__ = ["MOVING_KINDS", "guard_stale", "stale_bodies"]

MOVING_KINDS = ("target", "belt", "external")


def stale_bodies(ctx: LoopContext, t: float) -> list[str]:
    """Names of the seen target and moving obstacles whose newest observation is stale at t (s)."""
    limit = ctx.settings.stale_observation_s
    return [
        name
        for name, obs in ctx.perception.latest.items()
        if obs.kind in MOVING_KINDS and t - obs.stamp_s > limit
    ]


def guard_stale(ctx: LoopContext, st: LoopState, t: float) -> bool:
    """Brake a trajectory being followed in PREGRASP when a moving obstacle's observation is stale at
    t (s), or the target's while the plan is predicted to collide; True if it did."""
    if st.stage is not Stage.PREGRASP or st.plan is None or st.plan.trajectory is None:
        return False
    stale = stale_bodies(ctx, t)
    if not any(ctx.perception.latest[name].kind != "target" for name in stale):
        # the target alone (stale, or its predictor restarting after a gap): go on to meet its
        # prediction unless the plan is predicted to collide, which no replan can now avoid
        cannot_plan = bool(stale) or not ctx.perception.target_ready()
        if not (cannot_plan and st.replanning.collision_predicted):
            return False
    q, qd, _ = st.plan.trajectory.sample(t)
    st.command.brake = (t, q, qd)
    st.plan = None
    st.tally.emergency_stops += 1
    st.tally.stale_stops += 1
    st.replanning.replan_flag = True
    set_stage(ctx, st, Stage.WAIT, t)
    return True
