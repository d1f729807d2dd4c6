"""A straight min-jerk move of the TCP position, orientation held (LIFT, HOLD, RETREAT, evasions)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from seqspa.control.tracking import min_jerk_ramp, min_jerk_ramp_rate

__all__ = ["LinearMove"]


@dataclass(frozen=True)
class LinearMove:
    """p(t) = p0 + (p1 - p0) sigma((t - t0) / T), sigma the min-jerk ramp; p1 held after t0 + T.

    Attributes:
        t0_s: start time, s.  duration_s: T, s (> 0).
        p0, p1: (3,) start and end positions, m, world frame.
    """

    t0_s: float
    p0: NDArray[np.float64]
    p1: NDArray[np.float64]
    duration_s: float

    @classmethod
    def between(cls, t0_s: float, p0: ArrayLike, p1: ArrayLike, duration_s: float) -> LinearMove:
        """The move from p0 to p1 (m) starting at t0_s (s), lasting duration_s (s, > 0)."""
        p0 = np.asarray(p0, dtype=np.float64).reshape(3)
        p1 = np.asarray(p1, dtype=np.float64).reshape(3)
        if not (np.isfinite(p0).all() and np.isfinite(p1).all()):
            raise ValueError("LinearMove: p0 and p1 must be finite")
        if not duration_s > 0.0:
            raise ValueError(f"LinearMove: duration_s must be > 0, got {duration_s}")
        return cls(float(t0_s), p0, p1, float(duration_s))

    @property
    def t_end_s(self) -> float:
        """When the move arrives at p1, s."""
        return self.t0_s + self.duration_s

    def position(self, t: float) -> NDArray[np.float64]:
        """p(t) (3,), m."""
        return self.p0 + (self.p1 - self.p0) * min_jerk_ramp((t - self.t0_s) / self.duration_s)

    def velocity(self, t: float) -> NDArray[np.float64]:
        """dp/dt (3,) at t, m/s (zero before and after the move)."""
        rate = min_jerk_ramp_rate((t - self.t0_s) / self.duration_s) / self.duration_s
        return (self.p1 - self.p0) * rate
