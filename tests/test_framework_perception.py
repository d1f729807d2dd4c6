"""What the loop plans to: the target's Motion under each method's ``prediction`` (issue 16's ablation).

``no_prediction`` plans to the target at rest at its latest observation (METHOD 7.3's static case),
``constant_velocity`` to that observation moved on at the low-passed finite-difference velocity; the
Cartesian stages follow the moving target either way.
"""

from __future__ import annotations

import numpy as np
import pytest

from seqspa.framework import EpisodeSettings, EpisodeTrace, MethodConfig, get_method, run_episode
from seqspa.framework.methods import ABLATION_METHODS, METHODS
from seqspa.framework.perception import PREDICTIONS, Perception
from seqspa.framework.requests import PlanningRequest
from seqspa.se3 import rot_z
from seqspa.sim.conditions import make_episode
from seqspa.sim.observations import Observation

SHORT = EpisodeSettings(charge_planning_time="fixed", time_limit_s=0.6)  # a few controller cycles, s
VELOCITY = np.array([0.08, -0.02, 0.0])  # the scripted target's velocity, m/s


def _seen(prediction: str, n: int = 4) -> Perception:
    """A perception fed n observations, 0.05 s apart, of a target moving at VELOCITY."""
    perception = Perception(prediction)
    for k in range(n):
        stamp = 0.05 * k
        position = np.array([0.1, 0.45, 0.05]) + VELOCITY * stamp
        perception.update(
            [Observation("target", "target", k, stamp, stamp, position, rot_z(0.3), np.ones(3))]
        )
    return perception


def test_without_prediction_the_target_rests_at_its_latest_observation() -> None:
    perception = _seen("none")
    latest = perception.latest["target"]
    motion = perception.motion("target", 0.2)
    for t in (latest.stamp_s, 0.3, 1.0, 3.0):
        np.testing.assert_array_equal(motion.velocity(t), np.zeros(3))
        np.testing.assert_allclose(motion.position(t), latest.position, atol=1e-12)
    np.testing.assert_allclose(perception.target_pose(1.0)[:3, 3], latest.position, atol=1e-12)
    # the gripper still follows the moving target (METHOD 11.2): finite-difference velocity
    np.testing.assert_allclose(perception.target_twist(1.0)[:3], VELOCITY, atol=1e-9)
    moved = perception.tracked_pose(1.0)[:3, 3]
    np.testing.assert_allclose(moved, latest.position + VELOCITY * (1.0 - latest.stamp_s), atol=1e-9)
    assert perception.target_ready() and not perception.use_prediction


def test_constant_velocity_moves_the_latest_observation_on_at_the_measured_velocity() -> None:
    perception = _seen("constant_velocity")
    latest = perception.latest["target"]
    motion = perception.motion("target", 0.2)
    assert motion.source == "constant_velocity"
    np.testing.assert_allclose(motion.velocity(0.5), VELOCITY, atol=1e-9)
    np.testing.assert_allclose(motion.position(latest.stamp_s), latest.position, atol=1e-12)
    np.testing.assert_allclose(perception.tracked_pose(0.7), perception.target_pose(0.7), atol=1e-12)


def test_a_first_observation_is_at_rest_and_an_unknown_model_is_refused() -> None:
    for prediction in PREDICTIONS:
        np.testing.assert_array_equal(_seen(prediction, n=1).motion("target", 0.0).velocity(0.5), np.zeros(3))
    with pytest.raises(ValueError, match="prediction"):
        Perception("kalman")


def test_the_registry_names_the_ablation_and_its_constant_velocity_variant() -> None:
    assert (
        get_method("no_prediction").prediction == get_method("no_prediction_one_grasp").prediction == "none"
    )
    assert set(ABLATION_METHODS) <= set(METHODS)
    for name, rate in (("constant_velocity", 50.0), ("constant_velocity_one_grasp", 100.0)):
        config = get_method(name)
        assert config.prediction == "constant_velocity" and config.control_rate_hz == rate
        assert not config.use_prediction and config.controller is None
    assert get_method("full").use_prediction and get_method("ompl_toppra").use_prediction
    assert get_method("ruckig").prediction == get_method("pbvs").prediction == "constant_velocity"
    with pytest.raises(ValueError, match="prediction must be one of"):
        MethodConfig("bad", prediction="kalman")
    with pytest.raises(ValueError, match="control_rate_hz must be set"):
        MethodConfig("bad", prediction="none")


def _episode(method: str) -> tuple[list[PlanningRequest], EpisodeTrace]:
    requests: list[PlanningRequest] = []
    trace = EpisodeTrace(rate_hz=10.0, record_inputs=True)
    run_episode(make_episode(1, "tomato_soup_can", 3), method, settings=SHORT, trace=trace, requests=requests)
    return requests, trace


def _target_observations(trace: EpisodeTrace) -> dict[float, Observation]:
    assert trace.inputs is not None
    return {o.stamp_s: o for poll in trace.inputs.polls for o in poll if o.name == "target"}


def _latest_before(seen: dict[float, Observation], t: float) -> Observation:
    """The newest observation available at t (s)."""
    return max((o for o in seen.values() if o.available_s <= t + 1e-12), key=lambda o: o.stamp_s)


def test_no_prediction_hands_the_planner_the_latest_observation_at_rest() -> None:
    """...met with the measured velocity (METHOD 7.3: the planner's target_velocity), which the
    recorded request keeps; the other models leave it to the Motion."""
    requests, trace = _episode("no_prediction_one_grasp")
    seen = _target_observations(trace)
    assert len(requests) >= 10
    for request in requests:
        latest = _latest_before(seen, request.t_request)
        motion = request.target_motion
        assert motion.t_observed == latest.stamp_s
        for t in (request.t_start, request.t_start + 1.0):
            np.testing.assert_array_equal(motion.velocity(t), np.zeros(3))
            np.testing.assert_allclose(motion.position(t), latest.position, atol=1e-12)
        assert request.target_velocity is not None and request.target_velocity.shape == (3,)
    assert np.linalg.norm(requests[-1].target_velocity) > 0.01  # the belt moves it
    np.testing.assert_allclose(_seen("none").meeting_velocity(), VELOCITY, atol=1e-9)
    assert (
        _seen("bezier").meeting_velocity() is None and _seen("constant_velocity").meeting_velocity() is None
    )


def test_constant_velocity_hands_the_planner_the_observed_velocity() -> None:
    requests, trace = _episode("constant_velocity_one_grasp")
    seen = _target_observations(trace)
    stamps = sorted(seen)
    velocity: dict[float, np.ndarray] = {}  # the low-passed finite difference, as perception keeps it
    for before, after in zip(stamps, stamps[1:], strict=False):
        v = (seen[after].position - seen[before].position) / (after - before)
        v[2] = 0.0
        velocity[after] = v if before not in velocity else 0.5 * v + 0.5 * velocity[before]
    spec = make_episode(1, "tomato_soup_can", 3)
    moving = [r for r in requests if r.target_motion.t_observed in velocity]
    assert len(moving) >= 10
    for request in moving:
        motion = request.target_motion
        latest = _latest_before(seen, request.t_request)
        assert motion.t_observed == latest.stamp_s
        np.testing.assert_allclose(motion.velocity(request.t_start), velocity[latest.stamp_s], atol=1e-9)
        np.testing.assert_allclose(motion.position(latest.stamp_s), latest.position, atol=1e-12)
    # the measured velocity is the belt's, give or take the camera noise
    assert abs(moving[-1].target_motion.velocity(0.0)[0] - spec.profile.speed(0.0)) < 0.05


def test_a_static_box_observed_far_off_once_stays_where_it_was_and_a_real_move_is_taken() -> None:
    """The gate keeps one far-off frame of a static box out (the planner would avoid a box that is
    not there); five in a row are a box that really moved."""
    perception = Perception("bezier")
    box, moved = np.array([0.3, 0.2, 0.4]), np.array([0.8, 0.2, 0.4])

    def see(frame: int, position) -> None:
        stamp = 0.05 * frame
        perception.update(
            [Observation("static_0", "static", frame, stamp, stamp, position, np.eye(3), np.ones(3))]
        )

    for frame in range(4):
        see(frame, box)
    see(4, moved)
    assert np.allclose(perception.obstacles(0.2)[0][4].position(0.2), box) and perception.rejected == 1
    see(5, box + 0.001)  # back: accepted
    assert np.allclose(perception.latest["static_0"].position, box + 0.001)
    for frame in range(6, 11):
        see(frame, moved)
    assert np.allclose(perception.latest["static_0"].position, moved) and perception.rejected == 5


def test_a_moving_box_not_predicted_yet_moves_on_at_its_measured_velocity() -> None:
    """Before its predictor is ready (a first frame, or frames again after a gap) a belt box is not
    handed to the planner at rest: it moves on at the finite-difference velocity."""
    perception = Perception("bezier")
    velocity = np.array([0.1, 0.0, 0.0])
    for frame in range(2):
        stamp = 0.05 * frame
        position = np.array([0.0, 0.45, 0.05]) + velocity * stamp
        perception.update(
            [Observation("belt_0", "belt", frame, stamp, stamp, position, np.eye(3), np.ones(3))]
        )
    assert perception.predictors["belt_0"].motion is None  # not ready after two frames
    motion = perception.obstacles(0.05)[0][4]
    np.testing.assert_allclose(motion.position(1.05), [0.1 * 1.05, 0.45, 0.05], atol=1e-9)


def test_the_multi_model_predictor_is_selected_by_name() -> None:
    from seqspa.framework.perception import DEFAULT_PREDICTOR, PREDICTORS
    from seqspa.prediction import BezierPredictor, MultiModelPredictor

    assert DEFAULT_PREDICTOR == "multi_model" and "bezier" in PREDICTORS
    assert MethodConfig().predictor == DEFAULT_PREDICTOR
    perception = Perception("bezier", "multi_model")
    for k in range(30):  # 1.5 s of a target moving at VELOCITY, and a moving box
        stamp = 0.05 * k
        position = np.array([0.1, 0.45, 0.05]) + VELOCITY * stamp
        perception.update(
            [
                Observation("target", "target", k, stamp, stamp, position, rot_z(0.3), np.ones(3)),
                Observation("belt_0", "belt", k, stamp, stamp, position + 0.2, rot_z(0.0), np.ones(3)),
            ]
        )
    assert isinstance(perception.predictors["target"], MultiModelPredictor)
    assert isinstance(perception.predictors["belt_0"], MultiModelPredictor)
    motion = perception.motion("target", 1.45)
    assert motion.source.startswith("multi_model_")
    np.testing.assert_allclose(motion.velocity(1.6), VELOCITY, atol=0.01)
    assert isinstance(Perception("bezier", "bezier")._make(), BezierPredictor)
    assert isinstance(Perception("bezier")._make(), MultiModelPredictor)  # the default
    with pytest.raises(ValueError, match="predictor"):
        Perception("bezier", "oracle")
    with pytest.raises(ValueError, match="predictor"):
        MethodConfig(predictor="oracle")
