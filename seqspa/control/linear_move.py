"""A straight min-jerk move of the TCP position, orientation held (LIFT, HOLD, RETREAT, evasions).

A move may start at a velocity (an evasion begun while the arm is still braking): the quintic
h(s) = s - 6 s^3 + 8 s^4 - 3 s^5 (h(0) = h(1) = 0, h'(0) = 1, h'(1) = 0, h'' = 0 at both ends) carries
it, so the position and the velocity are continuous and the move still ends at rest at p1.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from seqspa.control.tracking import min_jerk_ramp, min_jerk_ramp_rate

__all__ = ["LinearMove"]


@dataclass(frozen=True)
class LinearMove:
    """p(t) = p0 + (p1 - p0) sigma(s) + v0 T h(s), s = (t - t0) / T, sigma the min-jerk ramp and h the
    module's start-velocity quintic; p1 held after t0 + T.

    Attributes:
        t0_s: start time, s.  duration_s: T, s (> 0).
        p0, p1: (3,) start and end positions, m, world frame.
        v0: (3,) velocity at the start, m/s (zero: the plain min-jerk move).
    """

    t0_s: float
    p0: NDArray[np.float64]
    p1: NDArray[np.float64]
    duration_s: float
    v0: NDArray[np.float64] = field(default_factory=lambda: np.zeros(3))

    @classmethod
    def between(
        cls, t0_s: float, p0: ArrayLike, p1: ArrayLike, duration_s: float, v0: ArrayLike | None = None
    ) -> LinearMove:
        """The move from p0 to p1 (m) starting at t0_s (s) at velocity v0 (m/s, default at rest),
        lasting duration_s (s, > 0)."""
        p0 = np.asarray(p0, dtype=np.float64).reshape(3)
        p1 = np.asarray(p1, dtype=np.float64).reshape(3)
        start_velocity = np.zeros(3) if v0 is None else np.asarray(v0, dtype=np.float64).reshape(3)
        if not (np.isfinite(p0).all() and np.isfinite(p1).all() and np.isfinite(start_velocity).all()):
            raise ValueError("LinearMove: p0, p1 and v0 must be finite")
        if not duration_s > 0.0:
            raise ValueError(f"LinearMove: duration_s must be > 0, got {duration_s}")
        return cls(float(t0_s), p0, p1, float(duration_s), start_velocity)

    @property
    def t_end_s(self) -> float:
        """When the move arrives at p1, s."""
        return self.t0_s + self.duration_s

    def position(self, t: float) -> NDArray[np.float64]:
        """p(t) (3,), m."""
        s = (t - self.t0_s) / self.duration_s
        return self.p0 + (self.p1 - self.p0) * min_jerk_ramp(s) + self.v0 * (self.duration_s * _carry(s))

    def positions(self, times: ArrayLike) -> NDArray[np.float64]:
        """p(t) (n, 3), m, at each of the n times (s): :meth:`position` for many times at once."""
        s = (np.asarray(times, dtype=np.float64).reshape(-1) - self.t0_s) / self.duration_s
        ramp, carry = min_jerk_ramp(s), _carry(s)
        return self.p0 + np.outer(ramp, self.p1 - self.p0) + np.outer(self.duration_s * carry, self.v0)

    def velocity(self, t: float) -> NDArray[np.float64]:
        """dp/dt (3,) at t, m/s (zero before and after the move)."""
        s = (t - self.t0_s) / self.duration_s
        rate = min_jerk_ramp_rate(s) / self.duration_s
        return (self.p1 - self.p0) * rate + self.v0 * _carry_rate(s)


def _carry(s: Any) -> Any:
    """h(s) = s - 6 s^3 + 8 s^4 - 3 s^5 for s in [0, 1], else 0 (dimensionless; a float, or an array of
    them elementwise)."""
    if np.ndim(s):
        u = np.clip(np.asarray(s, dtype=np.float64), 0.0, 1.0)
        return u * (1.0 + u * u * (-6.0 + u * (8.0 - 3.0 * u)))  # (h(0) = h(1) = 0: clipping is exact)
    if s <= 0.0 or s >= 1.0:
        return 0.0
    return s * (1.0 + s * s * (-6.0 + s * (8.0 - 3.0 * s)))


def _carry_rate(s: float) -> float:
    """dh/ds = 1 - 18 s^2 + 32 s^3 - 15 s^4 for s in [0, 1), else 0."""
    if s < 0.0 or s >= 1.0:
        return 0.0
    return 1.0 + s * s * (-18.0 + s * (32.0 - 15.0 * s))
