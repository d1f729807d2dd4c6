"""Injected faults: seeded frame-drop bursts and failing planner calls, and the loop that survives
them (it never plans or follows a trajectory on stale observations; a raising planner is no plan)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from seqspa.framework import EpisodeSettings, run_episode
from seqspa.framework.faults import (
    FaultSettings,
    FaultyObservations,
    FaultyPlanner,
    PlannerFault,
    drop_bursts,
)
from seqspa.sim.conditions import make_episode
from seqspa.sim.observations import BodyState, Camera

FIXED = EpisodeSettings(charge_planning_time="fixed")


@pytest.fixture
def campaign_planner(monkeypatch):
    """The episodes below were found by fault campaigns (seeds 23 and 29) whose planner weighed the
    meeting time with rho = 10; with today's rho (45) the arm meets earlier and the episode no longer
    comes to the scene it replays. Replays plan as their campaign did."""
    from seqspa.framework import context
    from seqspa.framework.methods import planner_settings

    def as_in_the_campaign(time_budget_s: float):
        return dataclasses.replace(planner_settings(time_budget_s), intersection_time_weight=10.0)

    monkeypatch.setattr(context, "planner_settings", as_in_the_campaign)


def test_faults_are_off_by_default_and_checked():
    assert not EpisodeSettings().faults.active
    with pytest.raises(ValueError, match="drop_bodies"):
        FaultSettings(drop_bodies="camera")
    with pytest.raises(ValueError, match="planner_fault_probability"):
        FaultSettings(planner_fault_probability=1.5)
    with pytest.raises(ValueError, match="drop_burst_s"):
        FaultSettings(drop_rate_hz=1.0, drop_burst_s=(0.5, 0.2))


def test_drop_bursts_are_seeded_and_last_their_range():
    settings = FaultSettings(drop_rate_hz=0.5)
    bursts = drop_bursts(settings, 7, 200.0)
    assert bursts == drop_bursts(settings, 7, 200.0) and bursts != drop_bursts(settings, 8, 200.0)
    lengths = np.array([end - start for start, end in bursts])
    assert len(bursts) > 40 and np.all(lengths >= 0.2) and np.all(lengths <= 1.0)
    assert all(a[1] <= b[0] for a, b in zip(bursts, bursts[1:], strict=False))  # apart, in order


@pytest.mark.parametrize("bodies", ["target", "obstacles", "all"])
def test_a_burst_drops_the_chosen_bodies_observations_only(bodies):
    camera = Camera(seed=1)
    faulty = FaultyObservations(camera, FaultSettings(drop_rate_hz=2.0, drop_bodies=bodies), 3, 10.0)
    states = {
        "target": BodyState("target", np.zeros(3), np.eye(3), np.full(3, 0.05)),
        "belt_0": BodyState("belt", np.ones(3), np.eye(3), np.full(3, 0.05)),
    }
    kept = []
    for k in range(200):  # 10 s at 20 Hz
        camera.capture(k / 20.0, states)
        kept += faulty.poll(k / 20.0 + 0.06)
    inside = {o.frame for o in kept if any(a <= o.stamp_s < b for a, b in faulty.bursts)}
    dropped_names = {"target": {"target"}, "obstacles": {"belt_0"}, "all": {"target", "belt_0"}}[bodies]
    for observation in kept:
        if any(a <= observation.stamp_s < b for a, b in faulty.bursts):
            assert observation.name not in dropped_names
    assert faulty.dropped > 0 and len(kept) + faulty.dropped == 400
    assert (len(inside) > 0) == (bodies != "all")


def test_a_faulty_planner_raises_or_finds_nothing(robot):
    from seqspa.framework.context import _planner
    from seqspa.framework.methods import planner_settings

    planner = _planner(planner_settings(0.0))
    raising = FaultyPlanner(planner, FaultSettings(planner_fault_probability=1.0), 0)
    with pytest.raises(PlannerFault):
        raising.plan()
    assert raising.failed == 1 and raising.robot is planner.robot  # the rest is the planner's
    never = FaultyPlanner(planner, FaultSettings(planner_fault_probability=0.0), 0)
    assert never.settings.planner_fault_probability == 0.0


@pytest.mark.parametrize("fault", ["raise", "empty"])
def test_an_episode_whose_planner_always_fails_ends_without_a_plan_not_an_error(fault):
    faults = FaultSettings(planner_fault_probability=1.0, planner_fault=fault)
    settings = dataclasses.replace(FIXED, faults=faults)
    result = run_episode(make_episode(1, "mustard_bottle", 0), "full", settings=settings)
    assert result.failure == "no_plan" and result.n_feasible_plans == 0 and result.n_requests > 1


def test_an_episode_with_failing_planner_calls_still_grasps_or_fails_safely():
    faults = FaultSettings(planner_fault_probability=0.5, planner_fault="raise")
    clean = run_episode(make_episode(1, "mustard_bottle", 0), "full", settings=FIXED)
    faulty = run_episode(
        make_episode(1, "mustard_bottle", 0), "full", settings=dataclasses.replace(FIXED, faults=faults)
    )
    assert clean.success and faulty.failure not in ("collision", "self_collision")
    assert faulty.n_requests > clean.n_requests  # the failed calls were asked again


def test_with_all_frames_dropped_in_bursts_the_loop_brakes_and_goes_on_when_they_return():
    """Bursts of lost frames (all bodies) on an obstacle condition: each one that falls in PREGRASP
    brakes the arm (an emergency stop), no plan is asked for on stale observations, and nothing is
    hit."""
    spec = make_episode(4, "sugar_box", 0)
    faults = FaultSettings(drop_rate_hz=1.0, drop_bodies="all")
    settings = dataclasses.replace(FIXED, faults=faults)
    result = run_episode(spec, "full", settings=settings)
    assert result.failure not in ("collision", "self_collision"), result.detail
    bursts = drop_bursts(faults, spec.seed, 120.0)
    stale = settings.stale_observation_s
    latency, frame = 0.05, 0.05
    for t in result.request_times_s:  # never while the newest observation is stale
        assert not any(a + latency + frame + stale < t < b + latency for a, b in bursts), t
    assert result.emergency_stops >= 1 and result.success  # braked, went on, and grasped


def _states() -> dict[str, BodyState]:
    return {
        "target": BodyState("target", np.zeros(3), np.eye(3), np.full(3, 0.05)),
        "belt_0": BodyState("belt", np.ones(3), np.eye(3), np.full(3, 0.05)),
    }


def test_a_latency_spike_holds_observations_back_and_keeps_their_order():
    camera = Camera(seed=2)
    faulty = FaultyObservations(camera, FaultSettings(spike_rate_hz=0.3), 5, 30.0)
    released = []
    for k in range(600):  # 30 s at 20 Hz, polled every 10 ms
        camera.capture(k / 20.0, _states())
        for m in range(5):
            t = k / 20.0 + m * 0.01
            released += [(t, o) for o in faulty.poll(t)]
    released += [(31.0, o) for o in faulty.poll(31.0)]  # the last frames' latency
    assert faulty.spikes and len(released) == 1200
    stamps = [o.stamp_s for _, o in released]
    assert stamps == sorted(stamps)
    late = 0
    for t, o in released:
        assert t >= o.available_s - 1e-9 >= o.stamp_s + 0.05 - 1e-9
        if any(a <= o.stamp_s < b for a, b in faulty.spikes):
            assert o.available_s >= o.stamp_s + 0.25 - 1e-9
            late += 1
    assert late > 0


def test_outliers_move_obstacle_observations_only_and_by_the_offset():
    clean, camera = Camera(seed=4), Camera(seed=4)
    faulty = FaultyObservations(camera, FaultSettings(outlier_probability=0.2), 6, 10.0)
    moved = 0
    for k in range(100):
        clean.capture(k / 20.0, _states())
        camera.capture(k / 20.0, _states())
        for a, b in zip(clean.poll(k / 20.0 + 0.05), faulty.poll(k / 20.0 + 0.05), strict=True):
            shift = np.linalg.norm(b.position - a.position)
            if a.name == "target":
                assert shift == 0.0
            elif shift > 0.0:
                assert shift == pytest.approx(0.5) and b.position[2] == a.position[2]
                moved += 1
    assert moved == faulty.outliers and 10 < moved < 35


def test_latency_spikes_and_outliers_on_an_obstacle_condition_hit_nothing():
    faults = FaultSettings(spike_rate_hz=0.5, outlier_probability=0.05)
    result = run_episode(
        make_episode(4, "sugar_box", 0), "full", settings=dataclasses.replace(FIXED, faults=faults)
    )
    assert result.failure not in ("collision", "self_collision"), result.detail


def test_occlusion_hides_the_target_captured_in_the_occluded_stages_only():
    camera = Camera(seed=3)
    faulty = FaultyObservations(camera, FaultSettings(occluded_stages=("approach",)), 1, 10.0)
    kept = []
    stages = {20: "pregrasp", 40: "approach", 60: "close", 80: "approach", 90: "lift"}  # frame -> stage
    for k in range(100):  # 5 s at 20 Hz
        if k in stages:
            faulty.note_stage(stages[k], k / 20.0)
        camera.capture(k / 20.0, _states())
        kept += faulty.poll(k / 20.0 + 0.06)
    assert faulty.occlusions == [[2.0, 3.0], [4.0, 4.5]]
    hidden = [o for o in kept if o.name == "target" and any(a <= o.stamp_s < b for a, b in faulty.occlusions)]
    assert not hidden and faulty.occluded == 30  # frames 40-59 and 80-89
    assert sum(o.name == "belt_0" for o in kept) == 100  # obstacles stay visible
    with pytest.raises(ValueError, match="occluded_stages"):
        FaultSettings(occluded_stages=("reach",))


def test_a_target_occluded_during_approach_is_grasped_on_its_prediction():
    """With the target hidden for all of APPROACH, the loop follows the prediction it has and closes
    on it; the result counts the lost observations."""
    faults = FaultSettings(occluded_stages=("approach",))
    spec = make_episode(1, "mustard_bottle", 0)
    result = run_episode(spec, "full", settings=dataclasses.replace(FIXED, faults=faults))
    approach_frames = result.stage_times_s["approach"] * 20.0  # the camera's 20 Hz
    assert result.faults["occluded"] >= 0.8 * approach_frames > 0
    assert result.success, result.detail
    assert result.faults["dropped"] == 0 and result.faults["planner_failed"] == 0


def test_with_the_target_lost_in_bursts_the_arm_goes_on_to_meet_its_prediction():
    """Only the target's frames are lost: no emergency stop (obstacles are seen, the plan's checks go
    on), no plan asked for on the stale target, and the grasp succeeds."""
    spec = make_episode(1, "mustard_bottle", 0)
    faults = FaultSettings(drop_rate_hz=1.0, drop_bodies="target")
    result = run_episode(spec, "full", settings=dataclasses.replace(FIXED, faults=faults))
    assert result.faults["dropped"] > 0 and result.faults["stale_stops"] == 0
    bursts = drop_bursts(faults, spec.seed, 120.0)
    for t in result.request_times_s:
        assert not any(a + 0.05 + 0.05 + FIXED.stale_observation_s < t < b + 0.05 for a, b in bursts), t
    assert result.success, result.detail


def test_a_lost_target_with_a_predicted_collision_brakes_instead_of_following_the_plan():
    """Found by the fault campaign (seed 23, condition 4): the target's frames lost for 0.63 s, its
    predictor restarting, and an external box's prediction hitting the plan. No replan could be
    asked for, and the arm used to follow its plan into the box; it now brakes, then replans."""
    from seqspa.bench.fault_campaign import FAULT_CLASSES

    settings = dataclasses.replace(FIXED, faults=FAULT_CLASSES["drop_target"])
    result = run_episode(make_episode(4, "mustard_bottle", 368455039), "full", settings=settings)
    assert result.failure not in ("collision", "self_collision"), result.detail
    assert result.faults["stale_stops"] >= 1


def test_obstacle_outliers_neither_move_a_static_box_nor_fold_an_evasion_into_the_arm(campaign_planner):
    """Two more of the campaign's: one far-off frame of a static box used to let the plan through the
    box (condition 2), and an evasive move in LIFT used to drive the forearm into the gripper
    (condition 5)."""
    from seqspa.bench.fault_campaign import FAULT_CLASSES

    settings = dataclasses.replace(FIXED, faults=FAULT_CLASSES["outliers"])
    for condition, object_name, seed in (
        (2, "bleach_cleanser", 1172773899),
        (5, "bleach_cleanser", 1402316713),
    ):
        result = run_episode(make_episode(condition, object_name, seed), "full", settings=settings)
        assert result.faults["outliers"] > 0
        assert result.failure not in ("collision", "self_collision"), (condition, result.detail)


def test_a_belt_box_seen_again_after_a_gap_is_not_taken_for_resting(campaign_planner):
    """Found by the fault campaign (seed 23, condition 5, all frames lost for 0.9 s): the belt box's
    predictor restarted, the loop took the box as resting where it was seen again, and the belt
    drove it into the braked gripper. Moved on at its measured velocity, it is evaded."""
    from seqspa.bench.fault_campaign import FAULT_CLASSES

    settings = dataclasses.replace(FIXED, faults=FAULT_CLASSES["drop_all"])
    result = run_episode(make_episode(5, "potted_meat_can", 957363661), "full", settings=settings)
    assert result.faults["stale_stops"] >= 1
    assert result.failure not in ("collision", "self_collision"), result.detail


def test_a_box_predicted_near_the_lift_is_evaded_under_latency_spikes(campaign_planner):
    """Found by the fault campaign (seed 23, condition 4): with frames 250 ms late, an external box
    that had changed speed came at the held object; predicted within the evasion margin (3 cm) of
    the lift but not within the 1 cm check margin, it was not evaded. The lift now keeps the
    evasion margin from the moving boxes' predictions."""
    from seqspa.bench.fault_campaign import FAULT_CLASSES

    settings = dataclasses.replace(FIXED, faults=FAULT_CLASSES["latency"])
    result = run_episode(make_episode(4, "sugar_box", 1479839289), "full", settings=settings)
    assert result.faults["delayed"] > 0
    assert result.failure not in ("collision", "self_collision"), result.detail


def test_a_lift_from_the_stretched_arm_is_still_checked_against_the_belt_boxes(campaign_planner):
    """Found by the fault campaign (seed 23, condition 5, obstacle frames lost in bursts): the plan met
    the target at the edge of the workspace, where the arm is stretched (elbow at 0) and the straight
    lift leaves reach. The checks skipped the unreachable poses (and the lift guard, whose IK failed at
    the first one, checked nothing), so the box riding the belt behind the target drove into the
    fingers 0.4 s into LIFT. Both checks (the planner's of the Cartesian stages and the lift guard's)
    now take the arm to stay where it can no longer follow; the episode touches nothing."""
    from seqspa.bench.fault_campaign import FAULT_CLASSES

    settings = dataclasses.replace(FIXED, faults=FAULT_CLASSES["drop_obstacles"])
    result = run_episode(make_episode(5, "tomato_soup_can", 221249588), "full", settings=settings)
    assert result.faults["dropped"] > 0
    assert result.failure not in ("collision", "self_collision"), result.detail


def test_a_box_reversing_beside_the_lift_is_evaded_with_the_multi_model_predictor(campaign_planner):
    """The fault campaign's last fault-caused collision (seed 23, condition 5, a planner fault moved the
    first plan by 0.1 s): the external box reversed at 4.5 s, the Bezier prediction lagged it by 2-4 cm
    and it touched the wrist at 4.73 s in LIFT. The multi-model predictor (the default) follows the
    reversal; with the Bezier predictor the same episode still collides."""
    from seqspa.bench.fault_campaign import FAULT_CLASSES
    from seqspa.framework.methods import METHODS

    settings = dataclasses.replace(FIXED, faults=FAULT_CLASSES["planner_raise"])
    spec = make_episode(5, "sugar_box", 694226422)
    result = run_episode(spec, "full", settings=settings)
    assert result.failure not in ("collision", "self_collision"), result.detail
    bezier = dataclasses.replace(METHODS["full"], predictor="bezier")
    assert run_episode(spec, bezier, settings=settings).failure == "collision"


@pytest.mark.parametrize(
    ("fault", "condition", "object_name", "seed"),
    [
        ("outliers", 5, "bleach_cleanser", 603771689),
        ("drop_obstacles", 5, "sugar_box", 1043160744),
        ("drop_all", 5, "tomato_soup_can", 1243094220),
    ],
)
def test_a_braking_or_blind_arm_steps_aside_from_a_box_predicted_to_hit_it(
    fault, condition, object_name, seed, campaign_planner
):
    """Three of the fault campaign's collisions (seed 29): an emergency stop, then a moving box drove
    into the arm. The bleach bottle's wrist was hit 0.26 s into the stop: the guard did not watch an arm
    still braking, and every evasion it could have taken came within the check margin as soon as the
    nominal did (it now ranks hit moves by their contact time first). The sugar box's palm was hit
    0.6 s after a stale stop whose braking path the belt box's prediction crossed. The tomato can's
    finger was hit 1 s after a stop with every frame lost, as predicted: the guard ran only on ticks
    with a frame. Now each evades (or times out) and touches nothing."""
    from seqspa.bench.fault_campaign import FAULT_CLASSES

    settings = dataclasses.replace(FIXED, faults=FAULT_CLASSES[fault])
    result = run_episode(make_episode(condition, object_name, seed), "full", settings=settings)
    assert result.emergency_stops >= 1
    assert result.evasions >= 1
    assert result.failure not in ("collision", "self_collision"), result.detail
