"""Motion: the one representation of a predicted trajectory (a Bezier curve, a linear tail, yaw)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from seqspa.arrays import real_array
from seqspa.prediction.bernstein import bernstein_basis, polynomial_to_bezier

__all__ = ["Motion", "prediction_error"]


# ---------------------------------------------------------------------------------------------------
# Motion: the one representation of a predicted trajectory
# ---------------------------------------------------------------------------------------------------


def _readonly(a: ArrayLike, shape: tuple[int, ...] | None, name: str) -> NDArray[np.float64]:
    arr = real_array(a, name)  # a copy
    if shape is not None and arr.shape != shape:
        raise ValueError(f"{name} must have shape {shape}, got {arr.shape}")
    return _freeze_finite(arr, name)


def _freeze_finite(arr: NDArray[np.float64], name: str) -> NDArray[np.float64]:
    """arr made read-only; ValueError if it holds NaN or inf."""
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be finite, got {arr}")
    arr.setflags(write=False)
    return arr


@dataclass(frozen=True, eq=False)
class Motion:
    """A predicted trajectory of one body: a Bezier curve, a linear tail after it, and optional yaw.

    With n = degree, T = ``duration``, c_i the control points and s = (t - t_start) / T:

    - t_start <= t <= t_end: P(t) = sum_i c_i b_i^n(s) (the Bezier curve);
    - t > t_end: P(t) = P(t_end) + v_end (t - t_end), v_end = (n / T)(c_n - c_{n-1}) (METHOD 6.5);
    - t < t_start: P(t) = P(t_start) + v_start (t - t_start), v_start = (n / T)(c_1 - c_0).

    Velocity and acceleration follow (acceleration is 0 on the two straight pieces). Yaw, when
    present: yaw(t) = yaw_ref + yaw_rate (t - t_observed), unwrapped (not limited to [-pi, pi]).

    The predictor's output is meaningful from ``t_observed`` on (the newest observation it used);
    the curve before that is the fit to past observations.

    Attributes:
        control_points: (n + 1, 3) Bezier control points in the world frame, m.
        t_start: absolute time of the curve's local zero (s = 0), s.
        duration: curve duration T = T_h + T_p, s (> 0).
        t_observed: time of the newest observation the prediction used, s.
        yaw_ref: yaw at ``t_observed``, rad; None when the body's yaw is not predicted.
        yaw_rate: constant yaw rate, rad/s.
        residual_m: fit quality, m. Bezier: weighted RMS distance between the curve and the queued
            observations (weights w_j). Kalman: norm of the last measurement innovation. Static: 0.
        n_observations: number of observations behind this prediction.
        source: "bezier", "bezier_fallback", "kalman_cv", "kalman_ca", "static" or "constant_velocity"
            (the framework's constant-velocity target model).
    """

    control_points: NDArray[np.float64]
    t_start: float
    duration: float
    t_observed: float
    yaw_ref: float | None = None
    yaw_rate: float = 0.0
    residual_m: float = 0.0
    n_observations: int = 0
    source: str = "bezier"
    _deriv1: NDArray[np.float64] = field(init=False, repr=False)
    _deriv2: NDArray[np.float64] = field(init=False, repr=False)

    def __post_init__(self) -> None:
        ctrl = real_array(self.control_points, "Motion.control_points")
        if ctrl.ndim != 2 or ctrl.shape[1] != 3 or ctrl.shape[0] < 2:
            raise ValueError(f"Motion.control_points must have shape (n + 1, 3), n >= 1; got {ctrl.shape}")
        ctrl = _freeze_finite(ctrl, "Motion.control_points")
        for name in ("t_start", "duration", "t_observed", "yaw_rate", "residual_m"):
            value = float(getattr(self, name))
            if not math.isfinite(value):
                raise ValueError(f"Motion.{name} must be finite, got {value}")
            object.__setattr__(self, name, value)
        if self.duration <= 0.0:
            raise ValueError(f"Motion.duration must be > 0 s, got {self.duration}")
        if self.yaw_ref is not None:
            yaw = float(self.yaw_ref)
            if not math.isfinite(yaw):
                raise ValueError(f"Motion.yaw_ref must be finite or None, got {yaw}")
            object.__setattr__(self, "yaw_ref", yaw)
        n = ctrl.shape[0] - 1
        d1 = (n / self.duration) * np.diff(ctrl, axis=0)
        d2 = (n - 1) / self.duration * np.diff(d1, axis=0) if n >= 2 else np.zeros((1, 3))
        d1.setflags(write=False)
        d2.setflags(write=False)
        object.__setattr__(self, "control_points", ctrl)
        object.__setattr__(self, "_deriv1", d1)
        object.__setattr__(self, "_deriv2", d2)

    # -- constructors ----------------------------------------------------------------------------

    @classmethod
    def static(
        cls,
        position: ArrayLike,
        t: float,
        yaw: float | None = None,
        horizon_s: float = 1.5,
        degree: int = 5,
    ) -> Motion:
        """A body at rest at ``position`` (bodies known to be static, or not yet predicted).

        Args:
            position: (3,) position, m.
            t: time of the observation, s (becomes ``t_start`` and ``t_observed``).
            yaw: yaw, rad, or None.
            horizon_s: nominal curve duration, s (irrelevant to the values: the body does not move).
            degree: Bezier degree of the representation.
        """
        p = _readonly(position, (3,), "position")
        return cls.from_polynomial(
            p[None, :],
            t_start=t,
            duration=horizon_s,
            t_observed=t,
            degree=degree,
            yaw_ref=yaw,
            source="static",
        )

    @classmethod
    def _trusted(
        cls,
        control_points: NDArray[np.float64],
        deriv1: NDArray[np.float64],
        deriv2: NDArray[np.float64],
        t_start: float,
        duration: float,
        t_observed: float,
        yaw_ref: float | None,
        yaw_rate: float,
        residual_m: float,
        n_observations: int,
        source: str,
    ) -> Motion:
        """A Motion from values the C++ predictor already checked and computed, set unchecked and
        uncopied: finite floats, duration > 0 s, read-only (n + 1, 3) control points (n >= 2) and
        their (n, 3) and (n - 1, 3) derivative control points as :meth:`__post_init__` makes them."""
        motion = object.__new__(cls)
        values = (
            control_points,
            t_start,
            duration,
            t_observed,
            yaw_ref,
            yaw_rate,
            residual_m,
            n_observations,
        )
        # one dict update instead of a frozen __setattr__ per field (the predictors' hot path)
        motion.__dict__.update(zip(_MOTION_FIELDS, values + (source, deriv1, deriv2), strict=True))
        return motion

    @classmethod
    def from_polynomial(
        cls,
        coefficients: ArrayLike,
        t_start: float,
        duration: float,
        t_observed: float | None = None,
        degree: int = 5,
        **kwargs: Any,
    ) -> Motion:
        """The Motion whose curve is P(t) = sum_k a_k (t - t_start)^k on [t_start, t_start + duration].

        Args:
            coefficients: (m + 1, 3) power-basis coefficients a_0 (m), a_1 (m/s), a_2 (m/s^2), ...;
                m <= degree.
            t_start: s.
            duration: s (> 0).
            t_observed: s; defaults to ``t_start``.
            degree: Bezier degree n of the representation.
            **kwargs: the remaining :class:`Motion` fields (yaw_ref, yaw_rate, residual_m, ...).
        """
        ctrl = polynomial_to_bezier(coefficients, duration, degree)
        return cls(
            ctrl,
            t_start=t_start,
            duration=duration,
            t_observed=t_start if t_observed is None else t_observed,
            **kwargs,
        )

    @classmethod
    def from_arrays(cls, arrays: dict[str, Any]) -> Motion:
        """Inverse of :meth:`to_arrays` (extra keys such as ``t_end`` are checked, not needed)."""
        motion = cls(
            np.asarray(arrays["control_points"]),
            t_start=float(arrays["t_start"]),
            duration=float(arrays["duration"]),
            t_observed=float(arrays.get("t_observed", arrays["t_start"])),
            yaw_ref=None if arrays.get("yaw_ref") is None else float(arrays["yaw_ref"]),
            yaw_rate=float(arrays.get("yaw_rate", 0.0)),
            residual_m=float(arrays.get("residual_m", 0.0)),
            n_observations=int(arrays.get("n_observations", 0)),
            source=str(arrays.get("source", "bezier")),
        )
        if "t_end" in arrays and abs(float(arrays["t_end"]) - motion.t_end) > 1e-9:
            raise ValueError("arrays['t_end'] disagrees with t_start + duration")
        return motion

    # -- derived quantities ----------------------------------------------------------------------

    @property
    def degree(self) -> int:
        """Bezier degree n."""
        return int(self.control_points.shape[0] - 1)

    @property
    def t_end(self) -> float:
        """End of the curve t_e = t_start + duration, s; the linear tail starts here."""
        return self.t_start + self.duration

    @property
    def horizon_s(self) -> float:
        """Prediction horizon beyond the newest observation, t_end - t_observed, s."""
        return self.t_end - self.t_observed

    @property
    def tail_velocity(self) -> NDArray[np.float64]:
        """(3,) velocity of the linear tail, (n / T)(c_n - c_{n-1}), m/s."""
        return self._deriv1[-1].copy()

    @property
    def has_yaw(self) -> bool:
        """Whether this Motion predicts yaw."""
        return self.yaw_ref is not None

    def to_arrays(self) -> dict[str, Any]:
        """The compact representation the C++ planner evaluates (the same one :meth:`position` uses).

        Returns:
            ``control_points`` (n + 1, 3) m, ``t_start`` s, ``duration`` s, ``t_end`` s,
            ``tail_velocity`` (3,) m/s, ``t_observed`` s, ``yaw_ref`` rad or None, ``yaw_rate`` rad/s,
            ``residual_m`` m, ``n_observations``, ``source``. The arrays are fresh copies.
        """
        return {
            "control_points": self.control_points.copy(),
            "t_start": self.t_start,
            "duration": self.duration,
            "t_end": self.t_end,
            "tail_velocity": self.tail_velocity,
            "t_observed": self.t_observed,
            "yaw_ref": self.yaw_ref,
            "yaw_rate": self.yaw_rate,
            "residual_m": self.residual_m,
            "n_observations": self.n_observations,
            "source": self.source,
        }

    # -- evaluation ------------------------------------------------------------------------------

    def _times(self, t: float | ArrayLike) -> tuple[NDArray[np.float64], bool]:
        ts = np.asarray(t, dtype=np.float64)
        if ts.ndim > 1:
            raise ValueError(f"times must be a float or a (k,) array, got shape {ts.shape}")
        if not math.isfinite(float(ts.sum())):  # a sum is non-finite iff an entry is
            raise ValueError("times must be finite")
        return np.atleast_1d(ts), ts.ndim == 0

    def _evaluate(self, t: float | ArrayLike, order: int) -> NDArray[np.float64]:
        ts, scalar = self._times(t)
        tau = ts - self.t_start
        s = np.clip(tau / self.duration, 0.0, 1.0)
        if order == 0:
            out = bernstein_basis(self.degree, s) @ self.control_points
            if tau.min() < 0.0:
                before = tau < 0.0
                out[before] += tau[before, None] * self._deriv1[0]
            if tau.max() > self.duration:
                after = tau > self.duration
                out[after] += (tau[after] - self.duration)[:, None] * self._deriv1[-1]
        elif order == 1:
            out = bernstein_basis(self.degree - 1, s) @ self._deriv1
        else:
            if self.degree < 2:
                out = np.zeros((ts.size, 3))
            else:
                out = bernstein_basis(self.degree - 2, s) @ self._deriv2
            eps = 1e-9  # s: a time within rounding of an end counts as on the curve
            out[(tau < -eps) | (tau > self.duration + eps)] = 0.0
        return out[0] if scalar else out

    def position(self, t: float | ArrayLike) -> NDArray[np.float64]:
        """Predicted position, m: (3,) for a float time, (k, 3) for (k,) times (s)."""
        return self._evaluate(t, 0)

    def velocity(self, t: float | ArrayLike) -> NDArray[np.float64]:
        """Predicted velocity, m/s: (3,) for a float time, (k, 3) for (k,) times (s)."""
        return self._evaluate(t, 1)

    def acceleration(self, t: float | ArrayLike) -> NDArray[np.float64]:
        """Predicted acceleration, m/s^2: (3,) for a float, (k, 3) for (k,) times (s); 0 on the lines."""
        return self._evaluate(t, 2)

    def yaw(self, t: float | ArrayLike) -> float | NDArray[np.float64]:
        """Predicted yaw, rad (unwrapped): float for a float time, (k,) for (k,) times (s).

        Raises:
            ValueError: if this Motion has no yaw (``has_yaw`` is False).
        """
        if self.yaw_ref is None:
            raise ValueError("this Motion has no yaw: its observations carried none")
        ts, scalar = self._times(t)
        out = self.yaw_ref + self.yaw_rate * (ts - self.t_observed)
        return float(out[0]) if scalar else out

    def prediction_error(self, t: float, position: ArrayLike) -> float:
        """e = ||p_obs(t) - P(t)||, m: the replanning signal of METHOD 10.1.

        Args:
            t: observation time, s.
            position: (3,) observed position, m.
        """
        p = np.asarray(position, dtype=np.float64)
        if p.shape != (3,):
            raise ValueError(f"position must have shape (3,), got {p.shape}")
        return float(np.linalg.norm(p - self.position(float(t))))


_MOTION_FIELDS = (
    "control_points",
    "t_start",
    "duration",
    "t_observed",
    "yaw_ref",
    "yaw_rate",
    "residual_m",
    "n_observations",
    "source",
    "_deriv1",
    "_deriv2",
)


def prediction_error(motion: Motion, t: float, position: ArrayLike) -> float:
    """e = ||p_obs(t) - P_plan(t)||, m (METHOD 10.1); see :meth:`Motion.prediction_error`."""
    return motion.prediction_error(t, position)
