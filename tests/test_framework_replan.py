"""Scripted scenes for the loop's triggers: an obstacle that changes speed onto the plan forces a
replan (or, when no new plan clears it, a braking stop), a target that drifts into the trajectory by
less than the prediction-error threshold forces a replan, and the no-prediction methods keep their rate.

The scene: a condition-1 episode (no obstacles) is run once to learn where the TCP is halfway along
its first trajectory; then an external box is parked 15 cm beyond that point along x, at the TCP's
height, and either stays (control run) or starts moving onto the point 0.2 s after the first plan is
delivered, stopping there.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from seqspa.bench.campaign import episode_seed
from seqspa.framework import EpisodeSettings, EpisodeTrace, get_method, run_episode
from seqspa.sim.conditions import ObstacleSpec, SpeedProfile, make_episode

FIXED = EpisodeSettings(charge_planning_time="fixed")
OFFSET_M = 0.15  # the box starts this far along +x from the TCP's halfway point, m
SWITCH_AFTER_S = 0.2  # it starts moving this long after the first plan's delivery, s


@pytest.fixture(scope="module")
def scene():
    spec = make_episode(1, "tomato_soup_can", 0)
    trace = EpisodeTrace()
    result = run_episode(spec, "full", settings=FIXED, trace=trace)
    assert result.success and result.n_requests == 1  # the unobstructed episode plans once
    plan = trace.plans[0]
    t_mid = 0.5 * (plan.delivered_s + plan.times_s[-1])
    tcp = trace.samples[int(np.searchsorted(trace.times(), t_mid))].tcp
    return spec, tcp, plan.delivered_s + SWITCH_AFTER_S


def _with_box(scene, speed_mps: float, half_m: float = 0.04):
    spec, tcp, t_switch = scene
    t_stop = t_switch + (OFFSET_M / abs(speed_mps) if speed_mps else 1.0)
    box = ObstacleSpec(
        "external",
        "external_0",
        (half_m, half_m, half_m),
        (float(tcp[0] + OFFSET_M), float(tcp[1]), float(tcp[2])),
        0.0,
        SpeedProfile((0.0, t_switch, t_stop), (0.0, speed_mps, 0.0)),
    )
    return dataclasses.replace(spec, obstacles=(box,)), t_switch


def _requests_between(result, start: float, end: float) -> list[float]:
    return [t for t in result.request_times_s if start <= t <= end]


def test_an_obstacle_moving_onto_the_plan_triggers_a_replan(scene):
    parked, t_switch = _with_box(scene, 0.0)
    control = run_episode(parked, "full", settings=FIXED)
    assert control.success and control.emergency_stops == 0
    assert _requests_between(control, t_switch, t_switch + 0.5) == []  # a parked box: no replan

    moving, _ = _with_box(scene, -0.15)
    result = run_episode(moving, "full", settings=FIXED)
    replans = _requests_between(result, t_switch, t_switch + 0.5)
    # noticed within camera latency + a few 20 Hz frames of the refitted prediction
    assert replans and replans[0] - t_switch < 0.35
    assert result.failure != "collision", result.detail
    assert result.success and result.n_feasible_plans >= 2
    assert result.min_clearance_m > 0.0


def test_the_arm_brakes_when_no_replan_clears_the_predicted_collision(scene, monkeypatch):
    # a box large enough (16 cm) and fast enough that no replan clears the path it moves onto, with
    # the planner's later meetings for blocked grasp stages off (one of them clears it)
    import seqspa.framework.context as context
    from seqspa.planning import PlannerSettings

    monkeypatch.setattr(
        context, "planner_settings", lambda budget: PlannerSettings(time_budget_s=budget, stage_retries=0)
    )
    slow, t_switch = _with_box(scene, -0.2, half_m=0.08)
    # the obstacle trigger alone: with the target's trigger too, an early refit of the target replans
    # before the box moves, onto a path the box no longer blocks
    obstacle_trigger_only = dataclasses.replace(get_method("full"), replan_on_target_hit=False)
    result = run_episode(slow, obstacle_trigger_only, settings=FIXED)
    assert result.emergency_stops >= 1
    assert result.failure != "collision", result.detail
    assert result.min_clearance_m > 0.0


def test_a_target_drifting_into_the_trajectory_triggers_a_replan():
    # a campaign episode (condition 6, varying belt speed, table1 seed 0) with the prediction-error
    # trigger out of reach (1 m): only the target's refitted prediction hitting the rest of the
    # trajectory can replan, and it does; without that trigger the loop plans once
    spec = make_episode(6, "bleach_cleanser", episode_seed(0, 6, "bleach_cleanser", 3))
    deaf = dataclasses.replace(get_method("full"), prediction_error_threshold_m=1.0)
    blind = dataclasses.replace(deaf, replan_on_target_hit=False)
    without = run_episode(spec, blind, settings=FIXED)
    assert without.n_requests == 1
    result = run_episode(spec, deaf, settings=FIXED)
    assert result.n_requests >= 2 and result.n_feasible_plans >= 2
    # (before the planner checked self-collision, this episode's last trajectory grazed the upper
    # arm with an open finger: 0.04 mm apart on the exact meshes, which the simulator reports)
    assert result.success, (result.failure, result.detail)


@pytest.mark.parametrize(("method", "rate_hz"), [("no_prediction", 50.0), ("no_prediction_one_grasp", 100.0)])
def test_the_no_prediction_methods_keep_their_control_rate(method, rate_hz):
    spec = make_episode(1, "tomato_soup_can", 0)
    result = run_episode(spec, method, settings=dataclasses.replace(FIXED, time_limit_s=3.0))
    times = np.asarray(result.request_times_s)
    assert times.size >= 20
    # consecutive cycles while the controller runs (the gaps after the switch to APPROACH excluded)
    gaps = np.diff(times)
    gaps = gaps[gaps < 3.0 / rate_hz]
    assert np.mean(gaps) == pytest.approx(1.0 / rate_hz, rel=0.05)
    assert np.max(gaps) <= 1.0 / rate_hz + 1.0 / 240.0 + 1e-9  # at most one physics step late
