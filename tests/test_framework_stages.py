"""The loop's pieces on their own, without a simulator: stage units, the replan schedule and the
outcome judge, on a fake arm, no observations and a scripted true state."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from seqspa.control.linear_move import LinearMove
from seqspa.control.tracking import CartesianTracker
from seqspa.framework import EpisodeSettings, JointState, RobotInterface, Stage, get_method
from seqspa.framework.context import make_context
from seqspa.framework.judge import OutcomeJudge
from seqspa.framework.stages import UNITS
from seqspa.framework.state import Command, LoopState
from seqspa.framework.triggers import needs_plan
from seqspa.robot import HOME_Q
from seqspa.sim.conditions import make_episode
from seqspa.sim.observations import Observation
from seqspa.sim.world import Contact

H = 1.0 / 240.0


class FakeArm:
    """A RobotInterface that rests at HOME_Q and keeps what it is sent."""

    control_period_s = H

    def __init__(self) -> None:
        self.t = 0.0
        self.sent: list[tuple] = []

    def read(self) -> JointState:
        return JointState(self.t, HOME_Q.copy(), np.zeros(6))

    def command(self, q, qd=None) -> None:
        self.sent.append(("arm", np.array(q), None if qd is None else np.array(qd)))

    def gripper_open(self) -> None:
        self.sent.append(("gripper", "open"))

    def gripper_close(self) -> None:
        self.sent.append(("gripper", "close"))

    def wait_for_next_cycle(self) -> None:
        self.t += H


class NoObservations:
    def poll(self, t_now: float) -> list:
        return []


class ScriptedTruth:
    """The true state the judge reads, set by the test."""

    def __init__(self) -> None:
        self.contact_log: list[Contact] = []
        self.height, self.tilt = 0.0, 0.0
        self.position = np.array([0.0, 0.5, 0.05])

    def target_height_above_belt(self) -> float:
        return self.height

    def target_tilt(self) -> float:
        return self.tilt

    def target_pose(self):
        pose = np.eye(4)
        pose[:3, 3] = self.position
        return pose

    def target_robot_contact(self) -> bool:
        return False

    def min_clearance(self, max_distance_m: float = 0.3) -> float:
        return max_distance_m


@pytest.fixture
def loop():
    arm = FakeArm()
    spec = make_episode(1, "tomato_soup_can", 0)
    ctx = make_context(
        spec, get_method("full"), EpisodeSettings(charge_planning_time="fixed"), arm, NoObservations(), 0
    )
    st = LoopState(command=Command(HOME_Q.copy()))
    return ctx, st, arm


def test_the_fake_arm_is_a_robot_interface():
    assert isinstance(FakeArm(), RobotInterface)


def test_approach_closes_the_gripper_after_its_time_and_close_lifts_after_its(loop):
    ctx, st, arm = loop
    st.stage, st.stage_start = Stage.APPROACH, 1.0
    st.cartesian.tracker = CartesianTracker(ctx.robot, HOME_Q, ctx.settings.tracking)
    UNITS[Stage.APPROACH].advance(ctx, st, 1.0 + ctx.settings.approach_time_s - H)
    assert st.stage is Stage.APPROACH and arm.sent == []
    t_close = 1.0 + ctx.settings.approach_time_s
    UNITS[Stage.APPROACH].advance(ctx, st, t_close)
    assert st.stage is Stage.CLOSE and st.stage_start == t_close and arm.sent == [("gripper", "close")]
    t_lift = t_close + ctx.settings.close_time_s
    UNITS[Stage.CLOSE].advance(ctx, st, t_lift)
    assert st.stage is Stage.LIFT and st.tally.close_end_s == t_lift
    move = st.cartesian.move  # straight up lift_height_m in lift_time_s from the commanded TCP
    assert move.t0_s == t_lift and move.duration_s == ctx.settings.lift_time_s
    assert np.allclose(move.p1 - move.p0, [0.0, 0.0, ctx.settings.lift_height_m])


def test_retreat_rests_in_wait_on_the_trackers_command_when_its_move_ends(loop):
    ctx, st, _ = loop
    st.stage = Stage.RETREAT
    st.cartesian.tracker = CartesianTracker(ctx.robot, HOME_Q + 0.01, ctx.settings.tracking)
    st.cartesian.move = LinearMove.between(0.0, np.zeros(3), np.array([0.0, 0.0, 0.08]), 0.5)
    UNITS[Stage.RETREAT].advance(ctx, st, 0.4)
    assert st.stage is Stage.RETREAT
    UNITS[Stage.RETREAT].advance(ctx, st, 0.5)
    assert st.stage is Stage.WAIT and np.array_equal(st.command.q, HOME_Q + 0.01)


def test_wait_brakes_every_joint_to_rest_at_its_acceleration_limit(loop):
    ctx, st, arm = loop
    qd0 = np.array([0.5, -0.3, 0.2, 0.0, 0.1, -0.4])
    st.command.brake = (0.0, HOME_Q.copy(), qd0)
    t_stop = float(np.max(np.abs(qd0) / ctx.acceleration_limit))
    for t in (0.0, 0.5 * t_stop, t_stop + 0.1, t_stop + 0.2):
        UNITS[Stage.WAIT].command(ctx, st, t)
    (_, _, qd_start), (_, _, qd_mid), (_, q_rest, qd_rest), (_, q_later, _) = arm.sent
    assert np.array_equal(qd_start, qd0)
    assert np.all(np.abs(qd_mid) < np.abs(qd0) + 1e-12) and np.any(np.abs(qd_mid) < np.abs(qd0) - 1e-6)
    assert np.array_equal(qd_rest, np.zeros(6)) and np.array_equal(q_rest, q_later)


def test_the_controller_schedule_asks_at_its_rate_and_only_with_the_target_seen(loop):
    ctx, st, _ = loop
    ctx = dataclasses.replace(ctx, config=get_method("no_prediction"))
    ctx.perception.prediction = "none"
    assert not needs_plan(ctx, st, 0.0)  # no observation of the target yet
    ctx.perception.update([Observation("target", "target", 0, 0.0, 0.05, np.zeros(3), np.eye(3), np.ones(3))])
    fresh = dataclasses.replace(ctx, settings=dataclasses.replace(ctx.settings, stale_observation_s=10.0))
    asked = [k * H for k in range(240) if needs_plan(fresh, st, k * H)]
    assert len(asked) == 50  # 50 Hz over 1 s
    assert np.max(np.diff(asked)) <= 0.02 + H + 1e-9
    # with the default staleness, no request once the only observation is older than 0.25 s
    st.replanning.next_due_s = 0.0
    asked = [k * H for k in range(240) if needs_plan(ctx, st, k * H)]
    assert asked and max(asked) <= ctx.settings.stale_observation_s


def _contact(link: str, kind: str) -> Contact:
    return Contact(1.0, link, "belt_surface" if kind == "belt_surface" else f"{kind}_0", kind, -1e-4)


@pytest.mark.parametrize(
    ("link", "kind", "collision"),
    [
        ("gripper_left_finger", "belt_surface", False),  # a low grasp's fingers brush the belt
        ("forearm_link", "belt_surface", True),
        ("gripper_palm", "static", True),
        ("wrist_3_link", "floor", True),
    ],
)
def test_the_judge_calls_robot_contacts_collisions_except_the_grippers_with_the_belt(
    loop, link, kind, collision
):
    ctx, st, _ = loop
    truth = ScriptedTruth()
    truth.contact_log.append(_contact(link, kind))
    result = OutcomeJudge(truth).verdict(ctx, st, 1.0)
    assert (result is not None and result.failure == "collision") == collision


def test_the_judge_wants_the_height_held_for_the_whole_window(loop):
    ctx, st, _ = loop
    truth, s = ScriptedTruth(), ctx.settings
    judge = OutcomeJudge(truth)
    st.stage, st.stage_start = Stage.LIFT, 5.0
    truth.height = s.success_height_m + 0.01
    assert judge.verdict(ctx, st, 5.5) is None and judge.success_since == 5.5
    assert judge.verdict(ctx, st, 5.5 + s.success_hold_s - 0.01) is None
    assert judge.verdict(ctx, st, 5.5 + s.success_hold_s).success
    dropping = OutcomeJudge(truth)
    assert dropping.verdict(ctx, st, 5.5) is None
    truth.height = s.success_height_m - 0.01
    assert dropping.verdict(ctx, st, 5.6).failure == "dropped"


def test_the_judge_names_why_no_plan_ever_came(loop):
    ctx, st, _ = loop
    truth = ScriptedTruth()
    assert OutcomeJudge(truth).verdict(ctx, st, ctx.time_limit).failure == "timeout"
    st.tally.failures["no_ik"] = 2
    assert OutcomeJudge(truth).verdict(ctx, st, ctx.time_limit).failure == "no_ik"
    st.tally.failures["no_plan"] = 1
    assert OutcomeJudge(truth).verdict(ctx, st, ctx.time_limit).failure == "no_plan"
    truth.tilt = 1.0
    assert OutcomeJudge(truth).verdict(ctx, st, 1.0).failure == "knocked_over"
