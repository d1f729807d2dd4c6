"""A planned joint trajectory: a uniform cubic B-spline that can be sampled at any time."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray


@dataclass(frozen=True)
class Trajectory:
    """q(t) on [t_start, t_start + duration] as a uniform cubic B-spline (METHOD 8.1).

    Attributes:
        control_points: (n, 6) control points Q_0..Q_{n-1}, rad (n >= 4).
        dt: knot span, s.
        t_start: absolute time of the first knot, s.
    """

    control_points: NDArray[np.float64]
    dt: float
    t_start: float

    def __post_init__(self) -> None:
        points = np.array(self.control_points, dtype=np.float64)
        if points.ndim != 2 or points.shape[1] != 6 or points.shape[0] < 4:
            raise ValueError(f"control_points must have shape (n >= 4, 6), got {points.shape}")
        if not (np.all(np.isfinite(points)) and np.isfinite(self.dt) and self.dt > 0):
            raise ValueError("control_points must be finite and dt finite and > 0")
        points.setflags(write=False)
        object.__setattr__(self, "control_points", points)

    @classmethod
    def from_planner(cls, control_points: NDArray[np.float64], dt: float, t_start: float) -> Trajectory:
        """A trajectory over a fresh (n >= 4, 6) float64 array from the C++ planner, taken without a
        copy; only its finiteness is checked (a non-finite one raises as the constructor does)."""
        if not (math.isfinite(float(control_points.sum())) and math.isfinite(dt) and dt > 0):
            return cls(control_points, dt, t_start)  # raises the constructor's error
        trajectory = object.__new__(cls)
        control_points.setflags(write=False)
        object.__setattr__(trajectory, "control_points", control_points)
        object.__setattr__(trajectory, "dt", float(dt))
        object.__setattr__(trajectory, "t_start", float(t_start))
        return trajectory

    @property
    def segments(self) -> int:
        """Number of knot spans."""
        return self.control_points.shape[0] - 3

    @property
    def duration(self) -> float:
        """s."""
        return self.segments * self.dt

    @property
    def t_end(self) -> float:
        """Absolute end time, s."""
        return self.t_start + self.duration

    def sample(
        self, t: float | ArrayLike
    ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
        """(q, qd, qdd) at absolute time(s) t, clamped to the trajectory: (6,) each for a float, (k, 6)
        for (k,) times; rad, rad/s, rad/s^2."""
        if isinstance(t, (float, int)):
            return self._sample_one(float(t))
        ts = np.asarray(t, dtype=np.float64)
        scalar = ts.ndim == 0
        u = np.clip((np.atleast_1d(ts) - self.t_start) / self.dt, 0.0, self.segments)
        m = np.minimum(np.floor(u).astype(int), self.segments - 1)
        s = (u - m)[:, None]
        Q0, Q1, Q2, Q3 = (self.control_points[m + i] for i in range(4))
        q = (
            (1 - s) ** 3 * Q0
            + (3 * s**3 - 6 * s**2 + 4) * Q1
            + (-3 * s**3 + 3 * s**2 + 3 * s + 1) * Q2
            + s**3 * Q3
        ) / 6
        qd = (-((1 - s) ** 2) * Q0 + (3 * s**2 - 4 * s) * Q1 + (-3 * s**2 + 2 * s + 1) * Q2 + s**2 * Q3) / (
            2 * self.dt
        )
        qdd = ((1 - s) * Q0 + (3 * s - 2) * Q1 + (1 - 3 * s) * Q2 + s * Q3) / self.dt**2
        return (q[0], qd[0], qdd[0]) if scalar else (q, qd, qdd)

    def _sample_one(self, t: float) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
        """(q, qd, qdd) (6,) each at one time t (s): the four basis weights in plain floats, one product."""
        u = min(max((t - self.t_start) / self.dt, 0.0), float(self.segments))
        m = min(int(u), self.segments - 1)
        s = u - m
        weights = np.array(
            [
                [
                    (1 - s) ** 3 / 6,
                    (3 * s**3 - 6 * s**2 + 4) / 6,
                    (-3 * s**3 + 3 * s**2 + 3 * s + 1) / 6,
                    s**3 / 6,
                ],
                [
                    -((1 - s) ** 2) / (2 * self.dt),
                    (3 * s**2 - 4 * s) / (2 * self.dt),
                    (-3 * s**2 + 2 * s + 1) / (2 * self.dt),
                    s**2 / (2 * self.dt),
                ],
                [
                    (1 - s) / self.dt**2,
                    (3 * s - 2) / self.dt**2,
                    (1 - 3 * s) / self.dt**2,
                    s / self.dt**2,
                ],
            ]
        )
        q, qd, qdd = weights @ self.control_points[m : m + 4]
        return q, qd, qdd
