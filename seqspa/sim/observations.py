"""Camera-like observations of the target and the obstacles: a fixed rate, Gaussian noise and latency.

The planner sees only these, never the simulator's true state. The model (defaults of
:class:`ObservationSettings`):

- **rate**: 20 Hz (METHOD.md 12.1); frame k is captured at the first physics step at or after k / 20 s.
- **latency**: 50 ms; a frame captured at ``stamp_s`` becomes available at ``stamp_s + 0.05`` s. It
  carries its capture time as its stamp (as a camera driver would), so the predictor can use it.
- **noise**: N(0, (2 mm)^2) per axis on positions and N(0, (1 deg)^2) on yaw (a rotation about world z
  applied to the true rotation) (METHOD.md 6.6), independent per body and frame.
- Sizes (box half extents) are reported exactly (known models).

Seeded: the noise of frame k for body b depends only on the seed, k and the body order (sorted names),
so every method of a campaign sees the same noise (common random numbers).

Pure numpy: the world (:mod:`seqspa.sim.world`) feeds :meth:`Camera.capture` with true states.
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from seqspa.se3 import rot_z

_SEED_SALT = 6062026  # keeps the camera's stream apart from the episode generator's


@dataclass(frozen=True)
class ObservationSettings:
    """The camera model."""

    rate_hz: float = 20.0  # frames per second, Hz
    latency_s: float = 0.05  # delay from capture to availability, s
    position_noise_m: float = 0.002  # standard deviation of the position noise per axis, m
    yaw_noise_rad: float = math.radians(1.0)  # standard deviation of the yaw noise, rad

    def __post_init__(self) -> None:
        if not self.rate_hz > 0.0:
            raise ValueError(f"ObservationSettings.rate_hz must be > 0, got {self.rate_hz}")
        for name in ("latency_s", "position_noise_m", "yaw_noise_rad"):
            if not getattr(self, name) >= 0.0:
                raise ValueError(f"ObservationSettings.{name} must be >= 0, got {getattr(self, name)}")


@dataclass(frozen=True)
class BodyState:
    """The true state of one observed body (what the world hands the camera).

    Attributes:
        kind: ``"target"``, ``"static"``, ``"belt"`` or ``"external"``.
        position: (3,) reference point, m (target: its object frame O origin; boxes: the centre).
        rotation: (3, 3) world_R_body.
        half_extents: (3,) half sizes of the body's box, m.
    """

    kind: str
    position: NDArray[np.float64]
    rotation: NDArray[np.float64]
    half_extents: NDArray[np.float64]


@dataclass(frozen=True)
class Observation:
    """One noisy, delayed observation of one body.

    Attributes:
        name: the body's name (``"target"``, ``"static_0"``, ...).
        kind: as in :class:`BodyState`.
        frame: the camera frame index k.
        stamp_s: capture time, s (the time the position refers to).
        available_s: when the observation can be used, s (stamp + latency).
        position: (3,) noisy position, m.
        rotation: (3, 3) noisy rotation (yaw noise about world z).
        half_extents: (3,) half sizes, m (exact).
    """

    name: str
    kind: str
    frame: int
    stamp_s: float
    available_s: float
    position: NDArray[np.float64]
    rotation: NDArray[np.float64]
    half_extents: NDArray[np.float64]


class DelayedObservations:
    """The queue of a camera's observations, each delivered once it is available (its latency)."""

    def __init__(self) -> None:
        self._pending: deque[Observation] = deque()
        self._latest: dict[str, Observation] = {}

    def poll(self, t_now: float) -> list[Observation]:
        """Every observation that became available by t_now (s) since the last poll, oldest first."""
        out = []
        while self._pending and self._pending[0].available_s <= t_now + 1e-9:
            observation = self._pending.popleft()
            self._latest[observation.name] = observation
            out.append(observation)
        return out

    def latest(self, t_now: float) -> dict[str, Observation]:
        """The newest available observation of each body seen so far (polls first)."""
        self.poll(t_now)
        return dict(self._latest)


class Camera(DelayedObservations):
    """A seeded camera: :meth:`capture` frames when :attr:`next_capture_s` is due, :meth:`poll` them.

    Args:
        settings: the camera model.
        seed: noise seed (use the episode seed).
    """

    def __init__(self, settings: ObservationSettings | None = None, seed: int = 0) -> None:
        self.settings = settings or ObservationSettings()
        self._seed = int(seed)
        self._frame = 0
        super().__init__()

    @property
    def next_capture_s(self) -> float:
        """Nominal time of the next frame, s."""
        return self._frame / self.settings.rate_hz

    def capture(self, t: float, states: Mapping[str, BodyState]) -> None:
        """Capture frame k at time t (s) from the true states; it is released after the latency."""
        s = self.settings
        rng = np.random.default_rng([_SEED_SALT, self._seed, self._frame])
        for name in sorted(states):
            state = states[name]
            noise = rng.normal(0.0, 1.0, 4)
            self._pending.append(
                Observation(
                    name=name,
                    kind=state.kind,
                    frame=self._frame,
                    stamp_s=float(t),
                    available_s=float(t) + s.latency_s,
                    position=np.asarray(state.position, dtype=np.float64) + s.position_noise_m * noise[:3],
                    rotation=rot_z(s.yaw_noise_rad * noise[3]) @ np.asarray(state.rotation, dtype=np.float64),
                    half_extents=np.asarray(state.half_extents, dtype=np.float64).copy(),
                )
            )
        self._frame += 1
