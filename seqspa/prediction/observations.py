"""Observation handling shared by both predictors: update status and result, input validation, the
outlier / time gate."""

from __future__ import annotations

import enum
import logging
import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from seqspa.prediction.motion import Motion

_LOG = logging.getLogger("seqspa")

__all__ = ["ObservationGate", "ObservationGateSettings", "PredictionStatus", "UpdateResult"]


# ---------------------------------------------------------------------------------------------------
# Status and results
# ---------------------------------------------------------------------------------------------------


class PredictionStatus(enum.Enum):
    """Outcome of one ``update``."""

    UPDATED = "updated"  # observation accepted and the Motion refitted
    NOT_READY = "not_ready"  # observation accepted; fewer than min_observations queued, no prediction yet
    FALLBACK = "fallback"  # accepted, but the QP failed: Motion = newest position + held velocity
    REJECTED_NON_FINITE = "rejected_non_finite"  # NaN/inf time, position or yaw; ignored
    REJECTED_TIME = "rejected_time"  # time stamp not after the previous accepted one; ignored
    REJECTED_OUTLIER = "rejected_outlier"  # jump faster than outlier_speed_mps; ignored

    @property
    def accepted(self) -> bool:
        """Whether the observation entered the predictor."""
        return self in (PredictionStatus.UPDATED, PredictionStatus.NOT_READY, PredictionStatus.FALLBACK)


@dataclass(frozen=True)
class UpdateResult:
    """What one ``update`` did.

    Attributes:
        status: see :class:`PredictionStatus`.
        motion: the predictor's current Motion after this update (None while not ready, unless
            ``assume_static_until_ready``). A rejected observation leaves it unchanged.
        prediction_error_m: ||p_obs - P_prev(t_obs)||, m, with P_prev the Motion held *before* this
            observation (METHOD 10.1); None if there was none or the observation was rejected.
        queue_cleared: True if a time gap > max_gap_s (or a run of outliers) restarted the queue.
        qp_iterations: active-set working-set changes over the three axes (0: no bound was active).
    """

    status: PredictionStatus
    motion: Motion | None
    prediction_error_m: float | None = None
    queue_cleared: bool = False
    qp_iterations: int = 0


# ---------------------------------------------------------------------------------------------------
# Settings
# ---------------------------------------------------------------------------------------------------


def _check_positive(obj: object, names: tuple[str, ...]) -> None:
    for name in names:
        value = getattr(obj, name)
        if not (isinstance(value, int | float) and math.isfinite(value) and value > 0):
            raise ValueError(f"{type(obj).__name__}.{name} must be a finite number > 0, got {value!r}")


# ---------------------------------------------------------------------------------------------------
# Observation gate: validation shared by both predictors
# ---------------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class ObservationGateSettings:
    """Which observations enter a predictor (METHOD 6.6 plus outlier rejection); shared by both."""

    max_gap_s: float = 0.5  # a time gap larger than this restarts the predictor, s
    min_time_step_s: float = 1e-4  # a stamp closer than this to the previous one counts as repeated, s
    outlier_speed_mps: float = 2.0  # a jump faster than this from the last accepted sample is an outlier, m/s
    outlier_margin_m: float = 0.02  # distance always allowed on top of outlier_speed_mps * dt (noise), m
    outlier_reset_count: int = 5  # this many outliers in a row: the body really moved; restart

    def __post_init__(self) -> None:
        _check_positive(self, ("max_gap_s", "min_time_step_s", "outlier_speed_mps", "outlier_reset_count"))
        if self.outlier_margin_m < 0:
            raise ValueError(
                f"ObservationGateSettings.outlier_margin_m must be >= 0, got {self.outlier_margin_m}"
            )


def _parse_observation(
    t: float, position: ArrayLike, yaw: float | None
) -> tuple[float, NDArray[np.float64], float]:
    """Shape-check (raising) and convert; finiteness is checked by the gate (not raising)."""
    p = np.asarray(position, dtype=np.float64)
    if p.shape != (3,):
        raise ValueError(f"position must have shape (3,), got {p.shape}")
    return float(t), p.copy(), (math.nan if yaw is None else float(yaw))


class ObservationGate:
    """Decides whether an observation enters a predictor (METHOD 6.6 plus outlier rejection)."""

    def __init__(self, settings: ObservationGateSettings) -> None:
        self._max_gap = settings.max_gap_s
        self._min_step = settings.min_time_step_s
        self._speed = settings.outlier_speed_mps
        self._margin = settings.outlier_margin_m
        self._reset_count = settings.outlier_reset_count
        self.reset()

    def reset(self) -> None:
        self.last_t: float | None = None
        self.last_p: NDArray[np.float64] | None = None
        self.outlier_run = 0

    def check(
        self, t: float, p: NDArray[np.float64], yaw: float, has_yaw: bool
    ) -> tuple[PredictionStatus | None, bool]:
        """Return (rejection status or None, restart the queue?). Updates the gate state on accept."""
        if not (math.isfinite(t) and np.all(np.isfinite(p)) and (not has_yaw or math.isfinite(yaw))):
            return PredictionStatus.REJECTED_NON_FINITE, False
        restart = False
        if self.last_t is not None and self.last_p is not None:
            dt = t - self.last_t
            if dt < self._min_step:
                return PredictionStatus.REJECTED_TIME, False
            if dt > self._max_gap:
                restart = True
            elif float(np.linalg.norm(p - self.last_p)) > self._speed * dt + self._margin:
                self.outlier_run += 1
                if self.outlier_run < self._reset_count:
                    return PredictionStatus.REJECTED_OUTLIER, False
                _LOG.warning(
                    "prediction: %d outliers in a row; restarting the observation queue", self.outlier_run
                )
                restart = True
        self.outlier_run = 0
        self.last_t, self.last_p = t, p
        return None, restart
