"""The loop's planning requests: recorded, written and read back exactly, and replayed to the same plan."""

from __future__ import annotations

import dataclasses
import json
import math

import numpy as np
import pytest

from seqspa.bench.corpus_replay import replay_request, toppra_duration
from seqspa.framework import EpisodeSettings, EpisodeTrace, run_episode
from seqspa.framework.requests import CORPUS_FORMAT, PlanningRequest, load_requests, save_requests
from seqspa.grasping import PregraspFilter, load_object, load_pregrasps
from seqspa.planning import Obstacle, Planner, PlannerSettings
from seqspa.planning.verify import TrajectoryVerifier
from seqspa.sim.conditions import make_episode

FIXED = EpisodeSettings(charge_planning_time="fixed")


@pytest.fixture(scope="module")
def recorded() -> tuple[list[PlanningRequest], EpisodeTrace]:
    """Condition 3 (a box riding the belt): the requests and the trace of one deterministic episode."""
    requests: list[PlanningRequest] = []
    trace = EpisodeTrace(rate_hz=30.0)
    run_episode(make_episode(3, "sugar_box", 2), "full", settings=FIXED, trace=trace, requests=requests)
    return requests, trace


def _same_tree(a, b) -> None:
    if isinstance(a, dict):
        assert a.keys() == b.keys()
        for key in a:
            _same_tree(a[key], b[key])
    elif isinstance(a, (list, tuple)):
        assert len(a) == len(b)
        for x, y in zip(a, b, strict=True):
            _same_tree(x, y)
    elif isinstance(a, np.ndarray):
        np.testing.assert_array_equal(a, b)
    else:
        assert a == b


def test_every_planner_request_of_the_loop_is_recorded(recorded) -> None:
    requests, trace = recorded
    assert len(requests) >= 1
    assert [r.index for r in requests] == sorted(r.index for r in requests)
    first = requests[0]
    assert first.condition == 3 and first.object_name == "sugar_box" and first.calls == "all"
    assert first.t_start > first.t_request
    assert {b.kind for b in first.boxes} == {"belt"}  # the box riding the belt
    assert len(first.obstacles) == 3  # the belt slab, the target, the box
    assert first.obstacles[1].ignore_gripper is False and first.obstacles[1].gripper_clearance_m == 0.005
    assert first.T_OP.shape == (len(first.pregrasp_index), 4, 4)
    assert first.planner_settings["time_budget_s"] == 0.0  # the deterministic mode
    assert len(trace.plans) >= 1


def test_a_corpus_file_reads_back_bit_for_bit(recorded, tmp_path) -> None:
    requests, _ = recorded
    requests = [*requests, dataclasses.replace(requests[-1], latest_arrival=requests[-1].t_start + 1.25)]
    path = save_requests(tmp_path / "corpus.npz", requests, {"made_by": "test"})
    back, info = load_requests(path)
    assert info == {"made_by": "test"}
    assert len(back) == len(requests)
    for a, b in zip(requests, back, strict=True):
        _same_tree(a.to_tree(), b.to_tree())
        assert a.latest_arrival == b.latest_arrival
        times = np.linspace(a.t_start - 1.0, a.t_start + 5.0, 13)
        np.testing.assert_array_equal(a.target_motion.position(times), b.target_motion.position(times))
        np.testing.assert_array_equal(a.target_pose(a.t_start + 0.7), b.target_pose(b.t_start + 0.7))


def test_a_damaged_or_foreign_file_is_refused_by_name(tmp_path) -> None:
    with pytest.raises(ValueError, match="not a readable request corpus"):
        load_requests(tmp_path / "missing.npz")
    foreign = tmp_path / "foreign.npz"
    np.savez(foreign, header=np.array(json.dumps({"format": "other"})), data=np.zeros(1))
    with pytest.raises(ValueError, match=f"not a {CORPUS_FORMAT} file"):
        load_requests(foreign)
    future = tmp_path / "future.npz"
    np.savez(future, header=np.array(json.dumps({"format": CORPUS_FORMAT, "version": 99})), data=np.zeros(1))
    with pytest.raises(ValueError, match="version 99"):
        load_requests(future)
    outside = tmp_path / "outside.npz"
    header = {"format": CORPUS_FORMAT, "version": 1, "requests": [{"start": {"@": 5, "shape": [3, 6]}}]}
    np.savez(outside, header=np.array(json.dumps(header)), data=np.zeros(4))
    with pytest.raises(ValueError, match="outside the data"):
        load_requests(outside)


def test_replaying_the_first_request_gives_the_loops_trajectory(recorded, robot) -> None:
    requests, trace = recorded
    request = requests[0]
    planner = Planner(robot, PlannerSettings(**request.planner_settings))
    name = request.object_name
    outcome = replay_request(
        request,
        planner,
        robot,
        TrajectoryVerifier(robot),
        PregraspFilter(load_pregrasps(name), obj=load_object(name)),
    )
    assert outcome.filter_matches  # the filter ranks the recorded pregrasps again
    assert outcome.success and not outcome.false_feasible
    assert outcome.loop_ms >= outcome.call_ms > 0.0
    # the trajectory the loop executed first (deterministic mode: the replay is bit-identical)
    first_plan = trace.plans[0]
    chosen = outcome.trajectory
    assert chosen.t_end == pytest.approx(first_plan.times_s[-1], abs=1e-12)
    np.testing.assert_allclose(chosen.sample(first_plan.times_s)[0], first_plan.q, atol=1e-12)


def test_toppra_times_a_path_no_slower_than_its_own_timing(recorded, robot) -> None:
    requests, _ = recorded
    request = requests[0]
    planner = Planner(robot, PlannerSettings(**request.planner_settings))
    result = planner.plan(
        request.q,
        request.t_start,
        request.target_motion,
        request.target_pose(request.t_start)[:3, :3],
        request.T_OP,
        request.obstacles,
        request.qd,
        request.qdd,
    )
    trajectory = result.trajectory
    s = planner.settings
    v, a = s.limit_tolerance * s.max_velocity, s.limit_tolerance * s.max_acceleration
    fastest = toppra_duration(trajectory, [v] * 6, [a] * 6)
    # the trajectory keeps these limits (validation), so the time-optimal timing of its path is no
    # longer, and shorter still with twice the limits
    assert 0.0 < fastest <= trajectory.duration * 1.001
    faster = toppra_duration(trajectory, [2 * v] * 6, [4 * a] * 6)
    assert faster < 0.8 * fastest


def test_the_grasp_stage_check_equals_its_per_sample_definition(recorded, robot) -> None:
    """grasp_stage_poses (vectorized) is cartesian_goal at every time, and first_hit_along (C++) is
    IK nearest the last solution plus the OBB test, sample by sample."""
    from seqspa.framework.grasp_stages import cartesian_goal, grasp_stage_hit, grasp_stage_poses

    requests, _ = recorded
    request = requests[0]
    timing = request.timing
    planner = Planner(robot, PlannerSettings(**request.planner_settings))
    t_end = request.t_start + 2.0
    t_close_end = t_end + timing.approach_time_s + timing.close_time_s
    for plan in request.grasp_plans()[:3]:
        times, poses = grasp_stage_poses(request.target_poses, plan, t_end, timing)
        lift_start = request.target_pose(t_close_end) @ plan.T_OG
        for t, pose in zip(times, poses, strict=True):
            elapsed = t - t_end
            if elapsed < timing.approach_time_s:
                stage, into = "approach", elapsed
            elif t < t_close_end:
                stage, into = "close", elapsed - timing.approach_time_s
            else:
                stage, into = "lift", t - t_close_end
            expected = cartesian_goal(stage, into, request.target_pose(t), plan, lift_start, timing)
            np.testing.assert_allclose(pose, expected, atol=1e-12)
    # the hit time against the per-sample loop, with a box placed where the lift passes
    plan = request.grasp_plans()[0]
    times, poses = grasp_stage_poses(request.target_poses, plan, t_end, timing)
    q = robot.ik_nearest(poses[0], seed=request.q)
    assert q is not None
    lift_top = poses[-1][:3, 3]
    box = Obstacle.box(lift_top + [0.0, 0.0, 0.05], [0.05, 0.05, 0.05])
    for obstacles, margin in (([box], 0.0), ([box], 0.02), (list(request.box_obstacles()), 0.01)):
        expected, seed = math.inf, q
        for t, pose in zip(times, poses, strict=True):
            solution = robot.ik_nearest(pose, seed=seed)
            if solution is None:
                continue
            seed = solution
            if planner.in_collision(seed, t, obstacles, margin):
                expected = t
                break
        got = grasp_stage_hit(planner, request.target_poses, plan, t_end, q, obstacles, margin, timing)
        assert got == expected
    assert grasp_stage_hit(planner, request.target_poses, plan, t_end, q, [box], 0.0, timing) < math.inf
