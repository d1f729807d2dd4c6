"""The seam: a recorded episode fed back through the loop without a simulator makes the same plans.

An episode is run in pybullet with its inputs recorded (``EpisodeTrace(record_inputs=True)``), then
replayed from the recording alone (:func:`seqspa.framework.replay.replay_episode`): in deterministic
mode the planning requests, the joint and gripper commands and the result are the same, bit for bit.
A recording whose target observations are moved makes other plans: the replay does feed the loop.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from seqspa.framework import EpisodeSettings, EpisodeTrace, run_episode
from seqspa.framework.interfaces import ObservationSource, RobotInterface
from seqspa.framework.replay import ReplayArm, ReplayObservations, ReplayTruth, replay_episode
from seqspa.sim.conditions import make_episode

FIXED = EpisodeSettings(charge_planning_time="fixed")


def _same(a, b) -> bool:
    """Exact equality of nested dicts, lists and arrays."""
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        return np.array_equal(np.asarray(a), np.asarray(b))
    if isinstance(a, dict):
        return a.keys() == b.keys() and all(_same(a[k], b[k]) for k in a)
    if isinstance(a, (list, tuple)):
        return len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b, strict=True))
    return a == b


def _row(result) -> dict:
    row = result.to_dict()
    del row["planning_times_s"]  # measured wall time
    return row


@pytest.fixture(scope="module", params=[(5, "mustard_bottle", 1892318718), (7, "sugar_box", 1213603406)])
def recorded(request):
    # condition 5: a static, a belt and an external box; condition 7: the ring, with a tracking abort
    spec = make_episode(*request.param)
    trace, requests = EpisodeTrace(record_inputs=True), []
    result = run_episode(spec, "full", settings=FIXED, trace=trace, requests=requests)
    return spec, trace.inputs, result, requests


def test_the_replay_interfaces_are_the_seams_interfaces(recorded):
    _, inputs, _, _ = recorded
    assert isinstance(ReplayArm(inputs), RobotInterface)
    assert isinstance(ReplayObservations(inputs), ObservationSource)
    assert ReplayTruth(inputs).contact_log == inputs.contacts[: inputs.truth["contact_log"][0]]


def test_a_replayed_episode_makes_the_same_plans_and_commands(recorded):
    spec, inputs, result, requests = recorded
    assert requests and len(inputs.polls) == len(inputs.joint_states) - 1
    again: list = []
    replayed, commands = replay_episode(spec, "full", inputs, spec.seed, FIXED, again)
    assert _row(replayed) == _row(result)
    assert len(again) == len(requests)
    assert all(_same(a.to_tree(), b.to_tree()) for a, b in zip(again, requests, strict=True))
    assert len(commands) == len(inputs.commands) > 100
    assert _same(commands, inputs.commands)


def test_moved_observations_make_other_plans(recorded):
    spec, inputs, _, requests = recorded
    shift = np.array([0.03, 0.0, 0.0])
    polls = [
        [dataclasses.replace(o, position=o.position + shift) if o.name == "target" else o for o in poll]
        for poll in inputs.polls
    ]
    moved = dataclasses.replace(inputs, polls=polls)
    again: list = []
    try:
        replay_episode(spec, "full", moved, spec.seed, FIXED, again)
    except RuntimeError:  # the loop took another course than the recording can follow
        pass
    assert again, "the moved target was never planned for"
    assert not np.array_equal(again[0].T_OP, requests[0].T_OP) or not _same(
        again[0].target_motion.to_arrays(), requests[0].target_motion.to_arrays()
    )
