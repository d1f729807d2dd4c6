"""Condition 10's target path: a random smooth closed planar curve, traversed at a varying speed.

The target rests on a table (top at z = 0) that the world moves under it like a hand sliding the
object around: the table's surface velocity at time t is the path's velocity, so friction carries the
target along the curve. World frame = UR5 ``base_link``, SI units (m, s, rad).

Curve (theta in [0, 2 pi), before a rotation by ``rotation_rad`` about the centre):

  g(theta) = centre + (a cos theta + sum_k ax_k cos(k theta + px_k),
                       b sin theta + sum_k by_k sin(k theta + py_k))

with sum_k k |(ax_k, by_k)| <= a half of min(a, b), so |g'(theta)| >= min(a, b) / 2 > 0 (no cusps).
Speed: v(t) = mean + sum_j amp_j sin(omega_j t + phase_j), m/s, with mean - sum |amp_j| >= the lower
and mean + sum |amp_j| <= the upper speed bound. The target starts at g(theta_0) and runs in
``direction`` (+1: increasing theta) at arc-length speed v(t).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np
from numpy.typing import NDArray

__all__ = ["WanderPath"]

_TABLE_SAMPLES = 2049  # samples of the arc-length table over one turn


@dataclass(frozen=True)
class WanderPath:
    """One wander path (see the module docstring).

    Attributes:
        centre: (x, y) of the curve's centre, m.
        axes: (a, b), the base ellipse's half axes, m.
        harmonics: (k, ax_k, px_k, by_k, py_k) terms: order, amplitudes (m) and phases (rad).
        rotation_rad: the curve's rotation about its centre, rad.
        theta0: the start parameter, rad.
        direction: +1 (increasing theta) or -1.
        speed_mean: mean speed, m/s.
        speed_terms: (amp_j m/s, omega_j rad/s, phase_j rad) terms of the speed.
        table_margin_m: the table extends this far beyond the curve's bounds, m.
    """

    centre: tuple[float, float]
    axes: tuple[float, float]
    harmonics: tuple[tuple[int, float, float, float, float], ...]
    rotation_rad: float
    theta0: float
    direction: float
    speed_mean: float
    speed_terms: tuple[tuple[float, float, float], ...]
    table_margin_m: float = 0.12

    # -- the curve ------------------------------------------------------------------------------
    def curve(self, theta: NDArray[np.float64]) -> NDArray[np.float64]:
        """g(theta): (n, 2) points, m, for parameters theta (n,) rad."""
        a, b = self.axes
        x, y = a * np.cos(theta), b * np.sin(theta)
        for k, ax, px, by, py in self.harmonics:
            x = x + ax * np.cos(k * theta + px)
            y = y + by * np.sin(k * theta + py)
        c, s = math.cos(self.rotation_rad), math.sin(self.rotation_rad)
        return np.stack([self.centre[0] + c * x - s * y, self.centre[1] + s * x + c * y], axis=-1)

    def tangent(self, theta: NDArray[np.float64]) -> NDArray[np.float64]:
        """g'(theta): (n, 2), m/rad."""
        a, b = self.axes
        dx, dy = -a * np.sin(theta), b * np.cos(theta)
        for k, ax, px, by, py in self.harmonics:
            dx = dx - k * ax * np.sin(k * theta + px)
            dy = dy + k * by * np.cos(k * theta + py)
        c, s = math.cos(self.rotation_rad), math.sin(self.rotation_rad)
        return np.stack([c * dx - s * dy, s * dx + c * dy], axis=-1)

    @cached_property
    def _arc_table(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """(theta (n,) rad, arc length from theta = 0 (n,) m) over one turn."""
        theta = np.linspace(0.0, 2.0 * math.pi, _TABLE_SAMPLES)
        speed = np.linalg.norm(self.tangent(theta), axis=-1)
        steps = 0.5 * (speed[1:] + speed[:-1]) * np.diff(theta)
        return theta, np.concatenate([[0.0], np.cumsum(steps)])

    @property
    def length_m(self) -> float:
        """The curve's length, m."""
        return float(self._arc_table[1][-1])

    def _theta_at(self, t: float) -> float:
        theta, arc = self._arc_table
        start = float(np.interp(self.theta0 % (2.0 * math.pi), theta, arc))
        s = (start + self.direction * self.distance(t)) % self.length_m
        return float(np.interp(s, arc, theta))

    # -- the motion -----------------------------------------------------------------------------
    def speed(self, t: float) -> float:
        """Arc-length speed at t (s), m/s."""
        return self.speed_mean + sum(a * math.sin(w * t + p) for a, w, p in self.speed_terms)

    def distance(self, t: float) -> float:
        """Arc length travelled from 0 to t (s), m."""
        terms = sum(a / w * (math.cos(p) - math.cos(w * t + p)) for a, w, p in self.speed_terms)
        return self.speed_mean * t + terms

    def position(self, t: float) -> NDArray[np.float64]:
        """The target's nominal (x, y) at t (s): (2,) m."""
        return self.curve(np.array([self._theta_at(t)]))[0]

    def velocity(self, t: float) -> NDArray[np.float64]:
        """The nominal velocity (2,) at t (s), m/s (the table's surface velocity)."""
        tangent = self.tangent(np.array([self._theta_at(t)]))[0]
        return self.direction * self.speed(t) * tangent / float(np.linalg.norm(tangent))

    # -- the table ------------------------------------------------------------------------------
    def bounds(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """(lower (2,), upper (2,)) of the curve, m."""
        points = self.curve(self._arc_table[0])
        return points.min(axis=0), points.max(axis=0)

    def table(self) -> tuple[tuple[float, float], tuple[float, float]]:
        """The table's centre (x, y) and half sizes (hx, hy) in the surface plane z = 0, m: the curve's
        bounds grown by ``table_margin_m``."""
        lower, upper = self.bounds()
        lower, upper = lower - self.table_margin_m, upper + self.table_margin_m
        centre, half = (lower + upper) / 2, (upper - lower) / 2
        return (float(centre[0]), float(centre[1])), (float(half[0]), float(half[1]))
