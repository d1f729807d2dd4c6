"""Tests of seqspa.prediction: Bezier QP predictor, Kalman baseline, the Motion value (METHOD.md 6, 14).

Error bounds on noisy synthetic motions (sigma = 2 mm per axis, 20 Hz, queue span T_h = (N - 1) / 20 s):

- Linear motion: with no inequality active the fit is a linear map of the observations, so the
  prediction h ahead is P(t_N + h) = l_h^T p per axis. A straight line is reproduced exactly (zero
  acceleration cost, zero residual), so the error is pure noise: per axis N(0, (sigma ||l_h||)^2). The
  3-D error norm is then sigma ||l_h|| chi_3, whose mean is sigma ||l_h|| 2 sqrt(2 / pi) = 1.596 sigma
  ||l_h|| and whose p90 is 2.500 sigma ||l_h||. With Fast-Tracker's settings ||l_0.5|| = 1.54 and
  ||l_1.5|| = 2.64 (mean 4.9 mm at 0.5 s, 8.4 mm at 1.5 s); seqspa's defaults (N = 22, no newest-point
  equality, kappa 0.3 s) have smaller gains, computed by the test from the same linear map. The test
  asserts the measured mean and p90 within +-25 % of these values (~1500 strongly correlated ticks).
- Varying speed (3-5 steps of at most dv = 0.05 m/s): a step at time c inside (t_N, t_N + h] cannot be
  foreseen (error dv (t_N + h - c) <= dv h); a step inside the queue window biases the fitted velocity
  by at most dv (for a fit that stays within the observed velocities), over at most T_h + h. Bound:
  every tick's error <= dv_max (h + T_h) + 5 sigma ||l_h|| (noise allowance: 5 standard deviations).
- Circular motion (a_c = v^2 / r), with the newest-point equality (Fast-Tracker's settings): the fit
  lies between the true arc and the straight line fitted through the newest point; the line's error
  is the chord-direction lag (v h * w T_h / 2) plus the arc's departure from its tangent
  (a_c h^2 / 2), total a_c h (h + T_h) / 2. Bound: noise-free error at every tick <= a_c h (h + T_h)
  / 2; noisy per-trial mean <= a_c h (h + T_h) / 2 + 1.596 sigma ||l_h||.
- Any input: the velocity control points are bounded per axis by v_max, so |P(t_N + h) - P(t_N)| <=
  v_max h on every axis (the tail uses the last velocity control point).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from prediction_helpers import DT, SIGMA, feed, kkt_solve, linear

from seqspa.bench.prediction import QUEUE_FULL_TICK, make_truth, observe
from seqspa.prediction import (
    BezierPredictor,
    BezierPredictorSettings,
    KalmanPredictor,
    KalmanPredictorSettings,
    Motion,
    ObservationGateSettings,
    PredictionStatus,
    bernstein_basis,
    bernstein_gram,
    build_bezier_qp,
    confidence_weights,
    polynomial_to_bezier,
    prediction_error,
)

CHI3_MEAN = 2.0 * math.sqrt(2.0 / math.pi)  # mean of a chi distribution with 3 degrees of freedom
CHI3_P90 = math.sqrt(6.251388631170325)  # sqrt of the chi-square(3) 0.9 quantile


FAST_TRACKER = BezierPredictorSettings(queue_size=30, pass_through_newest=True, confidence_kappa_s=1.2)
"""Fast-Tracker's own settings (N = 30, newest-point equality, kappa 1.2 s); seqspa's defaults differ."""


def _noise_gain(horizon: float, settings: BezierPredictorSettings | None = None) -> float:
    """||l_h||: the norm of the linear map observations -> prediction h ahead (unconstrained fit)."""
    cfg = settings or BezierPredictorSettings()
    times = DT * np.arange(cfg.queue_size)
    gains = np.empty(cfg.queue_size)
    for j in range(cfg.queue_size):
        positions = np.zeros((cfg.queue_size, 3))
        positions[j, 0] = 1.0
        qp = build_bezier_qp(times, positions, cfg)
        ctrl, _ = kkt_solve(qp, 0)
        s = (times[-1] + horizon - times[0]) / qp.duration
        gains[j] = bernstein_basis(cfg.degree, [s])[0] @ ctrl
    assert gains.sum() == pytest.approx(1.0, abs=1e-9)  # a constant is reproduced
    return float(np.linalg.norm(gains))


# --------------------------------------------------------------------------------------------------
# Bernstein / Bezier math
# --------------------------------------------------------------------------------------------------


@pytest.mark.parametrize("degree", [0, 1, 2, 3, 5, 7])
def test_bernstein_gram_matches_numeric_quadrature(degree):
    nodes, weights = np.polynomial.legendre.leggauss(degree + 2)
    s = 0.5 * (nodes + 1.0)
    basis = bernstein_basis(degree, s)
    numeric = 0.5 * (basis * weights[:, None]).T @ basis
    np.testing.assert_allclose(bernstein_gram(degree), numeric, rtol=1e-12, atol=1e-14)


def test_bernstein_basis_is_a_partition_of_unity():
    s = np.linspace(-0.5, 1.5, 17)
    np.testing.assert_allclose(bernstein_basis(5, s).sum(axis=1), 1.0, atol=1e-12)


def test_confidence_weights_are_tanh_of_kappa_over_age():
    times = DT * np.arange(30)
    w = confidence_weights(times, 1.2)
    assert w[-1] == 1.0
    np.testing.assert_allclose(w[:-1], np.tanh(1.2 / (times[-1] - times[:-1])))
    assert w[0] == pytest.approx(0.68, abs=0.01)  # METHOD 6.3: a sample 1.45 s old weighs ~0.68
    assert np.all(np.diff(w) >= 0)  # non-decreasing with recency (saturates at 1 for recent samples)


def test_polynomial_to_bezier_is_exact_for_quadratics():
    rng = np.random.default_rng(1)
    coeffs = rng.normal(size=(3, 3))
    motion = Motion.from_polynomial(coeffs, t_start=2.0, duration=1.7)
    tau = np.linspace(0.0, 1.7, 23)
    expected = coeffs[0] + tau[:, None] * coeffs[1] + tau[:, None] ** 2 * coeffs[2]
    np.testing.assert_allclose(motion.position(2.0 + tau), expected, atol=1e-12)
    np.testing.assert_allclose(
        motion.velocity(2.0 + tau), coeffs[1] + 2 * tau[:, None] * coeffs[2], atol=1e-12
    )
    np.testing.assert_allclose(
        motion.acceleration(2.0 + tau), np.broadcast_to(2 * coeffs[2], (23, 3)), atol=1e-11
    )
    with pytest.raises(ValueError, match="exceeds"):
        polynomial_to_bezier(rng.normal(size=(7, 3)), 1.0, 5)


# --------------------------------------------------------------------------------------------------
# Motion
# --------------------------------------------------------------------------------------------------


def _random_motion(seed=2) -> Motion:
    rng = np.random.default_rng(seed)
    return Motion(
        rng.normal(size=(6, 3)), t_start=1.0, duration=2.5, t_observed=2.0, yaw_ref=0.3, yaw_rate=0.1
    )


def test_motion_shapes_scalar_and_vector():
    motion = _random_motion()
    assert motion.position(1.5).shape == (3,)
    assert motion.velocity(1.5).shape == (3,)
    assert motion.acceleration(1.5).shape == (3,)
    times = np.linspace(0.0, 6.0, 11)
    for f in (motion.position, motion.velocity, motion.acceleration):
        values = f(times)
        assert values.shape == (11, 3)
        np.testing.assert_allclose(values[3], f(float(times[3])))
    assert isinstance(motion.yaw(2.0), float)
    assert motion.yaw(times).shape == (11,)
    assert motion.yaw(3.0) == pytest.approx(0.4)
    assert motion.t_end == pytest.approx(3.5)
    assert motion.horizon_s == pytest.approx(1.5)
    with pytest.raises(ValueError, match="finite"):
        motion.position(float("nan"))
    with pytest.raises(ValueError):
        motion.position(np.zeros((2, 2)))


def test_motion_derivatives_match_finite_differences():
    motion = _random_motion()
    times = np.linspace(1.05, 3.45, 9)
    h = 1e-6
    fd_v = (motion.position(times + h) - motion.position(times - h)) / (2 * h)
    fd_a = (motion.velocity(times + h) - motion.velocity(times - h)) / (2 * h)
    np.testing.assert_allclose(motion.velocity(times), fd_v, rtol=1e-6, atol=1e-6)
    np.testing.assert_allclose(motion.acceleration(times), fd_a, rtol=1e-5, atol=1e-5)


def test_motion_tail_is_linear_and_c1_at_t_end():
    motion = _random_motion()
    te = motion.t_end
    v_end = motion.tail_velocity
    np.testing.assert_allclose(
        v_end, 5 / motion.duration * (motion.control_points[5] - motion.control_points[4])
    )
    later = te + np.array([0.0, 0.3, 1.0, 4.0])
    np.testing.assert_allclose(
        motion.position(later), motion.position(te) + (later - te)[:, None] * v_end, atol=1e-12
    )
    np.testing.assert_allclose(motion.velocity(later), np.broadcast_to(v_end, (4, 3)), atol=1e-12)
    np.testing.assert_allclose(motion.acceleration(te + 0.5), 0.0)
    eps = 1e-7
    np.testing.assert_allclose(motion.position(te + eps), motion.position(te - eps), atol=1e-6)  # C0
    np.testing.assert_allclose(motion.velocity(te + eps), motion.velocity(te - eps), atol=1e-5)  # C1
    # the straight head before t_start, likewise
    np.testing.assert_allclose(
        motion.velocity(motion.t_start - 1.0), motion.velocity(motion.t_start), atol=1e-12
    )


def test_motion_round_trips_through_its_compact_representation():
    motion = _random_motion()
    arrays = motion.to_arrays()
    assert arrays["control_points"].shape == (6, 3)
    assert arrays["tail_velocity"].shape == (3,)
    assert arrays["t_end"] == pytest.approx(arrays["t_start"] + arrays["duration"])
    again = Motion.from_arrays(arrays)
    times = np.linspace(0.0, 6.0, 31)
    np.testing.assert_array_equal(again.position(times), motion.position(times))
    np.testing.assert_array_equal(again.yaw(times), motion.yaw(times))
    arrays["t_end"] += 1.0
    with pytest.raises(ValueError, match="t_end"):
        Motion.from_arrays(arrays)


def test_motion_is_immutable_and_validated():
    motion = _random_motion()
    with pytest.raises(AttributeError):
        motion.t_start = 0.0  # type: ignore[misc]
    with pytest.raises(ValueError):
        motion.control_points[0, 0] = 1.0
    with pytest.raises(ValueError, match="duration"):
        Motion(np.zeros((6, 3)), t_start=0.0, duration=0.0, t_observed=0.0)
    with pytest.raises(ValueError, match="finite"):
        Motion(np.full((6, 3), np.nan), t_start=0.0, duration=1.0, t_observed=0.0)
    with pytest.raises(ValueError, match="shape"):
        Motion(np.zeros((6, 2)), t_start=0.0, duration=1.0, t_observed=0.0)
    with pytest.raises(ValueError, match="no yaw"):
        Motion(np.zeros((6, 3)), t_start=0.0, duration=1.0, t_observed=0.0).yaw(0.0)


def test_static_motion_stays_put():
    motion = Motion.static([0.1, 0.2, 0.3], 4.0, yaw=1.0)
    times = np.linspace(0.0, 10.0, 7)
    np.testing.assert_allclose(motion.position(times), np.broadcast_to([0.1, 0.2, 0.3], (7, 3)))
    np.testing.assert_allclose(motion.velocity(times), 0.0)
    assert motion.source == "static"
    assert motion.yaw(9.0) == 1.0
    assert motion.to_arrays()["control_points"].shape == (6, 3)


def test_prediction_error_is_the_distance_to_the_prediction():
    motion = Motion.from_polynomial([[0.0, 0.0, 0.0], [0.1, 0.0, 0.0]], t_start=0.0, duration=1.5)
    assert prediction_error(motion, 1.0, [0.1, 0.03, 0.04]) == pytest.approx(0.05)
    assert motion.prediction_error(2.0, [0.2, 0.0, 0.0]) == pytest.approx(0.0, abs=1e-12)


# --------------------------------------------------------------------------------------------------
# Bezier predictor: error bounds on the synthetic motion families
# --------------------------------------------------------------------------------------------------


def _family_errors(family, trials, seed, noisy=True, horizons=(0.5, 1.5), settings=None):
    """Per trial: (truth, (ticks, len(horizons)) errors)."""
    out = []
    for trial in range(trials):
        rng = np.random.default_rng([seed, trial])
        truth = make_truth(family, rng)
        times, positions, _ = observe(truth, rng)
        if not noisy:
            positions = truth.position(times)
        predictor = BezierPredictor(settings)
        errors = []
        for k, result in enumerate(feed(predictor, times, positions)):
            if k < QUEUE_FULL_TICK:
                continue
            assert result.status is PredictionStatus.UPDATED
            ahead = times[k] + np.asarray(horizons)
            errors.append(np.linalg.norm(result.motion.position(ahead) - truth.position(ahead), axis=1))
        out.append((truth, np.asarray(errors)))
    return out


def test_noise_gain_of_the_fast_tracker_fit():
    assert _noise_gain(0.0, FAST_TRACKER) == pytest.approx(1.0, abs=1e-9)  # passes through the newest point
    assert _noise_gain(0.5, FAST_TRACKER) == pytest.approx(1.54, abs=0.01)
    assert _noise_gain(1.5, FAST_TRACKER) == pytest.approx(2.64, abs=0.01)


def test_default_fit_has_a_smaller_noise_gain_than_fast_tracker():
    """Why the default drops the newest-point equality: noise reaches the 1.5 s prediction less."""
    for h in (0.0, 0.5, 1.5):
        assert _noise_gain(h) < 0.8 * _noise_gain(h, FAST_TRACKER)


def test_linear_motion_error_matches_the_noise_bound():
    errors = np.vstack([e for _, e in _family_errors("linear", trials=10, seed=11)])
    for column, h in enumerate((0.5, 1.5)):
        scale = SIGMA * _noise_gain(h)
        mean, p90 = errors[:, column].mean(), np.percentile(errors[:, column], 90)
        assert 0.75 * CHI3_MEAN * scale < mean < 1.25 * CHI3_MEAN * scale, (h, mean)
        assert 0.75 * CHI3_P90 * scale < p90 < 1.25 * CHI3_P90 * scale, (h, p90)
    assert errors[:, 1].mean() < 0.010  # i.e. below 1 cm mean at 1.5 s ahead


def test_varying_speed_error_within_the_step_bound():
    t_h = (BezierPredictorSettings().queue_size - 1) * DT  # the queue's span T_h
    for truth, errors in _family_errors("varying", trials=8, seed=12):
        dv = float(np.max(np.abs(np.diff(truth.velocities[:, 0]))))
        assert dv <= 0.05 + 1e-12
        for column, h in enumerate((0.5, 1.5)):
            bound = dv * (h + t_h) + 5.0 * SIGMA * _noise_gain(h)
            assert errors[:, column].max() <= bound, (h, errors[:, column].max(), bound)


def test_circular_motion_error_within_the_curvature_bound():
    t_h = (FAST_TRACKER.queue_size - 1) * DT  # the bound is for Fast-Tracker's settings
    # The bound's argument needs the newest-point equality: Fast-Tracker's settings.
    noise_free = _family_errors("circular", trials=6, seed=13, noisy=False, settings=FAST_TRACKER)
    noisy = _family_errors("circular", trials=6, seed=13, noisy=True, settings=FAST_TRACKER)
    for (truth, clean), (_, errors) in zip(noise_free, noisy, strict=True):
        radius, rate, _, _ = truth.circle
        a_c = radius * rate**2
        for column, h in enumerate((0.5, 1.5)):
            bias_bound = 0.5 * a_c * h * (h + t_h)
            assert clean[:, column].max() <= bias_bound
            assert errors[:, column].mean() <= bias_bound + CHI3_MEAN * SIGMA * _noise_gain(h, FAST_TRACKER)


def test_yaw_rate_of_a_turning_body_is_estimated():
    rng = np.random.default_rng([14, 0])
    truth = make_truth("circular", rng)
    times, positions, yaws = observe(truth, rng)  # yaws wrapped to [-pi, pi]
    predictor = BezierPredictor()
    rates = []
    for k, result in enumerate(feed(predictor, times, positions, yaws)):
        if k >= QUEUE_FULL_TICK:
            rates.append(result.motion.yaw_rate)
            t = times[k] + 1.5
            error = (result.motion.yaw(t) - truth.yaw(np.array([t]))[0] + math.pi) % (2 * math.pi) - math.pi
            assert abs(error) < math.radians(6.0)
    assert np.max(np.abs(np.asarray(rates) - truth.circle[1])) < 0.05  # rad/s
    hold = BezierPredictor(BezierPredictorSettings(yaw_model="hold"))
    feed(hold, times, positions, yaws)
    assert hold.motion.yaw_rate == 0.0
    assert hold.motion.yaw(times[-1]) == pytest.approx(yaws[-1])


def test_yaw_across_the_pi_wrap_is_continuous():
    times = DT * np.arange(40)
    true_yaw = math.pi - 0.5 + 0.3 * times  # crosses +pi at t = 1.67 s
    wrapped = np.angle(np.exp(1j * true_yaw))
    times, positions = times, linear(n=40)[1]
    predictor = BezierPredictor()
    feed(predictor, times, positions, wrapped)
    assert predictor.motion.yaw_rate == pytest.approx(0.3, abs=1e-9)
    predicted = predictor.motion.yaw(times[-1] + 1.0)
    assert (predicted - (true_yaw[-1] + 0.3) + math.pi) % (2 * math.pi) - math.pi == pytest.approx(
        0.0, abs=1e-9
    )


# --------------------------------------------------------------------------------------------------
# Bad input: never a crash, never NaN
# --------------------------------------------------------------------------------------------------


def test_not_ready_until_min_observations_with_optional_static_fallback():
    times, positions = linear(n=12)
    predictor = BezierPredictor()
    results = feed(predictor, times[:9], positions[:9])
    assert all(r.status is PredictionStatus.NOT_READY and r.motion is None for r in results)
    assert not predictor.ready and predictor.motion is None
    static = BezierPredictor(BezierPredictorSettings(assume_static_until_ready=True))
    result = feed(static, times[:5], positions[:5])[-1]
    assert result.status is PredictionStatus.NOT_READY
    assert result.motion is not None and result.motion.source == "static"
    np.testing.assert_allclose(result.motion.position(times[4] + 1.5), positions[4])
    assert result.prediction_error_m is None  # the static stand-in is not a prediction


def test_repeated_and_decreasing_time_stamps_are_rejected():
    times, positions = linear(n=20)
    predictor = BezierPredictor()
    feed(predictor, times, positions)
    before = predictor.motion
    for t in (times[-1], times[-1] - 0.02, times[-1] + 1e-6):
        result = predictor.update(t, positions[-1] + 0.001)
        assert result.status is PredictionStatus.REJECTED_TIME
        assert result.motion is before and result.prediction_error_m is None
    assert predictor.n_observations == 20
    assert predictor.update(times[-1] + DT, positions[-1] + [0.004, 0, 0]).status is PredictionStatus.UPDATED


@pytest.mark.parametrize(
    "bad",
    [
        (float("nan"), None, None),
        (float("inf"), None, None),
        (None, [np.nan, 0.4, 0.05], None),
        (None, [0.3, np.inf, 0.05], None),
        (None, None, float("nan")),
    ],
)
def test_non_finite_observations_are_rejected(bad):
    times, positions = linear(n=20)
    predictor = BezierPredictor()
    feed(predictor, times, positions, np.zeros(20))
    before = predictor.motion
    t_bad = times[-1] + DT if bad[0] is None else bad[0]
    p_bad = positions[-1] if bad[1] is None else bad[1]
    yaw_bad = 0.0 if bad[2] is None else bad[2]
    result = predictor.update(t_bad, p_bad, yaw_bad)
    assert result.status is PredictionStatus.REJECTED_NON_FINITE
    assert result.motion is before
    assert np.all(np.isfinite(before.position(np.linspace(0, 5, 11))))


def test_wrong_shapes_raise_a_clear_error():
    predictor = BezierPredictor()
    with pytest.raises(ValueError, match=r"shape \(3,\)"):
        predictor.update(0.0, [0.1, 0.2])
    with pytest.raises(ValueError, match=r"shape \(3,\)"):
        KalmanPredictor().update(0.0, np.zeros((3, 1)))


def test_outliers_are_rejected_and_a_persistent_jump_restarts_the_queue():
    times, positions = linear(n=40)
    predictor = BezierPredictor()
    feed(predictor, times[:30], positions[:30])
    before = predictor.motion
    result = predictor.update(times[30], positions[30] + [2.0, 0.0, 0.0])  # 40 m/s jump
    assert result.status is PredictionStatus.REJECTED_OUTLIER and result.motion is before
    result = predictor.update(times[31], positions[31])
    assert result.status is PredictionStatus.UPDATED
    assert (
        np.linalg.norm(
            result.motion.position(times[31] + 1.5)
            - (positions[0] + 0.08 * (times[31] + 1.5 - times[0]) * np.array([1, 0, 0]))
        )
        < 1e-6
    )
    # the body really moved 2 m (e.g. it was carried away): after outlier_reset_count samples, restart
    moved = positions[32:40] + [2.0, 0.0, 0.0]
    statuses = [predictor.update(times[32 + i], moved[i]) for i in range(8)]
    n_reset = predictor.settings.gate.outlier_reset_count
    assert all(s.status is PredictionStatus.REJECTED_OUTLIER for s in statuses[: n_reset - 1])
    assert statuses[n_reset - 1].queue_cleared and statuses[n_reset - 1].status is PredictionStatus.NOT_READY
    assert predictor.n_observations == 8 - n_reset + 1


def test_a_long_gap_clears_the_queue():
    times, positions = linear(n=30)
    predictor = BezierPredictor()
    feed(predictor, times, positions)
    result = predictor.update(times[-1] + 0.6, positions[-1] + [0.048, 0, 0])
    assert result.queue_cleared and result.status is PredictionStatus.NOT_READY and result.motion is None
    assert predictor.n_observations == 1
    # dropped frames below the gap threshold are fine: the real time stamps are used
    predictor.reset()
    keep = np.r_[0:10, 15:30]  # a 0.3 s hole
    results = feed(predictor, times[keep], positions[keep])
    assert results[-1].status is PredictionStatus.UPDATED and not any(r.queue_cleared for r in results)
    assert np.linalg.norm(results[-1].motion.position(3.0) - (positions[0] + [0.24, 0, 0])) < 1e-6


def test_qp_failure_falls_back_to_holding_the_last_velocity():
    # one working-set change allowed: a free fit (0.08 m/s, no bound active) succeeds, but a newest
    # sample 1 m ahead (the gate told to let it in) drives several bounds at once and the solve gives up
    times, positions = linear(n=31)
    gate = ObservationGateSettings(outlier_speed_mps=50.0)
    predictor = BezierPredictor(BezierPredictorSettings(qp_max_iter=1, gate=gate))
    results = feed(predictor, times[:30], positions[:30])
    assert results[-1].status is PredictionStatus.UPDATED and results[-1].qp_iterations == 0
    jumped = positions[30] + [1.0, 0.0, 0.0]
    result = predictor.update(times[30], jumped)
    assert result.status is PredictionStatus.FALLBACK
    motion = result.motion
    assert motion.source == "bezier_fallback"
    np.testing.assert_allclose(motion.position(times[30]), jumped, atol=1e-12)
    np.testing.assert_allclose(motion.velocity(times[30] + 2.0), [0.08, 0.0, 0.0], atol=1e-6)


def test_random_garbage_never_crashes_and_never_yields_nan():
    rng = np.random.default_rng(15)
    for predictor in (
        BezierPredictor(),
        KalmanPredictor(),
        KalmanPredictor(KalmanPredictorSettings(model="ca")),
    ):
        t, p = 0.0, np.array([0.3, 0.4, 0.05])
        for _ in range(400):
            kind = rng.integers(10)
            t_obs, p_obs, yaw = t + DT, p + rng.normal(0, 0.005, 3), float(rng.normal())
            if kind == 0:
                t_obs = t - rng.uniform(0, 0.2)
            elif kind == 1:
                p_obs = np.where(rng.random(3) < 0.5, np.nan, p_obs)
            elif kind == 2:
                p_obs = p_obs + rng.normal(0, 3.0, 3)
            elif kind == 3:
                t_obs = t + rng.uniform(0.4, 1.0)
            elif kind == 4:
                yaw = float("inf")
            result = predictor.update(t_obs, p_obs, yaw)
            if result.status.accepted:
                t, p = t_obs, p_obs
            if result.motion is not None:
                values = result.motion.position(t + np.array([0.0, 0.5, 1.5, 5.0]))
                assert np.all(np.isfinite(values))
            if result.prediction_error_m is not None:
                assert math.isfinite(result.prediction_error_m)


def test_prediction_error_signal_uses_the_previous_motion():
    times, positions = linear(n=35, noise=SIGMA, seed=16)
    predictor = BezierPredictor()
    feed(predictor, times[:34], positions[:34])
    previous = predictor.motion
    result = predictor.update(times[34], positions[34] + [0.03, 0.0, 0.0])
    assert result.prediction_error_m == pytest.approx(
        previous.prediction_error(times[34], positions[34] + [0.03, 0, 0])
    )
    assert result.prediction_error_m > 0.02  # above METHOD 10.1's replanning threshold


def test_settings_are_validated_by_name():
    with pytest.raises(ValueError, match="max_speed_mps"):
        BezierPredictorSettings(max_speed_mps=-1.0)
    with pytest.raises(ValueError, match="min_observations"):
        BezierPredictorSettings(min_observations=40)
    with pytest.raises(ValueError, match="yaw_model"):
        BezierPredictorSettings(yaw_model="spin")
    with pytest.raises(ValueError, match="model"):
        KalmanPredictorSettings(model="imm")
    with pytest.raises(ValueError, match="accel_psd"):
        KalmanPredictorSettings(accel_psd=0.0)
    with pytest.raises(ValueError, match="ObservationGateSettings.outlier_margin_m"):
        ObservationGateSettings(outlier_margin_m=-0.01)
    with pytest.raises(ValueError, match="max_gap_s"):
        ObservationGateSettings(max_gap_s=0.0)


# --------------------------------------------------------------------------------------------------
# Kalman baseline
# --------------------------------------------------------------------------------------------------


def test_kalman_cv_converges_on_noise_free_constant_velocity():
    speed = np.array([0.06, -0.03, 0.0])
    times, positions = linear(speed=speed, n=200)
    predictor = KalmanPredictor()
    results = feed(predictor, times, positions)
    assert results[8].status is PredictionStatus.NOT_READY and results[9].status is PredictionStatus.UPDATED
    motion = predictor.motion
    assert motion.source == "kalman_cv" and motion.control_points.shape == (6, 3)
    truth = positions[0] + speed * (times[-1] + 1.5 - times[0])
    assert np.linalg.norm(motion.position(times[-1] + 1.5) - truth) < 1e-3
    assert motion.horizon_s == pytest.approx(1.5)


def test_kalman_ca_motion_is_its_state_extrapolation():
    times = DT * np.arange(100)
    accel = np.array([0.02, 0.0, -0.01])
    positions = 0.05 * times[:, None] * np.array([1.0, 0.5, 0.0]) + 0.5 * accel * times[:, None] ** 2
    predictor = KalmanPredictor(KalmanPredictorSettings(model="ca"))
    feed(predictor, times, positions)
    motion = predictor.motion
    np.testing.assert_allclose(motion.acceleration(times[-1] + 0.7), accel, atol=2e-3)
    np.testing.assert_allclose(motion.acceleration(times[-1] + 1.6), 0.0)  # the tail is a straight line
    arrays = motion.to_arrays()
    np.testing.assert_allclose(arrays["tail_velocity"], motion.velocity(motion.t_end))


def test_kalman_handles_yaw_and_bad_input_like_the_bezier_predictor():
    rng = np.random.default_rng([17, 0])
    truth = make_truth("circular", rng)
    times, positions, yaws = observe(truth, rng)
    predictor = KalmanPredictor()
    feed(predictor, times, positions, yaws)
    assert predictor.motion.yaw_rate == pytest.approx(truth.circle[1], abs=0.05)
    before = predictor.motion
    assert predictor.update(times[-1], positions[-1]).status is PredictionStatus.REJECTED_TIME
    assert predictor.update(times[-1] + DT, [np.nan, 0, 0]).status is PredictionStatus.REJECTED_NON_FINITE
    assert predictor.update(times[-1] + DT, positions[-1] + 1.0).status is PredictionStatus.REJECTED_OUTLIER
    assert predictor.motion is before
    gap = predictor.update(times[-1] + 1.0, positions[-1])
    assert gap.queue_cleared and gap.status is PredictionStatus.NOT_READY and predictor.n_observations == 1
