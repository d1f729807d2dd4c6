"""The multi-model predictor (issue 19): online model selection by each model's recent prediction error.

A bank of four motion models sees the same gated observations:

- ``bezier``: the Bezier QP predictor (:class:`~seqspa.prediction.BezierPredictor`, its settings);
- ``line``: constant velocity from a least-squares line through the latest ``line_window``
  observations, restarted at a detected speed change (the best split of the window into two lines
  lowers the residual sum of squares by more than ``line_break_threshold`` noise variances: the
  observations before the split are dropped);
- ``turn`` / ``turn_agile``: constant speed and turn rate in the horizontal plane, from a Kalman
  constant-acceleration filter's velocity v and acceleration a (turn rate (v x a)_z / |v_xy|^2; the
  agile one's filter has 10x the jerk density), constant vertical velocity.

Every update keeps each model's prediction; each later observation (t, p) scores them: the mean of
||P_m(t) - p|| over the predictions made in the last ``score_window_s``, forgotten exponentially
(``score_forgetting``). The Motion is the model with the lowest score (``default_model`` before the
first score). Scores compare real look-ahead errors, so the selection follows the motion: the turn
models on circles and curves, the line or Bezier on straight runs and after speed steps. (Kalman
constant-velocity and constant-acceleration models were in the bank first: on the benchmark's seed 1
they were rarely the best, and picking them after speed steps cost more than they gained.)

The update runs in C++ (``seqspa._core.MultiModelPredictor``: the Bezier model's gate and fit, the line
fit and the two Kalman filters as fixed-size arithmetic, the scores); :func:`update_multi_model_predictors`
updates every tracked body in one call. The Motion is the selected model's degree-n Bezier curve (the
line and turn models' on [t_observed, t_observed + horizon_s]; a turn is interpolated at n + 1
Chebyshev-Lobatto nodes) with the straight-line tail, and the Bezier model's yaw (yaw at the newest
observation and the fitted rate).
"""

from __future__ import annotations

import dataclasses
import logging
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from seqspa.prediction.bezier import BezierPredictorSettings, _core_settings, update_each
from seqspa.prediction.motion import Motion
from seqspa.prediction.observations import PredictionStatus, UpdateResult, _parse_observation

_LOG = logging.getLogger("seqspa")

__all__ = [
    "MULTI_MODEL_NAMES",
    "MultiModelPredictor",
    "MultiModelPredictorSettings",
    "update_multi_model_predictors",
]

MULTI_MODEL_NAMES = ("bezier", "line", "turn", "turn_agile")
"""The bank's models, in the C++ ``seqspa::MotionModel`` order."""

_SOURCES = tuple(f"multi_model_{name}" for name in MULTI_MODEL_NAMES)  # Motion.source per model
_FALLBACK_SOURCES = tuple(f"{source}_fallback" for source in _SOURCES)

_STATUS_BY_CORE = (
    PredictionStatus.UPDATED,
    PredictionStatus.NOT_READY,
    PredictionStatus.FALLBACK,
    PredictionStatus.REJECTED_NON_FINITE,
    PredictionStatus.REJECTED_TIME,
    PredictionStatus.REJECTED_OUTLIER,
)  # index: the C++ seqspa::PredictionStatus value


@dataclass(frozen=True)
class MultiModelPredictorSettings:
    """Settings of :class:`MultiModelPredictor` (mirrors ``seqspa::MultiModelPredictorSettings``).

    [R] values were chosen on ``seqspa.bench.prediction --seed 1`` (12 trials per family; the values
    tried are listed) and are reported on seeds 0 and 2, untuned. turn_jerk_psd is
    :class:`KalmanPredictorSettings`'s jerk_psd.
    """

    position_noise_m: float = 0.002  # measurement noise std per axis, m (the simulator's, METHOD 6.6)
    line_window: int = 30  # line: observations fitted at most (1.5 s at 20 Hz) [R seed 1: only 30 tried]
    line_min_segment: int = 5  # line: observations on each side of a speed change [R seed 1: 4 / 5]
    line_break_threshold: float = 30.0  # line: RSS drop / noise variance that is a change [R seed 1: 15 / 30]
    turn_jerk_psd: float = 1e-5  # turn's constant-acceleration filter: white jerk, m^2/s^5
    agile_jerk_psd: float = 1e-4  # turn_agile's filter: white jerk, m^2/s^5 [R seed 1: 1e-5 / 1e-4]
    initial_speed_std_mps: float = 0.3  # prior std of each velocity component, m/s
    initial_accel_std_mps2: float = 1.0  # prior std of each acceleration component, m/s^2
    max_turn_rate_radps: float = 3.0  # bound on the turn models' turn rate, rad/s [R, untuned: a safety clip]
    score_forgetting: float = 0.98  # score <- f score + (1 - f) error, per update [R seed 1: 0.9/0.95/0.98]
    score_window_s: float = 1.5  # predictions up to this old are scored, s [R seed 1: the horizon]
    warm_observations: int = 20  # predictions from fewer observations are not scored [R seed 1: 10 / 20]
    default_model: str = "line"  # the model used before the first score [R seed 1: bezier / line]
    bezier: BezierPredictorSettings = field(default_factory=BezierPredictorSettings)  # the Bezier model
    assume_static_until_ready: bool = False  # while not ready, report Motion.static at the latest pose

    def __post_init__(self) -> None:
        for name in (
            "position_noise_m",
            "line_window",
            "line_min_segment",
            "line_break_threshold",
            "turn_jerk_psd",
            "agile_jerk_psd",
            "initial_speed_std_mps",
            "initial_accel_std_mps2",
            "max_turn_rate_radps",
            "score_window_s",
            "warm_observations",
        ):
            value = getattr(self, name)
            if not (isinstance(value, int | float) and math.isfinite(value) and value > 0):
                raise ValueError(
                    f"MultiModelPredictorSettings.{name} must be a finite number > 0, got {value!r}"
                )
        if not 2 * self.line_min_segment <= self.line_window <= 64:
            raise ValueError(
                "MultiModelPredictorSettings.line_window must be in [2 line_min_segment, 64], got "
                f"{self.line_window} (line_min_segment {self.line_min_segment})"
            )
        if not 0.0 <= self.score_forgetting < 1.0:
            raise ValueError(
                "MultiModelPredictorSettings.score_forgetting must be in [0, 1), got "
                f"{self.score_forgetting!r}"
            )
        if self.default_model not in MULTI_MODEL_NAMES:
            raise ValueError(
                f"MultiModelPredictorSettings.default_model must be one of {MULTI_MODEL_NAMES}, "
                f"got {self.default_model!r}"
            )


_CORE_FIELDS = tuple(
    f.name
    for f in dataclasses.fields(MultiModelPredictorSettings)
    if f.name not in ("bezier", "assume_static_until_ready", "default_model")
)


class MultiModelPredictor:
    """Online selection among four motion models for one body (see the module docstring).

    Same interface as :class:`~seqspa.prediction.BezierPredictor`: ``update(t, position, yaw)`` returns an
    :class:`UpdateResult`; ``motion`` holds the latest :class:`Motion`; ``model`` names the model it is.

    Args:
        settings: see :class:`MultiModelPredictorSettings`.

    Example:
        >>> pred = MultiModelPredictor()
        >>> for k in range(40):
        ...     result = pred.update(0.05 * k, [0.1 * 0.05 * k, 0.4, 0.05])
        >>> bool(abs(pred.motion.position(1.95 + 1.5)[0] - 0.345) < 1e-3)
        True
    """

    def __init__(self, settings: MultiModelPredictorSettings | None = None) -> None:
        from seqspa import _core

        self.settings = settings or MultiModelPredictorSettings()
        cfg = self.settings
        core = _core.MultiModelPredictorSettings()
        for name in _CORE_FIELDS:
            setattr(core, name, getattr(cfg, name))
        core.default_model = MULTI_MODEL_NAMES.index(cfg.default_model)
        bezier, gate = _core_settings(cfg.bezier)
        self._core = _core.MultiModelPredictor(core, bezier, gate)
        self._motion: Motion | None = None

    @property
    def motion(self) -> Motion | None:
        """The current prediction (None while not ready unless ``assume_static_until_ready``)."""
        return self._motion

    @property
    def ready(self) -> bool:
        """Whether at least the Bezier model's ``min_observations`` observations are queued."""
        return bool(self._core.ready)

    @property
    def n_observations(self) -> int:
        """Observations in the Bezier model's queue."""
        return int(self._core.n_observations)

    @property
    def model(self) -> str:
        """The name of the model whose Motion is held (see :data:`MULTI_MODEL_NAMES`)."""
        return MULTI_MODEL_NAMES[int(self._core.model)]

    @property
    def scores(self) -> dict[str, float]:
        """Each model's score after the latest update, m (NaN before the first score)."""
        return dict(zip(MULTI_MODEL_NAMES, (float(s) for s in self._core.scores), strict=True))

    def reset(self) -> None:
        """Forget every observation, score and the current Motion."""
        self._core.reset()
        self._motion = None

    def update(self, t: float, position: ArrayLike, yaw: float | None = None) -> UpdateResult:
        """Add the observation (t, position, yaw), rescore the models and refit them.

        Args:
            t: observation time stamp, s (must increase from one accepted observation to the next).
            position: (3,) observed body centre in the world frame, m.
            yaw: observed yaw, rad, or None if the body's yaw is not tracked.

        Returns:
            The :class:`UpdateResult` (``qp_iterations``: the Bezier model's); ``self.motion`` holds it.

        Raises:
            ValueError: if ``position`` does not have shape (3,) (NaN/inf values do not raise).
        """
        t_f, p, yaw_f = _parse_observation(t, position, yaw)
        return self._apply(self._core.update(t_f, p, yaw_f, yaw is not None), t_f, p)

    def _apply(self, out: Any, t: float, p: NDArray[np.float64]) -> UpdateResult:
        """The UpdateResult (and the new Motion) of the C++ update tuple ``out`` of observation (t, p)."""
        core, model = out
        (code, error_m, cleared, outlier_restart, iterations, fallback, t_start, duration, t_observed) = core[
            :9
        ]
        status = _STATUS_BY_CORE[code]
        if not status.accepted:
            _LOG.debug("MultiModelPredictor: observation at t=%s rejected (%s)", t, status.value)
            return UpdateResult(status, self._motion)
        if outlier_restart:
            _LOG.warning(
                "prediction: %d outliers in a row; restarting the observation queue",
                self.settings.bezier.gate.outlier_reset_count,
            )
        error = None if math.isnan(error_m) else error_m
        n = self.settings.bezier.degree
        if status is PredictionStatus.NOT_READY:
            self._motion = None
            if self.settings.assume_static_until_ready:
                yaw = self._core.static_yaw()
                self._motion = Motion.static(
                    p,
                    t,
                    yaw=None if math.isnan(yaw) else float(yaw),
                    horizon_s=self.settings.bezier.horizon_s,
                    degree=n,
                )
            return UpdateResult(status, self._motion, error, cleared)
        yaw_ref, yaw_rate, residual_m, n_observations, points = core[9:]
        points.setflags(write=False)
        self._motion = Motion._trusted(
            points[: n + 1],
            points[n + 1 : 2 * n + 1],
            points[2 * n + 1 :],
            t_start,
            duration,
            t_observed,
            None if math.isnan(yaw_ref) else yaw_ref,
            yaw_rate,
            residual_m,
            n_observations,
            _FALLBACK_SOURCES[model] if fallback else _SOURCES[model],
        )
        return UpdateResult(status, self._motion, error, cleared, iterations)


def update_multi_model_predictors(
    predictors: Sequence[MultiModelPredictor],
    times: ArrayLike,
    positions: ArrayLike,
    yaws: Sequence[float | None],
) -> list[UpdateResult]:
    """Update every tracked body in one C++ call: predictors[k] gets observation k.

    The same results as ``[p.update(t, q, y) for p, t, q, y in zip(...)]`` (in that order).

    Args:
        predictors: the bodies' predictors (k of them).
        times: (k,) observation time stamps, s.
        positions: (k, 3) observed positions, m.
        yaws: (k,) observed yaws, rad, or None where a body's yaw is not tracked.

    Returns:
        One :class:`UpdateResult` per predictor.

    Raises:
        ValueError: for mismatched lengths or a ``positions`` that is not (k, 3).
    """
    from seqspa import _core

    return update_each(_core.update_multi_model_predictors, predictors, times, positions, yaws)
