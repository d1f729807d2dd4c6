"""Baselines (issue 7): OMPL RRT-Connect + toppra, ruckig reactive, PBVS."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from baselines import (
    OMPL_TOPPRA_STATUSES,
    OmplToppraPlanner,
    OmplToppraSettings,
    PathTrajectory,
    Pbvs,
    RuckigReactive,
)
from baselines.common import pose_error
from seqspa.bench.planner import plan_scene, verified
from seqspa.bench.scenes import make_scene
from seqspa.planning import Obstacle
from seqspa.planning.verify import TrajectoryVerifier
from seqspa.robot import HOME_Q, Robot

SCENES = (0, 1, 5)  # no obstacle beyond belt/target, three mixed, two static + one external


@pytest.fixture(scope="module")
def robot() -> Robot:
    return Robot()


@pytest.fixture(scope="module")
def planner(robot: Robot) -> OmplToppraPlanner:
    return OmplToppraPlanner(robot)


@pytest.fixture(scope="module")
def verifier(robot: Robot) -> TrajectoryVerifier:
    return TrajectoryVerifier(robot)


@pytest.fixture(scope="module")
def results(planner: OmplToppraPlanner) -> dict:
    return {seed: plan_scene(planner, make_scene(seed)) for seed in SCENES}


@pytest.mark.parametrize("seed", SCENES)
def test_claimed_success_is_accepted_by_the_independent_verifier(seed, results, verifier) -> None:
    scene = make_scene(seed)
    result = results[seed]
    assert all(c.status in OMPL_TOPPRA_STATUSES for c in result.candidates)
    assert result.best is not None, [c.status for c in result.candidates]
    best = result.candidates[result.best]
    assert best.feasible and isinstance(best.trajectory, PathTrajectory)
    assert best.trajectory.t_start == pytest.approx(scene.t_now)
    assert best.trajectory.t_end == pytest.approx(best.arrival_time, abs=1e-9)
    assert verified(verifier, scene, best)
    # the earliest feasible arrival wins (ties within the selection window go to the lower index)
    earliest = min(c.arrival_time for c in result.candidates if c.feasible)
    assert best.arrival_time <= earliest + OmplToppraSettings().selection_window_s


def test_every_ok_candidate_of_one_scene_verifies(results, verifier) -> None:
    scene = make_scene(1)
    feasible = [c for c in results[1].candidates if c.feasible]
    assert feasible
    for candidate in feasible[:3]:
        assert verified(verifier, scene, candidate)


def test_toppra_respects_the_limits_at_fine_sampling(results, robot) -> None:
    limits = robot.limits
    for result in results.values():
        for c in result.candidates:
            if not c.feasible:
                continue
            traj = c.trajectory
            q, qd, qdd = traj.sample(np.linspace(traj.t_start, traj.t_end, 20001))
            assert np.all(np.abs(qd) <= limits.velocity)
            assert np.all(np.abs(qdd) <= limits.acceleration)
            assert np.all((q >= limits.lower) & (q <= limits.upper))
            # ends: exactly the goal state (position and the target-following velocity)
            np.testing.assert_allclose(q[-1], c.q_goal, atol=1e-9)
            np.testing.assert_allclose(qd[-1], c.qd_goal, atol=1e-3)
            np.testing.assert_allclose(qd[0], np.zeros(6), atol=1e-9)


def test_samples_are_consistent_derivatives(results) -> None:
    c = next(c for c in results[0].candidates if c.feasible)
    traj = c.trajectory
    t = np.linspace(traj.t_start + 0.01, traj.t_end - 0.01, 400)
    h = 1e-6
    q_plus, qd_plus, _ = traj.sample(t + h)
    q_minus, qd_minus, _ = traj.sample(t - h)
    _, qd, qdd = traj.sample(t)
    np.testing.assert_allclose((q_plus - q_minus) / (2 * h), qd, atol=1e-5)
    interior = np.ones(t.size, bool)  # sdd jumps at grid points: skip samples next to one
    interior &= np.abs((qd_plus - qd_minus) / (2 * h) - qdd).max(axis=1) < 1e-3
    assert interior.mean() > 0.9
    q_scalar, _, _ = traj.sample(float(t[3]))
    assert q_scalar.shape == (6,)


def test_same_seed_gives_the_identical_trajectory(robot) -> None:
    # scene 11 needs RRT-Connect (direct segments collide), so the seed matters
    scene, other = make_scene(11), make_scene(1)
    settings = OmplToppraSettings(seed=7)
    runs = []
    for _ in range(2):
        planner = OmplToppraPlanner(robot, settings)
        result = planner.plan(
            scene.q_start,
            0.0,
            scene.target_motion,
            scene.target_rotation,
            scene.pregrasps[:4],
            scene.obstacles,
        )
        OmplToppraPlanner(robot, OmplToppraSettings(seed=3)).plan(  # other OMPL use in between
            other.q_start,
            0.0,
            other.target_motion,
            other.target_rotation,
            other.pregrasps[:2],
            other.obstacles,
        )
        runs.append(result)
    sampled = 0
    for a, b in zip(*(r.candidates for r in runs), strict=True):
        assert a.status == b.status and a.iterations == b.iterations and a.evaluations == b.evaluations
        if a.trajectory is not None:
            t = np.linspace(a.trajectory.t_start, a.trajectory.t_end, 500)
            for x, y in zip(a.trajectory.sample(t), b.trajectory.sample(t), strict=True):
                np.testing.assert_array_equal(x, y)
            sampled += 1
    assert sampled > 0
    assert any(c.iterations > 0 for c in runs[0].candidates)  # RRT-Connect itself ran


def test_goal_in_collision_is_a_clear_failure(planner, results) -> None:
    scene = make_scene(0)
    # a beam along the belt through the first two pregrasps: the gripper meets it at every meeting time
    # (the intersection search looks for a clear meeting time, so a post at one would be avoided)
    centre = np.mean([c.pregrasp_pose[:3, 3] for c in results[0].candidates[:2]], axis=0)
    posts = [Obstacle.box([0.0, centre[1], centre[2]], [1.5, 0.08, 0.06])]
    result = planner.plan(
        scene.q_start,
        scene.t_now,
        scene.target_motion,
        scene.target_rotation,
        scene.pregrasps[:2],
        (*scene.obstacles, *posts),
    )
    assert result.best is None and result.trajectory is None
    # seqspa's intersection search already drops colliding meeting points; what gets past it is
    # caught by the baseline's own goal check
    assert {c.status for c in result.candidates} <= {"no_intersection", "goal_in_collision"}
    assert all(c.trajectory is None for c in result.candidates)


def test_exhausted_rrt_connect_is_no_path(robot) -> None:
    scene = make_scene(11)  # most direct segments collide here
    result = OmplToppraPlanner(robot, OmplToppraSettings(max_iterations=1)).plan(
        scene.q_start, 0.0, scene.target_motion, scene.target_rotation, scene.pregrasps[:4], scene.obstacles
    )
    statuses = [c.status for c in result.candidates]
    assert "no_path" in statuses
    assert all(c.trajectory is None for c in result.candidates if c.status == "no_path")


def test_unreachable_target_is_no_intersection(planner) -> None:
    scene = make_scene(0)
    far = dataclasses.replace(
        scene.target_motion,
        control_points=np.asarray(scene.target_motion.control_points) + np.array([5.0, 5.0, 0.0]),
    )
    result = planner.plan(scene.q_start, scene.t_now, far, scene.target_rotation, scene.pregrasps[:2])
    assert result.best is None
    assert {c.status for c in result.candidates} == {"no_intersection"}


def test_invalid_settings_and_start_raise(robot) -> None:
    with pytest.raises(ValueError, match="max_iterations"):
        OmplToppraSettings(max_iterations=0)
    with pytest.raises(ValueError, match="velocity_scale"):
        OmplToppraSettings(velocity_scale=1.5)
    scene = make_scene(0)
    with pytest.raises(ValueError, match="q"):
        OmplToppraPlanner(robot).plan(
            np.full(6, 9.0), 0.0, scene.target_motion, scene.target_rotation, scene.pregrasps[:1]
        )


def test_a_path_past_a_position_limit_is_a_limit_violation(planner, robot) -> None:
    """A start at the shoulder's upper limit (where the Cartesian tracker stops a joint) whose
    spline bulges past it: no timing can help, so the answer is a limit violation, not toppra
    limits scaled to zero (which raised ValueError in condition 7 of the campaign)."""
    upper = robot.limits.upper[0]
    waypoints = np.array([HOME_Q, HOME_Q, HOME_Q])
    waypoints[:, 0] = [upper - 0.3, upper, upper - 0.1]
    waypoints[:, 1] += [0.0, 0.3, 0.35]
    qd0 = np.array([0.5, 0, 0, 0, 0, 0])
    assert planner._parameterize(waypoints, qd0, np.zeros(6), 2.0, 0.0) == (None, "limit_violation")


def test_moving_start_state_is_matched(planner, robot) -> None:
    scene = make_scene(2)
    goal = next(c for c in plan_scene(planner, scene).candidates if c.feasible)
    qd0 = 0.2 * (goal.q_goal - scene.q_start) / np.linalg.norm(goal.q_goal - scene.q_start)
    qd0 = qd0 + np.array([0.0, 0.0, 0.0, 0.0, 0.05, 0.0])
    result = planner.plan(
        scene.q_start,
        0.0,
        scene.target_motion,
        scene.target_rotation,
        scene.pregrasps[:3],
        scene.obstacles,
        qd0,
    )
    assert result.best is not None
    _, qd, _ = result.trajectory.sample(0.0)
    np.testing.assert_allclose(qd, qd0, atol=1e-6)


# -- reactive controllers ----------------------------------------------------------------------------


def _moving_goal(robot: Robot):
    q_goal = HOME_Q + np.array([0.5, 0.25, -0.3, 0.1, 0.2, 0.4])
    X0 = robot.fk(q_goal)
    velocity = np.array([0.0, -0.08, 0.0])  # stays well inside the workspace

    def goal(t: float):
        X = X0.copy()
        X[:3, 3] += velocity * t
        return X, np.concatenate([velocity, np.zeros(3)])

    return goal


def _run(controller, robot: Robot, seconds: float, dt: float = 0.01):
    goal = _moving_goal(robot)
    q, qd = HOME_Q.copy(), np.zeros(6)
    controller.reset(q, qd)
    qs, qds, reached = [q], [qd], None
    for k in range(int(round(seconds / dt))):
        t = k * dt
        X, twist = goal(t)
        q, qd = controller.command(t, q, qd, X, twist, dt)  # perfect tracking: measured = commanded
        qs.append(q)
        qds.append(qd)
        if reached is None and controller.at_goal(q, qd, *goal(t + dt)):
            reached = t + dt
    return np.array(qs), np.array(qds), reached, goal(seconds)


def test_ruckig_converges_to_a_moving_goal_within_its_limits(robot) -> None:
    controller = RuckigReactive(robot)
    dt = 0.01
    qs, qds, reached, (X_end, twist_end) = _run(controller, robot, 4.0, dt)
    assert reached is not None and reached < 3.0
    position, angle = pose_error(robot, qs[-1], X_end)
    assert position < 2e-3 and angle < 1e-2
    assert controller.at_goal(qs[-1], qds[-1], X_end, twist_end)
    # finite differences of the commands respect velocity, acceleration and jerk limits
    tol = 1.0 + 1e-6
    assert np.all(np.abs(np.diff(qs, axis=0) / dt) <= controller.max_velocity * tol)
    acceleration = np.diff(qds, axis=0) / dt
    assert np.all(np.abs(acceleration) <= controller.max_acceleration * tol)
    assert np.all(np.abs(np.diff(acceleration, axis=0) / dt) <= controller.max_jerk * tol + 1e-6)


def test_ruckig_holds_when_the_goal_is_unreachable(robot) -> None:
    controller = RuckigReactive(robot)
    controller.reset(HOME_Q, np.zeros(6))
    X = np.eye(4)
    X[:3, 3] = [3.0, 0.0, 0.0]
    q, qd = controller.command(0.0, HOME_Q, np.zeros(6), X, np.zeros(6), 0.01)
    np.testing.assert_allclose(q, HOME_Q)
    np.testing.assert_allclose(qd, np.zeros(6))


def test_pbvs_converges_to_a_moving_pose(robot) -> None:
    controller = Pbvs(robot)
    dt = 0.01
    qs, qds, reached, (X_end, twist_end) = _run(controller, robot, 6.0, dt)
    assert reached is not None
    position, angle = pose_error(robot, qs[-1], X_end)
    assert position < 5e-3 and angle < 1e-2  # feed-forward: no steady lag behind the moving goal
    assert controller.at_goal(qs[-1], qds[-1], X_end, twist_end)
    limits = robot.limits
    assert np.all(np.abs(qds) <= limits.velocity * (1 + 1e-9))
    assert np.all(np.abs(np.diff(qds, axis=0) / dt) <= limits.acceleration * (1 + 1e-6))
    # the commanded TCP speed respects the PBVS caps (0.3 m/s plus nothing)
    speeds = [np.linalg.norm((robot.jacobian(q) @ qd)[:3]) for q, qd in zip(qs[1:], qds[1:], strict=True)]
    assert max(speeds) <= controller.settings.max_linear_speed + 0.02


def test_compare_prints_the_planner_table_side_by_side(capsys, tmp_path) -> None:
    from baselines.compare import main

    assert main(["--scenes", "1", "--json", str(tmp_path / "r.json")]) == 0
    out = capsys.readouterr().out
    assert "OMPL+toppra" in out and "optimizer : OMPL+toppra" in out
    import json

    result = json.loads((tmp_path / "r.json").read_text())
    for key in ("ompl_toppra_ms_median", "ompl_toppra_ms_p90", "ompl_toppra_success_rate"):
        assert np.isfinite(result[key])
    assert result["ompl_toppra_scenes"] == 1
