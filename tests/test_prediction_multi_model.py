"""The multi-model predictor (issue 19): tracking on every benchmark family, model selection, input
checks, the batch update and the Motion contract. Every random stream is seeded."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from prediction_helpers import DT, SIGMA, feed

from seqspa import _core
from seqspa.bench.prediction import FAMILIES, QUEUE_FULL_TICK, make_truth, observe
from seqspa.prediction import (
    MULTI_MODEL_NAMES,
    BezierPredictor,
    KalmanPredictor,
    KalmanPredictorSettings,
    Motion,
    MultiModelPredictor,
    MultiModelPredictorSettings,
    PredictionStatus,
    update_multi_model_predictors,
)


def _mean_errors(make, family: str, seed: int, trials: int) -> float:
    """Mean 1.5 s look-ahead error (m) of ``make()`` over ``trials`` benchmark streams of ``family``."""
    errors = []
    for trial in range(trials):
        rng = np.random.default_rng([seed, FAMILIES.index(family), trial])
        truth = make_truth(family, rng)
        times, positions, yaws = observe(truth, rng)
        predictor = make()
        for k, result in enumerate(feed(predictor, times, positions, yaws)):
            if k < QUEUE_FULL_TICK or result.motion is None:
                continue
            t = times[k] + 1.5
            errors.append(float(np.linalg.norm(result.motion.position(t) - truth.position(np.array([t]))[0])))
    return float(np.mean(errors))


@pytest.mark.parametrize("family", FAMILIES)
def test_tracks_every_benchmark_family_as_well_as_the_best_baseline(family):
    # seed 11, not the tuning seed (1) nor the reported ones (0, 2); 3 trials: a short run, so a
    # looser bound than the benchmark's 1.05 (measured on 20 trials)
    seed, trials = 11, 3
    best = min(
        _mean_errors(make, family, seed, trials)
        for make in (
            BezierPredictor,
            lambda: KalmanPredictor(KalmanPredictorSettings(model="cv")),
            lambda: KalmanPredictor(KalmanPredictorSettings(model="ca")),
        )
    )
    assert _mean_errors(MultiModelPredictor, family, seed, trials) <= 1.25 * best


def _stream(kind: str, seed: int, n: int = 100) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A 20 Hz stream of a line (0.08 m/s) or a circle (r 0.5 m, 0.08 m/s), 2 mm noise."""
    rng = np.random.default_rng(seed)
    t = DT * np.arange(n)
    if kind == "line":
        p = np.column_stack([-0.3 + 0.08 * t, np.full(n, 0.45), np.full(n, 0.05)])
        yaw = np.zeros(n)
    else:
        a = 0.16 * t
        p = np.column_stack([0.5 * np.cos(a), 0.5 * np.sin(a), np.full(n, 0.05)])
        yaw = a + math.pi / 2
    return t, p + rng.normal(0.0, SIGMA, p.shape), yaw


@pytest.mark.parametrize("seed", [3, 4, 5])
def test_selects_a_turn_model_on_a_circle_and_a_straight_model_on_a_line(seed):
    circle, line = MultiModelPredictor(), MultiModelPredictor()
    feed(circle, *_stream("circle", seed))
    feed(line, *_stream("line", seed))
    assert circle.model in ("turn", "turn_agile"), circle.scores
    assert line.model in ("line", "bezier"), line.scores
    circle_scores, line_scores = circle.scores, line.scores
    assert (
        min(circle_scores["turn"], circle_scores["turn_agile"]) < 0.7 * circle_scores["line"]
    )  # scores include the 2 mm noise
    assert min(line_scores["line"], line_scores["bezier"]) < min(
        line_scores["turn"], line_scores["turn_agile"]
    )


def test_before_the_first_score_the_default_model_is_used():
    pred = MultiModelPredictor(MultiModelPredictorSettings(default_model="turn"))
    t, p, _ = _stream("line", 0, n=12)
    results = feed(pred, t, p)
    assert results[-1].status is PredictionStatus.UPDATED and pred.model == "turn"
    assert all(math.isnan(s) for s in pred.scores.values())
    assert pred.motion is not None and pred.motion.source == "multi_model_turn"


def test_motion_is_the_selected_models_curve_from_the_newest_observation():
    pred = MultiModelPredictor()
    t, p, yaw = _stream("circle", 1)
    results = feed(pred, t, p, yaw)
    motion = results[-1].motion
    assert isinstance(motion, Motion) and motion.source == f"multi_model_{pred.model}"
    assert motion.control_points.shape == (6, 3) and motion.t_observed == pytest.approx(t[-1])
    assert motion.horizon_s == pytest.approx(1.5)
    # the turn rate of the circle (0.16 rad/s) as the yaw rate; the curve near the newest observation
    assert motion.yaw_rate == pytest.approx(0.16, abs=0.03)
    assert np.linalg.norm(motion.position(t[-1]) - p[-1]) < 5 * SIGMA
    arrays = motion.to_arrays()
    assert Motion.from_arrays(arrays).position(t[-1] + 2.0) == pytest.approx(motion.position(t[-1] + 2.0))
    # the prediction error signal is measured against the previous Motion
    nxt = pred.update(t[-1] + DT, p[-1])
    assert nxt.prediction_error_m == pytest.approx(motion.prediction_error(t[-1] + DT, p[-1]))


def test_batch_update_equals_one_update_per_body():
    t, p, yaw = _stream("circle", 2)
    _, q, _ = _stream("line", 2)
    singles = [MultiModelPredictor(), MultiModelPredictor()]
    batch = [MultiModelPredictor(), MultiModelPredictor()]
    for k in range(t.size):
        a = [singles[0].update(t[k], p[k], yaw[k]), singles[1].update(t[k], q[k], None)]
        b = update_multi_model_predictors(batch, [t[k], t[k]], [p[k], q[k]], [yaw[k], None])
        for x, y in zip(a, b, strict=True):
            assert x.status is y.status
            if x.motion is not None and y.motion is not None:
                assert np.array_equal(x.motion.control_points, y.motion.control_points)
    assert [s.model for s in singles] == [s.model for s in batch]


@pytest.mark.parametrize("bad", [math.nan, math.inf])
def test_non_finite_and_non_increasing_observations_are_rejected_not_fitted(bad):
    # the predictors' contract (METHOD 6.6): a bad value is rejected with a status, never raised
    pred = MultiModelPredictor()
    t, p, _ = _stream("line", 6, n=40)
    feed(pred, t, p)
    held = pred.motion
    assert pred.update(t[-1] + DT, [bad, 0.4, 0.05]).status is PredictionStatus.REJECTED_NON_FINITE
    assert pred.update(bad, p[-1]).status is PredictionStatus.REJECTED_NON_FINITE
    assert pred.update(t[-1], p[-1]).status is PredictionStatus.REJECTED_TIME
    assert pred.update(t[-1] - 1.0, p[-1]).status is PredictionStatus.REJECTED_TIME
    assert pred.motion is held


def test_wrong_shapes_and_bad_settings_raise_a_clear_value_error():
    pred = MultiModelPredictor()
    with pytest.raises(ValueError, match=r"shape \(3,\)"):
        pred.update(0.0, [0.1, 0.2])
    with pytest.raises(ValueError, match="need k = 1"):
        update_multi_model_predictors([pred], [0.0, 0.05], [[0.0, 0.0, 0.0]], [None])
    with pytest.raises(ValueError, match="need k = 1"):
        update_multi_model_predictors([pred], [0.0], [[0.0, 0.0]], [None])
    with pytest.raises(ValueError, match="line_break_threshold"):
        MultiModelPredictorSettings(line_break_threshold=math.nan)
    with pytest.raises(ValueError, match="line_window"):
        MultiModelPredictorSettings(line_window=4, line_min_segment=5)
    with pytest.raises(ValueError, match="score_forgetting"):
        MultiModelPredictorSettings(score_forgetting=1.0)
    with pytest.raises(ValueError, match="default_model"):
        MultiModelPredictorSettings(default_model="oracle")


def test_a_restart_forgets_the_scores():
    pred = MultiModelPredictor()
    t, p, _ = _stream("circle", 7)
    feed(pred, t, p)
    assert not math.isnan(pred.scores["bezier"])
    result = pred.update(t[-1] + 1.0, p[-1])  # a gap > max_gap_s restarts
    assert result.queue_cleared and result.motion is None
    assert all(math.isnan(s) for s in pred.scores.values())
    pred.reset()
    assert pred.n_observations == 0 and pred.motion is None


def test_settings_mirror_the_cpp_struct():
    python = {f.name for f in dataclasses.fields(MultiModelPredictorSettings)}
    python -= {"bezier", "assume_static_until_ready"}
    cpp = {name for name in dir(_core.MultiModelPredictorSettings()) if not name.startswith("_")}
    assert python == cpp
    assert len(MULTI_MODEL_NAMES) == len(MultiModelPredictor().scores)
