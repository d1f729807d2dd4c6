"""Tests of the Bezier predictor's fit (METHOD 6.4): exactness, the QP, its constraints, the C++
active-set solver against ProxQP, and the one-call update of every tracked body."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from prediction_helpers import DT, SIGMA, feed, kkt_solve, linear

from seqspa import _core
from seqspa.prediction import (
    BezierPredictor,
    BezierPredictorSettings,
    ObservationGateSettings,
    PredictionStatus,
    build_bezier_qp,
    update_bezier_predictors,
)


def _unconstrained_minimum(qp) -> tuple[np.ndarray, np.ndarray]:
    """The minimum x (n + 1, 3) of the QP without its bounds (H x = -g), and per axis (3,) whether it
    lies strictly inside the bounds (then it is the QP's minimum too)."""
    x = np.linalg.solve(qp.hessian, -qp.gradient)
    cx = qp.ineq_matrix @ x
    return x, ((cx > qp.lower[:, None]) & (cx < qp.upper[:, None])).all(axis=0)


# --------------------------------------------------------------------------------------------------
# Bezier predictor: exactness, QP and constraints
# --------------------------------------------------------------------------------------------------


def test_noise_free_constant_velocity_is_predicted_exactly():
    speed = np.array([0.08, -0.05, 0.01])
    times, positions = linear(speed=speed, n=60)
    predictor = BezierPredictor()
    results = feed(predictor, times, positions)
    assert [r.status for r in results[:9]] == [PredictionStatus.NOT_READY] * 9
    assert all(r.status is PredictionStatus.UPDATED for r in results[9:])
    motion = predictor.motion
    assert motion is not None and motion.source == "bezier"
    for h in (0.0, 0.5, 1.5, 3.0):  # METHOD 14: < 1 mm at +1.5 s; exact in fact, the tail too
        t = times[-1] + h
        truth = positions[0] + speed * (t - times[0])
        assert np.linalg.norm(motion.position(t) - truth) < 1e-6
    np.testing.assert_allclose(motion.velocity(times[-1] + 1.0), speed, atol=1e-6)
    assert motion.horizon_s == pytest.approx(1.5)
    assert motion.n_observations == predictor.settings.queue_size  # the queue is full
    assert motion.residual_m < 1e-6
    assert all(r.prediction_error_m is not None and r.prediction_error_m < 1e-6 for r in results[10:])


def test_qp_equals_the_kkt_solve_when_no_inequality_is_active():
    times, positions = linear(speed=(0.07, 0.02, 0.0), n=45, noise=SIGMA, seed=3)
    predictor = BezierPredictor()
    feed(predictor, times, positions)
    qp = predictor.last_qp
    assert qp is not None
    for axis in range(3):
        ctrl, cx = kkt_solve(qp, axis)
        margin = np.minimum(qp.upper - cx, cx - qp.lower)
        assert np.all(margin > 0.05)  # strictly inside: no active inequality at the KKT point
        np.testing.assert_allclose(predictor.motion.control_points[:, axis], ctrl, atol=1e-8)


def test_a_fit_with_no_active_bound_is_the_closed_form_minimum_and_proxqp_agrees():
    from proxsuite import proxqp

    times, positions = linear(speed=(0.07, 0.02, 0.0), n=45, noise=SIGMA, seed=3)
    predictor = BezierPredictor()
    results = feed(predictor, times, positions)
    assert results[-1].status is PredictionStatus.UPDATED
    assert results[-1].qp_iterations == 0  # no working-set change: H x = -g, strictly inside the bounds
    qp = predictor.last_qp
    x, inside = _unconstrained_minimum(qp)
    assert inside.all()
    for axis in range(3):
        cold = proxqp.dense.QP(6, 0, 9)
        cold.settings.eps_abs = 1e-12
        cold.settings.eps_rel = 0.0
        cold.init(qp.hessian, qp.gradient[:, axis], None, None, qp.ineq_matrix, qp.lower, qp.upper)
        cold.solve()
        np.testing.assert_allclose(x[:, axis], cold.results.x, atol=1e-9)
        np.testing.assert_allclose(
            predictor.motion.control_points[:, axis], cold.results.x + qp.origin[axis], atol=1e-9
        )
    # a fast body drives a bound: the active set changes
    times, positions = linear(speed=(0.5, 0.0, 0.0), n=45, noise=SIGMA, seed=3)
    predictor = BezierPredictor()
    results = feed(predictor, times, positions)
    assert results[-1].qp_iterations > 0
    assert not _unconstrained_minimum(predictor.last_qp)[1][0]


def _proxqp_solve(hessian, g, eq, ineq, lower, upper):
    """ProxQP's answer (x, z) at a 1e-12 tolerance: the reference."""
    from proxsuite import proxqp

    n_eq = eq.shape[0]
    ref = proxqp.dense.QP(hessian.shape[0], n_eq, ineq.shape[0])
    ref.settings.eps_abs = 1e-12
    ref.settings.eps_rel = 0.0
    ref.settings.max_iter = 10_000
    ref.init(hessian, g, eq, np.zeros(n_eq), ineq, lower, upper)
    ref.solve()
    assert ref.results.info.status == proxqp.QPSolverOutput.PROXQP_SOLVED
    return ref.results.x, ref.results.z


@pytest.mark.parametrize("pass_through_newest", [True, False], ids=["equality", "weighted"])
def test_the_cpp_fit_equals_proxqp_on_random_queues(pass_through_newest):
    """The C++ predictor (QP assembly and active-set solve) against ProxQP on the Python-assembled QP
    of the same queue: control points within 1e-8 m, with and without active bounds."""
    rng = np.random.default_rng(21)
    settings = BezierPredictorSettings(
        gate=ObservationGateSettings(outlier_speed_mps=10.0), pass_through_newest=pass_through_newest
    )
    constrained = 0
    for _ in range(60):
        n = settings.queue_size
        times = rng.uniform(0.0, 5.0) + np.cumsum(rng.uniform(0.03, 0.07, n))
        speed = rng.uniform(-0.6, 0.6, 3)  # up to twice v_max
        accel = rng.uniform(-1.5, 1.5, 3) * (rng.random() < 0.5)
        tau = (times - times[0])[:, None]
        positions = rng.uniform(-0.5, 0.5, 3) + speed * tau + 0.5 * accel * tau**2
        positions += rng.normal(0.0, SIGMA, positions.shape)
        predictor = BezierPredictor(settings)
        result = feed(predictor, times, positions)[-1]
        assert result.status is PredictionStatus.UPDATED
        constrained += result.qp_iterations > 0
        qp = build_bezier_qp(times, positions, settings)
        for axis in range(3):
            x, _ = _proxqp_solve(
                qp.hessian, qp.gradient[:, axis], qp.eq_matrix, qp.ineq_matrix, qp.lower, qp.upper
            )
            np.testing.assert_allclose(
                result.motion.control_points[:, axis], x + qp.origin[axis], rtol=0.0, atol=1e-8
            )
    assert constrained > 10  # the bounds were active in a good share of the queues


def test_the_active_set_solver_equals_proxqp_on_random_dense_qps():
    rng = np.random.default_rng(22)
    for trial in range(200):
        n, n_eq, n_in = 6, trial % 2, 9
        m = rng.normal(size=(n, n))
        hessian = m @ m.T + 0.1 * np.eye(n)
        g = 3.0 * rng.normal(size=n)
        eq = rng.normal(size=(n_eq, n))
        ineq = rng.normal(size=(n_in, n))
        lower, upper = -rng.uniform(0.05, 1.0, n_in), rng.uniform(0.05, 1.0, n_in)
        solved, x, y, z, _ = _core.solve_dense_qp(
            hessian, g, eq, np.zeros(n_eq), ineq, lower, upper, np.zeros(n), 1e-12, 200
        )
        assert solved
        x_ref, z_ref = _proxqp_solve(hessian, g, eq, ineq, lower, upper)
        np.testing.assert_allclose(x, x_ref, rtol=0.0, atol=1e-8)
        np.testing.assert_allclose(z, z_ref, rtol=0.0, atol=1e-6)  # the same sign convention
        residual = hessian @ x + g + eq.T @ y + ineq.T @ z
        assert np.abs(residual).max() < 1e-9


def test_the_dense_qp_refuses_bad_input_with_a_value_error():
    eye, none = np.eye(2), np.zeros((0, 2))
    lower, upper = -np.ones(2), np.ones(2)
    with pytest.raises(ValueError, match="positive definite"):
        _core.solve_dense_qp(-eye, np.zeros(2), none, np.zeros(0), eye, lower, upper, np.zeros(2))
    with pytest.raises(ValueError, match="x0 violates"):
        _core.solve_dense_qp(eye, np.zeros(2), none, np.zeros(0), eye, lower, upper, [2.0, 0.0])


@pytest.mark.parametrize("pass_through_newest", [True, False], ids=["equality", "weighted"])
@pytest.mark.parametrize("case", ["fast", "oscillating", "accelerating"])
def test_constraints_hold_at_the_solution(case, pass_through_newest):
    rng = np.random.default_rng(5)
    times = DT * np.arange(60)
    if case == "fast":  # 0.5 m/s > v_max = 0.3 m/s on x
        positions = np.column_stack([0.5 * times, 0.1 * times, np.zeros_like(times)])
    elif case == "oscillating":  # 0.3 m at 0.3 Hz: 0.57 m/s and 1.07 m/s^2 peaks
        positions = np.column_stack(
            [0.3 * np.sin(0.6 * np.pi * times), np.zeros(60), 0.02 * np.cos(np.pi * times)]
        )
    else:  # 2 m/s^2 > a_max
        positions = np.column_stack([times**2, -0.5 * times**2, 0.05 * times])
    positions = positions + rng.normal(0.0, SIGMA, positions.shape)
    settings = BezierPredictorSettings(
        gate=ObservationGateSettings(outlier_speed_mps=10.0), pass_through_newest=pass_through_newest
    )
    predictor = BezierPredictor(settings)
    active = 0
    for k, result in enumerate(feed(predictor, times, positions)):
        if result.status is not PredictionStatus.UPDATED:
            continue
        motion, qp = result.motion, predictor.last_qp
        x = motion.control_points - qp.origin
        cx = qp.ineq_matrix @ x  # (9, 3)
        tol = 1e-6
        assert np.all(cx <= qp.upper[:, None] + tol) and np.all(cx >= qp.lower[:, None] - tol)
        active += int(np.any(np.abs(np.abs(cx) - qp.upper[:, None]) < 1e-5))
        if pass_through_newest:
            np.testing.assert_allclose(motion.position(times[k]), positions[k], atol=1e-6)  # equality
        # convex hull: the curve itself respects the bounds on a dense grid, and so does the tail
        grid = np.linspace(motion.t_start, motion.t_end + 1.0, 200)
        assert np.all(np.abs(motion.velocity(grid)) <= settings.max_speed_mps + tol)
        assert np.all(np.abs(motion.acceleration(grid)) <= settings.max_accel_mps2 + tol)
        # hence the hard bound |P(t_N + h) - P(t_N)| <= v_max h per axis (P(t_N) = p_N with the equality)
        for h in (0.5, 1.5, 3.0):
            step = motion.position(times[k] + h) - motion.position(times[k])
            assert np.all(np.abs(step) <= settings.max_speed_mps * h + tol)
    assert active > 0  # these cases do drive the solution onto the bounds


def test_soft_newest_point_variant_solves_without_the_equality():
    times, positions = linear(n=40, noise=SIGMA, seed=6)
    predictor = BezierPredictor(BezierPredictorSettings(pass_through_newest=False))
    results = feed(predictor, times, positions)
    assert results[-1].status is PredictionStatus.UPDATED
    qp = predictor.last_qp
    assert qp.eq_matrix.shape == (0, 6)
    for axis in range(3):
        ctrl, _ = kkt_solve(qp, axis)
        np.testing.assert_allclose(predictor.motion.control_points[:, axis], ctrl, atol=1e-8)


# --------------------------------------------------------------------------------------------------
# Every tracked body in one call; the C++ settings mirror
# --------------------------------------------------------------------------------------------------


def test_updating_every_body_in_one_call_equals_updating_them_one_by_one():
    rng = np.random.default_rng(23)
    settings = (BezierPredictorSettings(), BezierPredictorSettings(pass_through_newest=True))
    batch = [BezierPredictor(settings[k % 2]) for k in range(4)]
    single = [BezierPredictor(settings[k % 2]) for k in range(4)]
    speeds = rng.uniform(-0.4, 0.4, (4, 3))
    for k in range(40):
        t = DT * k + (0.3 if k >= 25 else 0.0)  # one late frame
        positions = 0.3 + speeds * t + rng.normal(0.0, SIGMA, (4, 3))
        positions[2, 0] += 1.0 if k == 30 else 0.0  # an outlier for body 2
        yaws = [0.1 * k, None, float("nan") if k == 12 else 0.2, None]
        together = update_bezier_predictors(batch, [t] * 4, positions, yaws)
        for i, predictor in enumerate(single):
            alone = predictor.update(t, positions[i], yaws[i])
            assert together[i].status is alone.status
            assert together[i].prediction_error_m == alone.prediction_error_m
            assert together[i].queue_cleared == alone.queue_cleared
            assert (together[i].motion is None) == (alone.motion is None)
            if alone.motion is not None:
                for key, value in alone.motion.to_arrays().items():
                    np.testing.assert_array_equal(together[i].motion.to_arrays()[key], value)
    assert {r.status for r in together} == {PredictionStatus.UPDATED}
    with pytest.raises(ValueError, match="k = 2"):
        update_bezier_predictors(batch[:2], [0.0], np.zeros((2, 3)), [None, None])


def test_the_cpp_settings_mirror_the_python_settings():
    # the gate is its own struct; the static Motion is Python's
    skipped = {"gate", "assume_static_until_ready"}
    python_fields = {f.name for f in dataclasses.fields(BezierPredictorSettings)} - skipped
    core = _core.BezierPredictorSettings()
    assert {name for name in dir(core) if not name.startswith("_")} == python_fields
    for name in python_fields:
        assert getattr(core, name) == getattr(BezierPredictorSettings(), name), name
    gate = _core.ObservationGateSettings()
    gate_fields = {f.name for f in dataclasses.fields(ObservationGateSettings)}
    assert {name for name in dir(gate) if not name.startswith("_")} == gate_fields
    for name in gate_fields:
        assert getattr(gate, name) == getattr(ObservationGateSettings(), name), name
