"""What an episode's obstacles are: box specs and the piecewise-constant speed profiles that move
the target and the external boxes (plain data, no pybullet; :mod:`seqspa.sim.conditions` draws them)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

__all__ = ["ObstacleSpec", "SpeedProfile"]


@dataclass(frozen=True)
class SpeedProfile:
    """Piecewise-constant signed speed: ``speeds[i]`` holds from ``times[i]`` to ``times[i + 1]``.

    Attributes:
        times: (n,) change times, s, increasing, ``times[0] = 0``.
        speeds: (n,) signed speeds, m/s (linear: along +x; circular: tangential, + = counter-clockwise).
    """

    times: tuple[float, ...]
    speeds: tuple[float, ...]

    def speed(self, t: float) -> float:
        """The signed speed at time t (s), m/s (the first speed before 0)."""
        index = int(np.searchsorted(np.asarray(self.times), t, side="right")) - 1
        return self.speeds[max(index, 0)]

    def distance(self, t: float) -> float:
        """Signed distance travelled from 0 to t (s), m (0 for t <= 0)."""
        if t <= 0.0:
            return 0.0
        bounds = (*self.times[1:], math.inf)
        total = 0.0
        for start, end, speed in zip(self.times, bounds, self.speeds, strict=True):
            if t <= start:
                break
            total += speed * (min(t, end) - start)
        return total


@dataclass(frozen=True)
class ObstacleSpec:
    """One box obstacle.

    Attributes:
        kind: ``"static"`` (fixed), ``"belt"`` (resting on the belt, carried by it) or ``"external"``
            (kinematic, flying along x on its own speed profile).
        name: unique name in the episode (``static_0``, ``belt_0``, ``external_0``).
        half_extents: (3,) half sizes along the box axes, m.
        start: (3,) centre at t = 0, m (belt boxes: resting on the belt, z = half height).
        yaw: rotation about world z, rad.
        profile: the external box's speed along :attr:`direction` (None for the others; belt boxes
            move with the belt's profile).
        direction: (3,) the unit direction an external box flies along (the belt's direction; world
            x on the default belt).
        pitch_rad: rotation about the box's own y axis after the yaw, rad (a box riding a sloped
            belt; 0 otherwise).
    """

    kind: str
    name: str
    half_extents: tuple[float, float, float]
    start: tuple[float, float, float]
    yaw: float = 0.0
    profile: SpeedProfile | None = None
    direction: tuple[float, float, float] = (1.0, 0.0, 0.0)
    pitch_rad: float = 0.0

    def nominal_center(self, t: float) -> NDArray[np.float64]:
        """Centre (3,) at time t (s), m, for static and external boxes (belt boxes: see the world)."""
        center = np.array(self.start, dtype=np.float64)
        if self.profile is not None:
            if self.direction == (1.0, 0.0, 0.0):
                center[0] += self.profile.distance(t)
            else:
                center += self.profile.distance(t) * np.asarray(self.direction, dtype=np.float64)
        return center
