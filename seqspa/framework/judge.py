"""The outcome judge: success or the failure cause, from the simulator's true state (harness only).

It reads the world's own contact report and the target's true pose; nothing it reads feeds the plans
(the start of the success window aside, which bounds how long an evasion in LIFT / HOLD must stay
clear). The verdicts, checked at the start of every control period:

- **collision**: any contact of a robot link with an obstacle (static, belt box, external box), or of
  an *arm* link (base to wrist 3) with the belt surface or the floor. Contacts of the gripper (palm,
  fingers) with the belt surface are *not* collisions: the fingers of a low grasp brush the belt.
- **self_collision**: any contact between two robot links (the simulator collides only the pairs of
  :func:`seqspa.self_collision.checked_link_pairs`).
- **success**: the target's lowest point >= ``success_height_m`` above the belt for ``success_hold_s``.
- **dropped**: it reached that height but fell below it within the hold; **missed**: HOLD lasted
  ``success_hold_s`` without it reaching the height, or more than ``max_aborts`` aborts.
- **knocked_over**: the target tilts more than ``knocked_over_tilt_rad`` (from the belt's normal), or
  falls off the belt, before it is lifted.
- **timeout**: the time limit, or the target passing the linear belt's end (in the belt's frame:
  :attr:`~seqspa.sim.conditions.EpisodeSpec.belt`) while a plan existed;
  **no_ik** / **no_plan** instead when the loop never got a feasible trajectory.
"""

from __future__ import annotations

from typing import Protocol

import numpy as np
from numpy.typing import NDArray

from seqspa.framework.context import LoopContext
from seqspa.framework.result import EpisodeResult
from seqspa.framework.stage import HOLDING, PLANNING, Stage
from seqspa.framework.state import LoopState

__all__ = ["GRIPPER_LINKS", "GroundTruth", "OutcomeJudge", "episode_result"]

GRIPPER_LINKS = frozenset({"gripper_palm", "gripper_left_finger", "gripper_right_finger", "gripper_tcp"})
OBSTACLE_KINDS = ("static", "belt", "external")
SAFETY_NET_S = 5.0  # a Cartesian stage still running this long after the time limit ends the episode, s


class GroundTruth(Protocol):
    """The simulator's true state, as the judge reads it (:class:`seqspa.sim.world.World`)."""

    @property
    def contact_log(self) -> list:
        """Every robot contact so far, oldest first (:class:`seqspa.sim.world.Contact`)."""
        ...

    def target_height_above_belt(self) -> float: ...

    def target_tilt(self) -> float: ...

    def target_pose(self) -> NDArray[np.float64]: ...

    def target_robot_contact(self) -> bool: ...

    def min_clearance(self, max_distance_m: float = 0.3) -> float: ...


class OutcomeJudge:
    """Watches one episode's true state (see the module docstring).

    Attributes:
        success_since: when the target first stood high enough in the current success window, s
            (None: not yet).
    """

    def __init__(self, truth: GroundTruth) -> None:
        self.truth = truth
        self.success_since: float | None = None
        self._contacts_seen = 0

    def verdict(self, ctx: LoopContext, st: LoopState, t: float) -> EpisodeResult | None:
        """The episode's result if it ends at t (s), else None."""
        s, truth = ctx.settings, self.truth
        collision = self._collision()
        if collision is not None:
            cause, detail = collision
            return episode_result(ctx, st, cause, t, detail)
        if st.stage in HOLDING:
            height = truth.target_height_above_belt()
            if height >= s.success_height_m:
                if self.success_since is None:
                    self.success_since = t
                if t - self.success_since >= s.success_hold_s - 1e-9:
                    return episode_result(ctx, st, None, t, f"held {height:.3f} m above the belt")
            elif self.success_since is not None:
                return episode_result(ctx, st, "dropped", t, f"fell to {height:.3f} m during the hold")
            # HOLD lasts success_hold_s, or until the success window that began ends (an evasion can
            # delay reaching the height)
            if (
                st.stage is Stage.HOLD
                and self.success_since is None
                and t - st.stage_start >= s.success_hold_s
            ):
                return episode_result(ctx, st, "missed", t, f"target at {height:.3f} m after the lift")
        else:
            tilt = truth.target_tilt()
            position = truth.target_pose()[:3, 3]
            if ctx.spec.path == "linear" and not ctx.spec.belt_canonical:  # in the belt's frame
                position = ctx.spec.belt.to_belt(position)
            if tilt > s.knocked_over_tilt_rad or position[2] < -0.05:
                return episode_result(ctx, st, "knocked_over", t, f"target tilted {tilt:.2f} rad")
            if st.stage in PLANNING:
                out = ctx.spec.path == "linear" and abs(position[0]) > ctx.spec.belt_end_x_m
                if out or t >= ctx.time_limit:
                    cause = _never_planned_cause(st)
                    return episode_result(ctx, st, cause, t, "target left the belt" if out else "time limit")
                if st.tally.aborts > s.max_aborts:
                    return episode_result(ctx, st, "missed", t, f"{st.tally.aborts} tracking aborts")
        if t >= ctx.time_limit + SAFETY_NET_S:  # a Cartesian stage that never ends
            return episode_result(ctx, st, "timeout", t, "time limit during a Cartesian stage")
        return None

    def note_target_contact(self, st: LoopState, t: float) -> None:
        """Remember the stage and time (s) of the robot's first touch of the target."""
        if st.tally.first_target_contact is None and self.truth.target_robot_contact():
            st.tally.first_target_contact = (st.stage.value, t)

    def note_clearance(self, st: LoopState) -> None:
        """Fold the robot's current distance to the obstacle boxes into ``min_clearance``."""
        st.tally.min_clearance = min(st.tally.min_clearance, self.truth.min_clearance())

    def _collision(self) -> tuple[str, str] | None:
        """(cause, detail) of the first new contact that ends the episode, or None."""
        log = self.truth.contact_log
        for contact in log[self._contacts_seen :]:
            at = f"at t={contact.time_s:.3f}"
            if contact.kind == "self":
                return "self_collision", f"{contact.robot_link} touched {contact.obstacle} {at}"
            if contact.kind in OBSTACLE_KINDS:
                return "collision", f"{contact.robot_link} touched {contact.obstacle} {at}"
            if contact.robot_link not in GRIPPER_LINKS:
                return "collision", f"{contact.robot_link} touched the {contact.obstacle} {at}"
        self._contacts_seen = len(log)
        return None


def _never_planned_cause(st: LoopState) -> str:
    """timeout once a trajectory was delivered; else no_plan if the planner ever failed, else no_ik."""
    tally = st.tally
    if tally.first_motion_s is not None:
        return "timeout"
    if tally.failures["no_plan"]:
        return "no_plan"
    return "no_ik" if tally.failures["no_ik"] else "timeout"


def episode_result(
    ctx: LoopContext, st: LoopState, failure: str | None, t: float, detail: str
) -> EpisodeResult:
    """The record of the episode ending at t (s) with ``failure`` (None: success)."""
    tally = st.tally
    grasp_time = None
    if failure is None and tally.first_motion_s is not None and tally.close_end_s is not None:
        grasp_time = tally.close_end_s - tally.first_motion_s
    return EpisodeResult(
        condition=ctx.spec.condition,
        object_name=ctx.spec.object_name,
        seed=ctx.seed,
        method=ctx.config.name,
        success=failure is None,
        failure=failure,
        grasp_time_s=grasp_time,
        end_time_s=t,
        n_plans=len(tally.planning_times),
        n_requests=tally.n_requests,
        n_feasible_plans=tally.n_feasible,
        planning_times_s=tuple(tally.planning_times),
        charged_times_s=tuple(tally.charged_times),
        chosen_pregrasp=None if st.plan is None else st.plan.pregrasp_index,
        min_clearance_m=tally.min_clearance,
        stage_times_s=dict(tally.stage_times),
        aborts=tally.aborts,
        first_target_contact=tally.first_target_contact,
        detail=detail,
        obstacle_aborts=tally.obstacle_aborts,
        emergency_stops=tally.emergency_stops,
        rejected_after_trajectory=tally.rejected_after_trajectory,
        request_times_s=tuple(tally.request_times),
        evasions=tally.evasions,
        faults=_fault_counts(ctx, st),
    )


def _fault_counts(ctx: LoopContext, st: LoopState) -> dict[str, int]:
    """The injected faults' counts and the stops they caused (empty in an episode without faults)."""
    if not ctx.settings.faults.active:
        return {}
    from seqspa.framework.faults import injected_counts

    return {**injected_counts(ctx.observations, ctx.trajectory_planner), "stale_stops": st.tally.stale_stops}
