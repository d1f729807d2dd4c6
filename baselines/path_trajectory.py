"""A joint path timed by a toppra profile, sampled like :class:`seqspa.planning.Trajectory` (the OMPL +
toppra baseline's trajectories)."""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["PathTrajectory"]


@dataclass(frozen=True)
class PathTrajectory:
    """q(t) = P(s(t)): a cubic-spline path P(s) timed by a toppra profile, sampled like :class:`Trajectory`.

    s(t) has constant acceleration between the grid points (toppra's own parameterization), so
    q, qd = P'(s) sd and qdd = P''(s) sd^2 + P'(s) sdd are exact.

    Attributes:
        path: scipy ``CubicSpline`` P(s) over [0, s_end], values (6,) rad.
        gridpoints: (N + 1,) path parameters of the grid, increasing from 0.
        sd: (N + 1,) path velocities at the grid points, 1/s (>= 0).
        t_start: absolute start time, s.
    """

    path: Any  # scipy CubicSpline
    gridpoints: NDArray[np.float64]
    sd: NDArray[np.float64]
    t_start: float
    _times: NDArray[np.float64] = dataclasses.field(init=False, repr=False)
    _sdd: NDArray[np.float64] = dataclasses.field(init=False, repr=False)

    def __post_init__(self) -> None:
        s = np.array(self.gridpoints, dtype=np.float64)
        sd = np.maximum(np.array(self.sd, dtype=np.float64), 0.0)
        if s.ndim != 1 or s.shape != sd.shape or s.size < 2 or np.any(np.diff(s) <= 0):
            raise ValueError("gridpoints must be increasing (N + 1,) and sd the same shape")
        if not (np.all(np.isfinite(sd)) and math.isfinite(self.t_start)):
            raise ValueError("sd and t_start must be finite")
        ds = np.diff(s)
        mean = sd[1:] + sd[:-1]
        if np.any(mean <= 0):
            raise ValueError("the path velocity may not vanish on two neighbouring grid points")
        dt = 2.0 * ds / mean
        for name, value in (
            ("gridpoints", s),
            ("sd", sd),
            ("_times", np.concatenate([[0.0], np.cumsum(dt)])),
            ("_sdd", (sd[1:] ** 2 - sd[:-1] ** 2) / (2.0 * ds)),
        ):
            value.setflags(write=False)
            object.__setattr__(self, name, value)

    @property
    def duration(self) -> float:
        """s."""
        return float(self._times[-1])

    @property
    def t_end(self) -> float:
        """Absolute end time, s."""
        return self.t_start + self.duration

    def sample(
        self, t: float | ArrayLike
    ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
        """(q, qd, qdd) at absolute time(s) t, clamped to the trajectory: (6,) each for a float, (k, 6)
        for (k,) times; rad, rad/s, rad/s^2."""
        ts = np.asarray(t, dtype=np.float64)
        scalar = ts.ndim == 0
        tau = np.clip(np.atleast_1d(ts) - self.t_start, 0.0, self.duration)
        i = np.clip(np.searchsorted(self._times, tau, side="right") - 1, 0, self.sd.size - 2)
        u = tau - self._times[i]
        sdd = self._sdd[i]
        s = np.minimum(self.gridpoints[i] + self.sd[i] * u + 0.5 * sdd * u * u, self.gridpoints[-1])
        sd = np.maximum(self.sd[i] + sdd * u, 0.0)
        d1 = self.path(s, 1)
        q = self.path(s)
        qd = d1 * sd[:, None]
        qdd = self.path(s, 2) * (sd * sd)[:, None] + d1 * sdd[:, None]
        return (q[0], qd[0], qdd[0]) if scalar else (q, qd, qdd)
