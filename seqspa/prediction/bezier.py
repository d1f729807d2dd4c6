"""The Bezier QP predictor (Fast-Tracker, METHOD.md section 6): settings, QP assembly, predictor."""

from __future__ import annotations

import dataclasses
import logging
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from seqspa.prediction.bernstein import bernstein_basis, bernstein_gram, confidence_weights, difference_matrix
from seqspa.prediction.motion import Motion
from seqspa.prediction.observations import (
    ObservationGateSettings,
    PredictionStatus,
    UpdateResult,
    _check_positive,
    _parse_observation,
)

_LOG = logging.getLogger("seqspa")

__all__ = [
    "BezierPredictor",
    "BezierPredictorSettings",
    "BezierQP",
    "build_bezier_qp",
    "update_bezier_predictors",
]


# ---------------------------------------------------------------------------------------------------
# Settings
# ---------------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class BezierPredictorSettings:
    """Settings of :class:`BezierPredictor` (METHOD.md section 6).

    Defaults are Fast-Tracker's except three, changed on measurement (``seqspa.bench.prediction``,
    tuned on seed 1, reported on seed 0): no newest-point equality (forcing the curve through the
    newest noisy sample more than doubles the linear-motion error at 1.5 s), kappa = 0.3 s and a
    22-sample (1.05 s) queue (more weight on recent samples: faster recovery after a speed change,
    less lag on curved paths).
    """

    queue_size: int = 22  # observations kept in the sliding queue, N (Fast-Tracker: 30)
    min_observations: int = 10  # observations needed before predicting, N_min (METHOD 6.6)
    degree: int = 5  # Bezier degree n
    horizon_s: float = 1.5  # prediction horizon T_p beyond the newest observation, s
    smoothness_weight: float = 1.5  # lambda in lambda * N * int B''^2, dimensionless (per observation)
    confidence_kappa_s: float = 0.3  # kappa in w_j = tanh(kappa / (t_N - t_j)), s (Fast-Tracker: 1.2)
    max_speed_mps: float = 0.3  # bound on each axis' velocity control points, m/s
    max_accel_mps2: float = 1.0  # bound on each axis' acceleration control points, m/s^2
    gate: ObservationGateSettings = field(default_factory=ObservationGateSettings)  # input checks
    assume_static_until_ready: bool = False  # while not ready, report Motion.static at the latest pose
    pass_through_newest: bool = False  # equality B(tau_N) = p_N (Fast-Tracker: True); False: weighted
    yaw_model: str = "rate"  # "rate": weighted line fit of yaw over the queue; "hold": latest yaw
    max_yaw_rate_radps: float = 2.0  # bound on the fitted yaw rate, rad/s
    qp_eps_abs: float = 1e-9  # active-set tolerance: step length (m) and multiplier sign (C++ DenseQp)
    qp_max_iter: int = 200  # active-set working-set changes per axis before the fallback

    def __post_init__(self) -> None:
        _check_positive(
            self,
            (
                "queue_size",
                "min_observations",
                "degree",
                "horizon_s",
                "smoothness_weight",
                "confidence_kappa_s",
                "max_speed_mps",
                "max_accel_mps2",
                "max_yaw_rate_radps",
                "qp_eps_abs",
                "qp_max_iter",
            ),
        )
        if self.degree < 2:
            raise ValueError(f"BezierPredictorSettings.degree must be >= 2, got {self.degree}")
        if not 3 <= self.min_observations <= self.queue_size:
            raise ValueError(
                "BezierPredictorSettings.min_observations must be in [3, queue_size], got "
                f"{self.min_observations} (queue_size {self.queue_size})"
            )
        if self.yaw_model not in ("rate", "hold"):
            raise ValueError(
                f"BezierPredictorSettings.yaw_model must be 'rate' or 'hold', got {self.yaw_model!r}"
            )


# ---------------------------------------------------------------------------------------------------
# Bezier QP
# ---------------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class BezierQP:
    """The per-axis QP of METHOD 6.4, in variables x = c - origin (control points relative to the newest
    observation), shared by the three axes except for the linear term:

        min_x 1/2 x^T H x + g_a^T x   s.t.  A x = 0,   lower <= C x <= upper.

    Attributes:
        hessian: (n + 1, n + 1) H = 2 (sum_j w_j b_j b_j^T + lambda N T D2^T G_{n-2} D2), dimensionless
            (D2 includes the n (n-1) / T^2 factor).
        gradient: (n + 1, 3) g_a = -2 sum_j w_j (p_j,a - origin_a) b_j, one column per axis, m.
        eq_matrix: (1, n + 1) b(tau_N)^T: the curve passes through the newest observation; (0, n + 1)
            when ``pass_through_newest`` is False.
        ineq_matrix: (2n - 1, n + 1) velocity rows (n / T) D1, then acceleration rows (n (n-1) / T^2) D2.
        lower: (2n - 1,) -v_max (m/s) then -a_max (m/s^2).
        upper: (2n - 1,) +v_max then +a_max.
        origin: (3,) newest observed position, m.
        duration: T = T_h + T_p, s.
        t_start: time of the oldest queued observation (the curve's zero), s.
        weights: (N,) confidence weights w_j.
        basis: (N, n + 1) b(tau_j / T) at the observation times.
        offsets: (N, 3) observations relative to origin, m.
    """

    hessian: NDArray[np.float64]
    gradient: NDArray[np.float64]
    eq_matrix: NDArray[np.float64]
    ineq_matrix: NDArray[np.float64]
    lower: NDArray[np.float64]
    upper: NDArray[np.float64]
    origin: NDArray[np.float64]
    duration: float
    t_start: float
    weights: NDArray[np.float64]
    basis: NDArray[np.float64]
    offsets: NDArray[np.float64]


class _BezierConstants:
    """Time-independent pieces of the QP for one degree."""

    def __init__(self, degree: int) -> None:
        n = degree
        self.degree = n
        self.d1 = difference_matrix(n + 1, 1)
        self.d2 = difference_matrix(n + 1, 2)
        self.accel_gram = (
            self.d2.T @ bernstein_gram(n - 2) @ self.d2
        )  # int_0^1 (sum a_i b_i)^2 in c, unscaled


def build_bezier_qp(
    times: ArrayLike,
    positions: ArrayLike,
    settings: BezierPredictorSettings | None = None,
    _constants: _BezierConstants | None = None,
) -> BezierQP:
    """Assemble the Bezier-fit QP of METHOD 6.4 for a queue of observations.

    Args:
        times: (N,) strictly increasing observation times, s (N >= 2).
        positions: (N, 3) observed positions, m.
        settings: predictor settings (degree, horizon, weights, bounds).

    Returns:
        The QP, see :class:`BezierQP`.
    """
    cfg = settings or BezierPredictorSettings()
    const = _constants or _BezierConstants(cfg.degree)
    n = cfg.degree
    t = np.asarray(times, dtype=np.float64)
    p = np.asarray(positions, dtype=np.float64)
    if t.ndim != 1 or t.size < 2 or p.shape != (t.size, 3):
        raise ValueError(f"need (N,) times and (N, 3) positions with N >= 2, got {t.shape} and {p.shape}")
    if np.any(np.diff(t) <= 0):
        raise ValueError("times must be strictly increasing")
    tau = t - t[0]
    duration = float(tau[-1] + cfg.horizon_s)
    basis = bernstein_basis(n, tau / duration)
    weights = confidence_weights(t, cfg.confidence_kappa_s)
    origin = p[-1].copy()
    offsets = p - origin
    n_obs = t.size
    acc_scale = n * (n - 1) / duration**2
    smooth = cfg.smoothness_weight * n_obs * duration * acc_scale**2 * const.accel_gram
    hessian = 2.0 * ((basis * weights[:, None]).T @ basis + smooth)
    hessian = 0.5 * (hessian + hessian.T)
    gradient = -2.0 * (basis * weights[:, None]).T @ offsets
    ineq = np.vstack([(n / duration) * const.d1, acc_scale * const.d2])
    bound = np.concatenate([np.full(n, cfg.max_speed_mps), np.full(n - 1, cfg.max_accel_mps2)])
    return BezierQP(
        hessian=hessian,
        gradient=gradient,
        eq_matrix=basis[-1:].copy() if cfg.pass_through_newest else np.zeros((0, n + 1)),
        ineq_matrix=ineq,
        lower=-bound,
        upper=bound.copy(),
        origin=origin,
        duration=duration,
        t_start=float(t[0]),
        weights=weights,
        basis=basis,
        offsets=offsets,
    )


# ---------------------------------------------------------------------------------------------------
# Bezier predictor
# ---------------------------------------------------------------------------------------------------


_STATUS_BY_CORE = (
    PredictionStatus.UPDATED,
    PredictionStatus.NOT_READY,
    PredictionStatus.FALLBACK,
    PredictionStatus.REJECTED_NON_FINITE,
    PredictionStatus.REJECTED_TIME,
    PredictionStatus.REJECTED_OUTLIER,
)  # index: the C++ seqspa::PredictionStatus value


def _core_settings(cfg: BezierPredictorSettings) -> tuple[Any, Any]:
    """The C++ mirrors of ``cfg`` (seqspa._core.BezierPredictorSettings, ObservationGateSettings)."""
    from seqspa import _core

    core = _core.BezierPredictorSettings()
    for name in _CORE_FIELDS:
        setattr(core, name, getattr(cfg, name))
    gate = _core.ObservationGateSettings()
    for f in dataclasses.fields(cfg.gate):
        setattr(gate, f.name, getattr(cfg.gate, f.name))
    return core, gate


_CORE_FIELDS = tuple(
    f.name
    for f in dataclasses.fields(BezierPredictorSettings)
    if f.name not in ("gate", "assume_static_until_ready")
)


class BezierPredictor:
    """Fast-Tracker's Bezier QP predictor for one body (METHOD.md section 6).

    The gate, the queue, the QP (solved exactly by an active-set method) and the yaw fit run in C++
    (``seqspa._core.BezierPredictor``); this class builds the :class:`Motion` values.

    Args:
        settings: see :class:`BezierPredictorSettings`.

    Example:
        >>> pred = BezierPredictor()
        >>> for k in range(30):
        ...     result = pred.update(0.05 * k, [0.1 * 0.05 * k, 0.4, 0.05])
        >>> bool(abs(pred.motion.position(1.45 + 1.5)[0] - 0.295) < 1e-6)
        True
    """

    def __init__(self, settings: BezierPredictorSettings | None = None) -> None:
        from seqspa import _core

        self.settings = settings or BezierPredictorSettings()
        self._const = _BezierConstants(self.settings.degree)
        self._core = _core.BezierPredictor(*_core_settings(self.settings))
        self._motion: Motion | None = None
        self._last_qp: BezierQP | None = None

    # -- state -----------------------------------------------------------------------------------

    @property
    def motion(self) -> Motion | None:
        """The current prediction (None while not ready unless ``assume_static_until_ready``)."""
        return self._motion

    @property
    def ready(self) -> bool:
        """Whether at least ``min_observations`` observations are queued."""
        return bool(self._core.ready)

    @property
    def n_observations(self) -> int:
        """Number of queued observations."""
        return int(self._core.n_observations)

    @property
    def last_qp(self) -> BezierQP | None:
        """The QP of the latest successful fit (for inspection and tests; assembled on demand)."""
        if self._last_qp is None and self._core.fit_times.size:
            self._last_qp = build_bezier_qp(
                self._core.fit_times, self._core.fit_positions, self.settings, self._const
            )
        return self._last_qp

    def reset(self) -> None:
        """Forget every observation and the current Motion."""
        self._core.reset()
        self._motion = None

    # -- update ----------------------------------------------------------------------------------

    def update(self, t: float, position: ArrayLike, yaw: float | None = None) -> UpdateResult:
        """Add the observation (t, position, yaw) and refit.

        Args:
            t: observation time stamp, s (must increase from one accepted observation to the next).
            position: (3,) observed body centre in the world frame, m.
            yaw: observed yaw, rad, or None if the body's yaw is not tracked.

        Returns:
            The :class:`UpdateResult`; ``self.motion`` holds the same Motion.

        Raises:
            ValueError: if ``position`` does not have shape (3,) (NaN/inf values do not raise).
        """
        t_f, p, yaw_f = _parse_observation(t, position, yaw)
        return self._apply(self._core.update(t_f, p, yaw_f, yaw is not None), t_f, p)

    def _apply(self, out: Any, t: float, p: NDArray[np.float64]) -> UpdateResult:
        """The UpdateResult (and the new Motion) of the C++ update tuple ``out`` of observation (t, p)."""
        (code, error_m, cleared, outlier_restart, iterations, fallback, t_start, duration, t_observed) = out[
            :9
        ]
        status = _STATUS_BY_CORE[code]
        if not status.accepted:
            _LOG.debug("BezierPredictor: observation at t=%s rejected (%s)", t, status.value)
            return UpdateResult(status, self._motion)
        if outlier_restart:
            _LOG.warning(
                "prediction: %d outliers in a row; restarting the observation queue",
                self.settings.gate.outlier_reset_count,
            )
        error = None if math.isnan(error_m) else error_m
        if status is PredictionStatus.NOT_READY:
            self._motion = self._static_motion(t, p) if self.settings.assume_static_until_ready else None
            return UpdateResult(status, self._motion, error, cleared)
        if status is PredictionStatus.FALLBACK:
            _LOG.warning("BezierPredictor: QP not solved at t=%.3f s; holding the last velocity", t)
        else:
            self._last_qp = None  # a new fit: last_qp is assembled again when asked for
        yaw_ref, yaw_rate, residual_m, n_observations, points = out[9:]
        points.setflags(write=False)
        n = self.settings.degree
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
            "bezier_fallback" if fallback else "bezier",
        )
        return UpdateResult(status, self._motion, error, cleared, iterations)

    def _static_motion(self, t: float, p: NDArray[np.float64]) -> Motion:
        yaw = self._core.static_yaw()
        return Motion.static(
            p,
            t,
            yaw=None if math.isnan(yaw) else float(yaw),
            horizon_s=self.settings.horizon_s,
            degree=self.settings.degree,
        )


def update_bezier_predictors(
    predictors: Sequence[BezierPredictor],
    times: ArrayLike,
    positions: ArrayLike,
    yaws: Sequence[float | None],
) -> list[UpdateResult]:
    """Update every tracked body in one C++ call: predictors[k] gets observation k.

    The same results as ``[p.update(t, q, y) for p, t, q, y in zip(...)]`` (in that order; a predictor
    may appear more than once).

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

    return update_each(_core.update_bezier_predictors, predictors, times, positions, yaws)


def update_each(
    core_update: Any,
    predictors: Sequence[Any],
    times: ArrayLike,
    positions: ArrayLike,
    yaws: Sequence[float | None],
) -> list[UpdateResult]:
    """One batch C++ update (``core_update(cores, t, p, yaw_values, has_yaw)``) of predictors with a
    ``_core`` and an ``_apply``: the checks and conversions of :func:`update_bezier_predictors`."""
    k = len(predictors)
    t = np.asarray(times, dtype=np.float64).reshape(-1)
    p = np.asarray(positions, dtype=np.float64)
    if t.shape != (k,) or p.shape != (k, 3) or len(yaws) != k:
        raise ValueError(
            f"need k = {k} times, (k, 3) positions and k yaws, got {t.shape}, {p.shape} and {len(yaws)}"
        )
    has_yaw = [y is not None for y in yaws]
    yaw_values = np.array([math.nan if y is None else float(y) for y in yaws], dtype=np.float64)
    outs = core_update([pred._core for pred in predictors], t, p, yaw_values, has_yaw)
    return [
        pred._apply(out, float(t[i]), p[i])
        for i, (pred, out) in enumerate(zip(predictors, outs, strict=True))
    ]
