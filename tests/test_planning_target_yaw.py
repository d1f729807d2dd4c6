"""The target's whole predicted pose in the C++ planner (issue 19, item 1): the C++ motion evaluates
the Python ``Motion`` (position, velocity, yaw), and a turning target's pregrasp is met where the
prediction puts it, with the tool moving and turning with the object."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from seqspa.bench.scenes import make_scene
from seqspa.framework.perception import predicted_pose
from seqspa.planning import Planner, PlannerSettings
from seqspa.planning.obstacles import body_motion
from seqspa.prediction.motion import Motion
from seqspa.se3 import yaw_of

SETTINGS = PlannerSettings(time_budget_s=0.0)  # deterministic


def _random_motion(rng: np.random.Generator) -> Motion:
    degree = int(rng.integers(1, 8))
    points = rng.uniform(-1.0, 1.0, (degree + 1, 3))
    t_start = float(rng.uniform(-5.0, 5.0))
    yaw = float(rng.uniform(-4.0, 4.0)) if rng.random() < 0.8 else None
    return Motion(
        points,
        t_start,
        float(rng.uniform(0.2, 3.0)),
        t_start + float(rng.uniform(0.0, 1.0)),
        yaw_ref=yaw,
        yaw_rate=float(rng.uniform(-1.0, 1.0)) if yaw is not None else 0.0,
    )


def test_the_cpp_motion_evaluates_the_python_motion() -> None:
    """Position, velocity and yaw at random times (inside the curve, on the head and on the tail)."""
    rng = np.random.default_rng(19)
    for _ in range(200):
        motion = _random_motion(rng)
        core = body_motion(motion)
        assert core.has_yaw == (motion.yaw_ref is not None)
        for t in motion.t_start + rng.uniform(-2.0, motion.duration + 2.0, 5):
            np.testing.assert_allclose(core.position(t), motion.position(t), rtol=0, atol=1e-12)
            np.testing.assert_allclose(core.velocity(t), motion.velocity(t), rtol=0, atol=1e-12)
            if motion.yaw_ref is not None:
                assert core.yaw(t) == pytest.approx(float(motion.yaw(t)), abs=1e-12)
                assert core.yaw_rate == motion.yaw_rate


def _turning_scene(yaw_rate: float):
    scene = make_scene(3, n_obstacles=0)
    observed = scene.target_rotation
    motion = dataclasses.replace(
        scene.target_motion, yaw_ref=yaw_of(observed), yaw_rate=yaw_rate, t_observed=scene.t_now
    )
    return scene, motion, observed


@pytest.mark.parametrize("yaw_rate", [0.3, -0.5])
def test_a_turning_targets_pregrasp_is_met_at_its_predicted_pose(robot, yaw_rate) -> None:
    scene, motion, observed = _turning_scene(yaw_rate)
    planner = Planner(robot, SETTINGS)
    result = planner.plan(scene.q_start, scene.t_now, motion, observed, scene.pregrasps, scene.obstacles)
    found = [c for c in result.candidates if c.status != "no_intersection"]
    assert found, "the scene must have a meeting"
    omega = np.array([0.0, 0.0, yaw_rate])
    for c in found:
        X_O = predicted_pose(motion, observed, c.arrival_time)
        expected = X_O @ scene.pregrasps[c.pregrasp_index]
        np.testing.assert_allclose(c.pregrasp_pose, expected, rtol=0, atol=1e-9)
        lever = expected[:3, 3] - X_O[:3, 3]
        np.testing.assert_allclose(
            c.pregrasp_velocity, motion.velocity(c.arrival_time) + np.cross(omega, lever), atol=1e-12
        )
    best = result.candidates[result.best]
    assert best.status == "ok"
    # the arrival turns with the object: the tool's angular velocity about z at the end is the yaw rate
    q_end, qd_end, _ = best.trajectory.sample(best.trajectory.t_end)
    twist = robot.jacobian(q_end) @ qd_end
    assert twist[5] == pytest.approx(yaw_rate, abs=0.02)
    np.testing.assert_allclose(twist[3:5], 0.0, atol=0.02)


def test_without_yaw_the_rotation_is_held(robot) -> None:
    """A motion without yaw (and one with yaw rate 0) plans exactly as before: the same meeting poses."""
    scene, motion, observed = _turning_scene(0.0)
    planner = Planner(robot, SETTINGS)
    held = planner.plan(
        scene.q_start, scene.t_now, scene.target_motion, observed, scene.pregrasps, scene.obstacles
    )
    still = planner.plan(scene.q_start, scene.t_now, motion, observed, scene.pregrasps, scene.obstacles)
    for a, b in zip(held.candidates, still.candidates, strict=True):
        assert a.status == b.status
        np.testing.assert_array_equal(a.pregrasp_pose, b.pregrasp_pose)
        if a.status != "no_intersection":
            np.testing.assert_allclose(
                a.pregrasp_pose[:3, :3], observed @ scene.pregrasps[a.pregrasp_index][:3, :3]
            )


def test_a_static_target_met_with_its_measured_velocity_does_not_turn(robot) -> None:
    """The no-prediction case (target_velocity given): the target is held at its current pose."""
    scene, motion, observed = _turning_scene(0.4)
    planner = Planner(robot, SETTINGS)
    result = planner.plan(
        scene.q_start,
        scene.t_now,
        motion,
        observed,
        scene.pregrasps,
        scene.obstacles,
        target_velocity=np.zeros(3),
    )
    for c in result.candidates:
        if c.status != "no_intersection":
            np.testing.assert_allclose(
                c.pregrasp_pose[:3, :3], observed @ scene.pregrasps[c.pregrasp_index][:3, :3], atol=1e-12
            )


def test_a_non_finite_yaw_is_refused() -> None:
    from seqspa import _core

    with pytest.raises(ValueError, match="yaw"):
        _core.BodyMotion(np.zeros((2, 3)), 0.0, 1.0, yaw_ref=math.nan)


@pytest.mark.parametrize(
    ("n_observations", "yaw_rate", "kept"),
    [(10, 0.10, False), (22, 0.03, False), (22, -0.2, True), (20, 0.04, True), (19, 0.5, False)],
)
def test_the_loop_turns_the_pregrasps_only_with_a_significant_yaw_rate(
    n_observations, yaw_rate, kept
) -> None:
    from seqspa.framework.methods import MethodConfig
    from seqspa.framework.perception import planning_motion

    config = MethodConfig("full")
    motion = dataclasses.replace(
        _turning_scene(yaw_rate)[1], n_observations=n_observations
    )  # a fitted yaw rate, of so many observations
    given = planning_motion(motion, config.planning_yaw_min_observations, config.planning_yaw_rate_min_radps)
    assert given.yaw_rate == (yaw_rate if kept else 0.0)
    assert given.yaw_ref == motion.yaw_ref
    np.testing.assert_array_equal(given.control_points, motion.control_points)
    no_yaw = _turning_scene(0.0)[0].target_motion
    assert planning_motion(no_yaw, 20, 0.04) is no_yaw


def test_the_corpus_replay_gates_the_recorded_yaw_like_the_loop() -> None:
    from seqspa.bench.corpus import default_corpus
    from seqspa.bench.corpus_replay import gated_yaw
    from seqspa.framework.requests import load_requests

    requests, _ = load_requests(default_corpus())
    still = [r for r in requests if r.condition == 1]
    assert all(gated_yaw(r).target_motion.yaw_rate == 0.0 for r in still)
    turning = [gated_yaw(r) for r in requests if r.condition == 7]
    assert sum(r.target_motion.yaw_rate != 0.0 for r in turning) > 0.8 * len(turning)
    assert all(gated_yaw(r) is r for r in turning)  # idempotent
