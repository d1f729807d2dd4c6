"""A moving obstacle predicted to hit the arm during LIFT / HOLD makes the loop move the held object
away, and one driving onto the resting arm makes it step aside (seqspa.framework.evasion); without
the guard the same scenes end in a collision.

The scene: a condition-1 episode (no obstacles) is run once to learn where the TCP holds the target
and when the gripper finishes closing; then an external box waits 0.4 m along +x of the hold point,
slightly above it, and drives onto it from just after the end of closing, arriving about 1.2 s later
(before the 1 s success window can end).
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from seqspa.framework import EpisodeSettings, EpisodeTrace, get_method, run_episode
from seqspa.framework.evasion import STEP_DOWN_M, evasion_duration_s, evasive_positions
from seqspa.robot import Robot
from seqspa.sim.conditions import ObstacleSpec, SpeedProfile, make_episode
from seqspa.sim.world import HOME_Q

FIXED = EpisodeSettings(charge_planning_time="fixed")
APPROACH_M = 0.4  # the box starts this far along +x from the hold point, m
ABOVE_M = 0.05  # ... and this far above it, m
SPEED_MPS = 0.35  # its speed toward the hold point, m/s
START_AFTER_S = 0.1  # it starts this long after the gripper has closed, s
SIDE = -1.0  # it waits on the -x side (downstream: the side the first trajectory does not cross)


@pytest.fixture(scope="module")
def scene():
    spec = make_episode(1, "tomato_soup_can", 0)
    trace = EpisodeTrace()
    result = run_episode(spec, "full", settings=FIXED, trace=trace)
    assert result.success and result.evasions == 0
    lift = [s for s in trace.samples if s.stage == "lift"]
    hold_tcp = [s for s in trace.samples if s.stage == "hold"][0].tcp
    t_start = lift[0].t + START_AFTER_S
    box = ObstacleSpec(
        "external",
        "external_0",
        (0.04, 0.04, 0.04),
        (float(hold_tcp[0] + SIDE * APPROACH_M), float(hold_tcp[1]), float(hold_tcp[2] + ABOVE_M)),
        0.0,
        SpeedProfile((0.0, t_start, t_start + APPROACH_M / SPEED_MPS), (0.0, -SIDE * SPEED_MPS, 0.0)),
    )
    return dataclasses.replace(spec, obstacles=(box,))


def test_the_loop_moves_the_held_object_out_of_an_obstacles_way(scene):
    result = run_episode(scene, "full", settings=FIXED)
    assert result.evasions >= 1
    assert result.success, (result.failure, result.detail)
    assert result.min_clearance_m > 0.0


def test_without_the_guard_the_same_scene_collides(scene):
    blind = dataclasses.replace(get_method("full"), evade_obstacles=False)
    result = run_episode(scene, blind, settings=FIXED)
    assert result.evasions == 0
    assert result.failure == "collision", (result.failure, result.detail)


def test_the_resting_arm_steps_aside_from_a_box_driving_onto_it():
    # the target starts near the belt's far end, out of reach, so the arm rests at home in WAIT; a box
    # waits 0.4 m along +x of the home TCP and drives onto it at 0.2 m/s from t = 1 s
    spec = make_episode(1, "tomato_soup_can", 0)
    far = dataclasses.replace(
        spec,
        target_start=(0.95, spec.belt_radius_m),
        start_offset_m=0.95,
        profile=SpeedProfile((0.0,), (-0.03,)),
    )
    tcp = Robot().fk(HOME_Q)[:3, 3]
    box = ObstacleSpec(
        "external",
        "external_0",
        (0.04, 0.04, 0.04),
        (float(tcp[0] + 0.4), float(tcp[1]), float(tcp[2] + 0.05)),
        0.0,
        SpeedProfile((0.0, 1.0, 3.0), (0.0, -0.2, 0.0)),
    )
    scene = dataclasses.replace(far, obstacles=(box,))
    short = dataclasses.replace(FIXED, time_limit_s=3.0)
    result = run_episode(scene, "full", settings=short)
    assert result.evasions >= 1 and result.stage_times_s["pregrasp"] == 0.0
    assert result.failure != "collision", result.detail
    blind = dataclasses.replace(get_method("full"), evade_obstacles=False)
    assert run_episode(scene, blind, settings=short).failure == "collision"


def test_evasive_positions_are_nearest_first_and_bounded():
    nominal = np.array([0.1, 0.5, 0.2])
    positions = evasive_positions(nominal)
    distances = [float(np.linalg.norm(p - nominal)) for p in positions]
    assert distances == sorted(distances) and distances[0] > 0.0
    assert len({tuple(np.round(p, 9)) for p in positions}) == len(positions)
    assert min(p[2] for p in positions) == pytest.approx(nominal[2] - STEP_DOWN_M)
    assert max(p[2] for p in positions) == pytest.approx(nominal[2] + 0.10)
    # straight toward the base (0.2 m) and straight along the belt (0.2 m) are both offered
    inward = np.append(-nominal[:2] / np.linalg.norm(nominal[:2]), 0.0)
    assert any(np.allclose(p, nominal + 0.2 * inward) for p in positions)
    assert any(np.allclose(p, nominal + [-0.2, 0.0, 0.0]) for p in positions)
    assert max(float(np.linalg.norm(p - nominal)) for p in positions) < 0.35


def test_evasion_duration_caps_the_peak_speed():
    assert evasion_duration_s(0.0) == pytest.approx(0.4)
    duration = evasion_duration_s(0.3, peak_speed_mps=0.4)
    assert 1.875 * 0.3 / duration == pytest.approx(0.4)
