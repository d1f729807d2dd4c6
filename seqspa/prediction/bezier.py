"""The Bezier QP predictor (Fast-Tracker, METHOD.md section 6): settings, QP assembly, predictor."""

from __future__ import annotations

import logging
import math
from collections import deque
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from seqspa.prediction.bernstein import bernstein_basis, bernstein_gram, confidence_weights, difference_matrix
from seqspa.prediction.motion import Motion
from seqspa.prediction.observations import (
    ObservationGateSettings,
    PredictionStatus,
    UpdateResult,
    _check_positive,
    _clip_yaw_rate,
    _Gate,
    _parse_observation,
)

_LOG = logging.getLogger("seqspa")

__all__ = ["BezierPredictor", "BezierPredictorSettings", "BezierQP", "build_bezier_qp"]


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
    qp_eps_abs: float = 1e-9  # ProxQP absolute tolerance (primal/dual residuals), m-scaled units
    qp_max_iter: int = 200  # ProxQP iteration cap per axis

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


def _unconstrained_minimum(qp: BezierQP) -> tuple[NDArray[np.float64], NDArray[np.bool_]]:
    """The minimum x (n + 1, 3) of the QP without its bounds (H x = -g, all three axes in one solve),
    and per axis whether it lies strictly inside the bounds (3,): then it is the QP's minimum too.

    Usually no bound is active (a body slower than v_max, and smooth), and this replaces ProxQP."""
    try:
        x = np.linalg.solve(qp.hessian, -qp.gradient)
    except np.linalg.LinAlgError:  # not positive definite (cannot happen with N >= 3): ProxQP decides
        return np.zeros_like(qp.gradient), np.zeros(3, dtype=bool)
    cx = qp.ineq_matrix @ x
    inside = np.asarray(((cx > qp.lower[:, None]) & (cx < qp.upper[:, None])).all(axis=0), dtype=bool)
    return np.asarray(x, dtype=np.float64), inside


def _refit_control_points(
    motion: Motion, t_start: float, duration: float, degree: int
) -> NDArray[np.float64]:
    """Control points on [t_start, t_start + duration] of the polynomial behind ``motion``'s curve.

    Used as the QP warm start: the previous curve re-expressed on the new time window (the polynomial,
    not the linear pieces, is extended where the windows differ).
    """
    s_new = np.linspace(0.0, 1.0, degree + 1)
    s_old = (t_start + s_new * duration - motion.t_start) / motion.duration
    values = bernstein_basis(motion.degree, s_old) @ motion.control_points
    return np.asarray(np.linalg.solve(bernstein_basis(degree, s_new), values), dtype=np.float64)


# ---------------------------------------------------------------------------------------------------
# Bezier predictor
# ---------------------------------------------------------------------------------------------------


class BezierPredictor:
    """Fast-Tracker's Bezier QP predictor for one body (METHOD.md section 6).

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
        from proxsuite import proxqp

        self.settings = settings or BezierPredictorSettings()
        cfg = self.settings
        self._proxqp = proxqp
        self._const = _BezierConstants(cfg.degree)
        self._gate = _Gate(cfg.gate)
        n_var, n_in = cfg.degree + 1, 2 * cfg.degree - 1
        self._n_eq = 1 if cfg.pass_through_newest else 0
        self._qps = []
        for _ in range(3):
            qp = proxqp.dense.QP(n_var, self._n_eq, n_in)
            qp.settings.eps_abs = cfg.qp_eps_abs
            qp.settings.eps_rel = 0.0
            qp.settings.max_iter = cfg.qp_max_iter
            qp.settings.initial_guess = proxqp.InitialGuess.WARM_START
            qp.settings.verbose = False
            self._qps.append(qp)
        self._qp_initialised = [False, False, False]
        self._times: deque[float] = deque(maxlen=cfg.queue_size)
        self._positions: deque[NDArray[np.float64]] = deque(maxlen=cfg.queue_size)
        self._yaws: deque[float] = deque(maxlen=cfg.queue_size)
        self._motion: Motion | None = None
        self._duals: list[tuple[NDArray[np.float64], NDArray[np.float64]]] | None = None
        self.last_qp: BezierQP | None = None
        """The QP of the latest successful fit (for inspection and tests)."""

    # -- state -----------------------------------------------------------------------------------

    @property
    def motion(self) -> Motion | None:
        """The current prediction (None while not ready unless ``assume_static_until_ready``)."""
        return self._motion

    @property
    def ready(self) -> bool:
        """Whether at least ``min_observations`` observations are queued."""
        return len(self._times) >= self.settings.min_observations

    @property
    def n_observations(self) -> int:
        """Number of queued observations."""
        return len(self._times)

    def reset(self) -> None:
        """Forget every observation and the current Motion."""
        self._clear_queue()
        self._gate.reset()

    def _clear_queue(self) -> None:
        self._times.clear()
        self._positions.clear()
        self._yaws.clear()
        self._motion = None
        self._duals = None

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
        rejection, restart = self._gate.check(t_f, p, yaw_f, yaw is not None)
        if rejection is not None:
            _LOG.debug("BezierPredictor: observation at t=%s rejected (%s)", t, rejection.value)
            return UpdateResult(rejection, self._motion)
        error = None
        if restart:
            self._clear_queue()
        elif self._motion is not None and self._motion.source != "static":
            error = self._motion.prediction_error(t_f, p)
        self._times.append(t_f)
        self._positions.append(p)
        self._yaws.append(yaw_f)
        if not self.ready:
            self._motion = self._static_motion() if self.settings.assume_static_until_ready else None
            return UpdateResult(PredictionStatus.NOT_READY, self._motion, error, restart)
        status, iterations = self._fit()
        return UpdateResult(status, self._motion, error, restart, iterations)

    def _static_motion(self) -> Motion:
        yaw_ref, _ = self._fit_yaw(np.asarray(self._times), np.ones(len(self._times)))
        return Motion.static(
            self._positions[-1],
            self._times[-1],
            yaw=yaw_ref,
            horizon_s=self.settings.horizon_s,
            degree=self.settings.degree,
        )

    def _fit_yaw(
        self, times: NDArray[np.float64], weights: NDArray[np.float64]
    ) -> tuple[float | None, float]:
        yaws = np.asarray(self._yaws)
        ok = np.isfinite(yaws)
        if not np.any(ok):
            return None, 0.0
        y = np.unwrap(yaws[ok])
        if self.settings.yaw_model == "hold" or ok.sum() < 3:
            return float(y[-1]), 0.0
        tt = times[ok] - times[-1]
        w = weights[ok]
        # weighted line fit y = a + b * tt (tt <= 0), evaluated at the newest observation time
        sw, st, sy = w.sum(), (w * tt).sum(), (w * y).sum()
        stt, sty = (w * tt * tt).sum(), (w * tt * y).sum()
        det = sw * stt - st * st
        if det <= 1e-12 * max(sw * stt, 1e-300):
            return float(y[-1]), 0.0
        rate = (sw * sty - st * sy) / det
        rate = _clip_yaw_rate(rate, self.settings.max_yaw_rate_radps)
        intercept = (sy - rate * st) / sw
        # keep the reference on the same branch as the newest observation's raw yaw
        return float(intercept + (yaws[ok][-1] - y[-1])), float(rate)

    def _fit(self) -> tuple[PredictionStatus, int]:
        cfg = self.settings
        times = np.fromiter(self._times, dtype=np.float64, count=len(self._times))
        positions = np.array(self._positions)
        qp = build_bezier_qp(times, positions, cfg, self._const)
        n_var = cfg.degree + 1
        free = _unconstrained_minimum(qp) if self._n_eq == 0 else None
        x0 = None
        zero_b = np.zeros(self._n_eq)
        ctrl = np.empty((n_var, 3))
        duals = []
        iterations = 0
        ok = True
        solved = self._proxqp.QPSolverOutput.PROXQP_SOLVED
        for axis, solver in enumerate(self._qps):
            if free is not None and free[1][axis]:  # no bound active: the QP's minimum, exactly
                ctrl[:, axis] = free[0][:, axis]
                duals.append((np.zeros(self._n_eq), np.zeros(qp.lower.size)))
                continue
            if x0 is None:  # warm start: the previous curve on the new window, in the new origin
                x0 = np.zeros((n_var, 3))
                if self._motion is not None and self._motion.source == "bezier":
                    x0 = _refit_control_points(self._motion, qp.t_start, qp.duration, cfg.degree) - qp.origin
            g = qp.gradient[:, axis].copy()
            if not self._qp_initialised[axis]:
                self._qp_initialised[axis] = True
                solver.init(qp.hessian, g, qp.eq_matrix, zero_b, qp.ineq_matrix, qp.lower, qp.upper)
            else:
                solver.update(
                    H=qp.hessian, g=g, A=qp.eq_matrix, b=zero_b, C=qp.ineq_matrix, l=qp.lower, u=qp.upper
                )
            if self._duals is not None:
                y0, z0 = self._duals[axis]
            else:
                y0, z0 = np.zeros(self._n_eq), np.zeros(qp.lower.size)
            solver.solve(np.ascontiguousarray(x0[:, axis]), y0, z0)
            res = solver.results
            iterations += int(res.info.iter)
            x = np.asarray(res.x, dtype=np.float64)
            if res.info.status != solved or not np.all(np.isfinite(x)):
                ok = False
                break
            ctrl[:, axis] = x
            duals.append((np.array(res.y, dtype=np.float64), np.array(res.z, dtype=np.float64)))
        yaw_ref, yaw_rate = self._fit_yaw(times, qp.weights)
        if not ok:
            self._duals = None
            self._motion = self._fallback_motion(times, positions, yaw_ref, yaw_rate)
            _LOG.warning("BezierPredictor: QP not solved at t=%.3f s; holding the last velocity", times[-1])
            return PredictionStatus.FALLBACK, iterations
        self._duals = duals
        fit = qp.basis @ ctrl - qp.offsets
        residual = math.sqrt(float((qp.weights * (fit**2).sum(axis=1)).sum() / qp.weights.sum()))
        self.last_qp = qp
        self._motion = Motion(
            ctrl + qp.origin,
            t_start=qp.t_start,
            duration=qp.duration,
            t_observed=float(times[-1]),
            yaw_ref=yaw_ref,
            yaw_rate=yaw_rate,
            residual_m=residual,
            n_observations=times.size,
            source="bezier",
        )
        return PredictionStatus.UPDATED, iterations

    def _fallback_motion(
        self,
        times: NDArray[np.float64],
        positions: NDArray[np.float64],
        yaw_ref: float | None,
        yaw_rate: float,
    ) -> Motion:
        """Newest position with the previous Motion's velocity there (zero if none), clipped to v_max."""
        cfg = self.settings
        velocity = np.zeros(3)
        if self._motion is not None:
            velocity = np.clip(self._motion.velocity(float(times[-1])), -cfg.max_speed_mps, cfg.max_speed_mps)
        return Motion.from_polynomial(
            np.vstack([positions[-1], velocity]),
            t_start=float(times[-1]),
            duration=cfg.horizon_s,
            degree=cfg.degree,
            yaw_ref=yaw_ref,
            yaw_rate=yaw_rate,
            n_observations=times.size,
            source="bezier_fallback",
        )
