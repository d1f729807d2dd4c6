"""The constant-velocity / constant-acceleration Kalman filter baseline predictor: settings and predictor."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from seqspa.prediction.motion import Motion
from seqspa.prediction.observations import (
    ObservationGate,
    ObservationGateSettings,
    PredictionStatus,
    UpdateResult,
    _check_positive,
    _parse_observation,
)

__all__ = ["KalmanPredictor", "KalmanPredictorSettings"]


# ---------------------------------------------------------------------------------------------------
# Settings
# ---------------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class KalmanPredictorSettings:
    """Settings of :class:`KalmanPredictor` (our baseline; not in the seed).

    The process-noise defaults were chosen to give the baseline its best showing: a sweep on the
    benchmark's motion families (``seqspa.bench.prediction``, seed 1, 12 trials per family) over
    accel_psd in {1e-5, 3e-5, 1e-4, 3e-4, 1e-3, 3e-3} and jerk_psd in {1e-5, 1e-4, 1e-3}, keeping the
    value with the lowest sum over the families of the mean 1.5 s error. The measurement noise is the
    simulator's (2 mm, 1 deg), so the filter knows the true noise level.
    """

    model: str = (
        "cv"  # "cv": constant velocity (white acceleration); "ca": constant acceleration (white jerk)
    )
    min_observations: int = 10  # observations needed before predicting (as the Bezier predictor)
    degree: int = 5  # Bezier degree of the exported Motion (>= 2 represents the extrapolation exactly)
    horizon_s: float = 1.5  # extrapolation horizon; a straight line from the end velocity after it, s
    position_noise_m: float = 0.002  # measurement noise std per axis, m
    accel_psd: float = 1e-4  # cv: white-acceleration spectral density, m^2/s^3
    jerk_psd: float = 1e-5  # ca: white-jerk spectral density, m^2/s^5
    initial_speed_std_mps: float = 0.3  # prior std of each velocity component, m/s
    initial_accel_std_mps2: float = 1.0  # prior std of each acceleration component (ca), m/s^2
    yaw_noise_rad: float = 0.0175  # yaw measurement noise std, rad (1 deg)
    yaw_rate_psd: float = 1e-3  # white yaw-acceleration spectral density, rad^2/s^3
    initial_yaw_rate_std_radps: float = 1.0  # prior std of the yaw rate, rad/s
    gate: ObservationGateSettings = field(default_factory=ObservationGateSettings)  # input checks
    assume_static_until_ready: bool = False  # while not ready, report Motion.static at the latest pose

    def __post_init__(self) -> None:
        _check_positive(
            self,
            (
                "min_observations",
                "degree",
                "horizon_s",
                "position_noise_m",
                "accel_psd",
                "jerk_psd",
                "initial_speed_std_mps",
                "initial_accel_std_mps2",
                "yaw_noise_rad",
                "yaw_rate_psd",
                "initial_yaw_rate_std_radps",
            ),
        )
        if self.model not in ("cv", "ca"):
            raise ValueError(f"KalmanPredictorSettings.model must be 'cv' or 'ca', got {self.model!r}")
        if self.degree < 2:
            raise ValueError(f"KalmanPredictorSettings.degree must be >= 2, got {self.degree}")


# ---------------------------------------------------------------------------------------------------
# Kalman baseline
# ---------------------------------------------------------------------------------------------------


def _kalman_model(order: int, dt: float, psd: float) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Transition F and process covariance Q of a white-noise integrator chain (state p, v[, a])."""
    if order == 2:
        f = np.array([[1.0, dt], [0.0, 1.0]])
        q = psd * np.array([[dt**3 / 3, dt**2 / 2], [dt**2 / 2, dt]])
    else:
        f = np.array([[1.0, dt, dt**2 / 2], [0.0, 1.0, dt], [0.0, 0.0, 1.0]])
        q = psd * np.array(
            [
                [dt**5 / 20, dt**4 / 8, dt**3 / 6],
                [dt**4 / 8, dt**3 / 3, dt**2 / 2],
                [dt**3 / 6, dt**2 / 2, dt],
            ]
        )
    return f, q


class KalmanPredictor:
    """Constant-velocity (or constant-acceleration) Kalman filter baseline, same interface as
    :class:`BezierPredictor`.

    The three position axes are independent filters with the same noise, so they share one covariance;
    yaw (when observed) has its own constant-rate filter. The Motion extrapolates the filtered state
    (p + v tau [+ a tau^2 / 2]) over ``horizon_s`` as a Bezier curve (exact), then a straight line from
    its end velocity, like the Bezier predictor.

    Args:
        settings: see :class:`KalmanPredictorSettings`.
    """

    def __init__(self, settings: KalmanPredictorSettings | None = None) -> None:
        self.settings = settings or KalmanPredictorSettings()
        cfg = self.settings
        self._order = 2 if cfg.model == "cv" else 3
        self._gate = ObservationGate(cfg.gate)
        self._psd = cfg.accel_psd if cfg.model == "cv" else cfg.jerk_psd
        self.reset()

    @property
    def motion(self) -> Motion | None:
        """The current prediction (None while not ready unless ``assume_static_until_ready``)."""
        return self._motion

    @property
    def ready(self) -> bool:
        """Whether at least ``min_observations`` observations were filtered since the last reset."""
        return self._count >= self.settings.min_observations

    @property
    def n_observations(self) -> int:
        """Observations filtered since the last reset."""
        return self._count

    def reset(self) -> None:
        """Forget every observation and the current Motion."""
        self._gate.reset()
        self._restart()

    def _restart(self) -> None:
        self._count = 0
        self._t: float | None = None
        self._x: NDArray[np.float64] = np.zeros((self._order, 3))
        self._cov: NDArray[np.float64] = np.zeros((self._order, self._order))
        self._yaw_x: NDArray[np.float64] | None = None
        self._yaw_t: float | None = None
        self._yaw_cov: NDArray[np.float64] = np.zeros((2, 2))
        self._innovation = 0.0
        self._motion: Motion | None = None

    def update(self, t: float, position: ArrayLike, yaw: float | None = None) -> UpdateResult:
        """Filter the observation (t, position, yaw); same contract as :meth:`BezierPredictor.update`."""
        t_f, p, yaw_f = _parse_observation(t, position, yaw)
        rejection, restart = self._gate.check(t_f, p, yaw_f, yaw is not None)
        if rejection is not None:
            return UpdateResult(rejection, self._motion)
        error = None
        if restart:
            self._restart()
        elif self._motion is not None and self._motion.source != "static":
            error = self._motion.prediction_error(t_f, p)
        self._filter(t_f, p, yaw_f)
        cfg = self.settings
        if not self.ready:
            self._motion = (
                Motion.static(p, t_f, yaw=self._yaw_value(), horizon_s=cfg.horizon_s, degree=cfg.degree)
                if cfg.assume_static_until_ready
                else None
            )
            return UpdateResult(PredictionStatus.NOT_READY, self._motion, error, restart)
        coeffs = self._x.copy()
        if self._order == 3:
            coeffs[2] *= 0.5
        yaw_ref = self._yaw_value()
        yaw_rate = 0.0 if self._yaw_x is None else float(self._yaw_x[1])
        self._motion = Motion.from_polynomial(
            coeffs,
            t_start=t_f,
            duration=cfg.horizon_s,
            degree=cfg.degree,
            yaw_ref=yaw_ref,
            yaw_rate=yaw_rate,
            residual_m=self._innovation,
            n_observations=self._count,
            source=f"kalman_{cfg.model}",
        )
        return UpdateResult(PredictionStatus.UPDATED, self._motion, error, restart)

    def _yaw_value(self) -> float | None:
        return None if self._yaw_x is None else float(self._yaw_x[0])

    def _filter(self, t: float, p: NDArray[np.float64], yaw: float) -> None:
        cfg = self.settings
        r = cfg.position_noise_m**2
        if self._t is None:
            self._x[:] = 0.0
            self._x[0] = p
            prior = [r, cfg.initial_speed_std_mps**2, cfg.initial_accel_std_mps2**2][: self._order]
            self._cov = np.diag(prior)
            self._innovation = 0.0
        else:
            dt = t - self._t
            f, q = _kalman_model(self._order, dt, self._psd)
            self._x = f @ self._x
            self._cov = f @ self._cov @ f.T + q
            innovation = p - self._x[0]
            s = self._cov[0, 0] + r
            gain = self._cov[:, 0] / s
            self._x = self._x + np.outer(gain, innovation)
            self._cov = self._cov - np.outer(gain, self._cov[0])
            self._cov = 0.5 * (self._cov + self._cov.T)
            self._innovation = float(np.linalg.norm(innovation))
        if math.isfinite(yaw):
            self._filter_yaw(t, yaw)
        self._t = t
        self._count += 1

    def _filter_yaw(self, t: float, yaw: float) -> None:
        cfg = self.settings
        r = cfg.yaw_noise_rad**2
        if self._yaw_x is None or self._yaw_t is None:
            self._yaw_x = np.array([yaw, 0.0])
            self._yaw_cov = np.diag([r, cfg.initial_yaw_rate_std_radps**2])
            self._yaw_t = t
            return
        f, q = _kalman_model(2, t - self._yaw_t, cfg.yaw_rate_psd)
        self._yaw_t = t
        x = f @ self._yaw_x
        cov = f @ self._yaw_cov @ f.T + q
        innovation = (yaw - x[0] + math.pi) % (2 * math.pi) - math.pi  # unwrap against the prediction
        gain = cov[:, 0] / (cov[0, 0] + r)
        self._yaw_x = x + gain * innovation
        self._yaw_cov = cov - np.outer(gain, cov[0])
