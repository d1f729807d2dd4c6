"""Injected faults of the loop's inputs (off by default; seeded by the episode seed).

- **Dropped camera frames**: bursts of ``drop_burst_s`` = (0.2, 1.0) s, uniform, starting as a
  Poisson process of ``drop_rate_hz`` bursts per second, in which every observation of the chosen
  bodies (``drop_bodies``: ``"target"``, ``"obstacles"`` or ``"all"``) is lost.
- **Latency spikes**: stretches of ``spike_s`` = (0.5, 2.0) s, starting as a Poisson process of
  ``spike_rate_hz``, in which every observation arrives ``spike_latency_s`` (0.2 s) later than the
  camera's latency (50 -> 250 ms); observations are released in capture order, so the ones after a
  spike arrive in a bunch behind it.
- **Occlusion**: the target is hidden while the loop is in one of ``occluded_stages`` (for example
  ``("approach",)``: the gripper between the camera and the object); every target observation
  captured then is lost. The loop tells the source its stage (:meth:`FaultyObservations.note_stage`).
- **Outliers**: each obstacle observation is, with probability ``outlier_probability``, placed
  ``outlier_offset_m`` (0.5 m) off in a random horizontal direction.
- **Planner faults**: each planner call raises (``planner_fault="raise"``) or returns no candidate
  (``"empty"``) with probability ``planner_fault_probability``.

Both wrap the seam (:class:`FaultyObservations` around the :class:`ObservationSource`,
:class:`FaultyPlanner` around the trajectory planner), so the loop sees what it would see from a
faulty camera or planner. How the loop copes (it must never move into a predicted collision because
information is missing) is the loop's business: :mod:`seqspa.framework.staleness` and the planner
call in :mod:`seqspa.framework.planning_cycle`.
"""

from __future__ import annotations

import dataclasses
from collections import deque
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from seqspa.framework.stage import STAGES

__all__ = [
    "DROP_BODIES",
    "PLANNER_FAULTS",
    "FaultSettings",
    "FaultyObservations",
    "FaultyPlanner",
    "PlannerFault",
    "injected_counts",
]

DROP_BODIES = ("target", "obstacles", "all")
PLANNER_FAULTS = ("raise", "empty")
_SALT = 0x5EED_FA17  # keeps the fault streams apart from the camera noise of the same seed


@dataclass(frozen=True)
class FaultSettings:
    """Which faults to inject (all off by default)."""

    drop_rate_hz: float = 0.0  # bursts of dropped frames per second of simulated time (0: none), 1/s
    drop_burst_s: tuple[float, float] = (0.2, 1.0)  # a burst's duration, uniform in this range, s
    drop_bodies: str = "all"  # whose observations a burst drops: "target", "obstacles" or "all"
    spike_rate_hz: float = 0.0  # latency spikes per second of simulated time (0: none), 1/s
    spike_s: tuple[float, float] = (0.5, 2.0)  # a spike's duration, uniform in this range, s
    spike_latency_s: float = 0.2  # latency added during a spike, s
    occluded_stages: tuple[str, ...] = ()  # stages (Stage values) in which the target is hidden
    outlier_probability: float = 0.0  # chance that an obstacle observation is an outlier (0: never)
    outlier_offset_m: float = 0.5  # how far off an outlier is, horizontally, m
    planner_fault_probability: float = 0.0  # chance that a planner call fails (0: never)
    planner_fault: str = "raise"  # how it fails: "raise" (an exception) or "empty" (no candidate)

    def __post_init__(self) -> None:
        if not self.drop_rate_hz >= 0.0:
            raise ValueError(f"FaultSettings.drop_rate_hz must be >= 0, got {self.drop_rate_hz}")
        low, high = self.drop_burst_s
        if not 0.0 < low <= high:
            raise ValueError(f"FaultSettings.drop_burst_s must be 0 < low <= high, got {self.drop_burst_s}")
        if self.drop_bodies not in DROP_BODIES:
            raise ValueError(
                f"FaultSettings.drop_bodies must be one of {DROP_BODIES}, got {self.drop_bodies!r}"
            )
        if not (self.spike_rate_hz >= 0.0 and 0.0 < self.spike_s[0] <= self.spike_s[1]):
            raise ValueError("FaultSettings.spike_rate_hz must be >= 0 and spike_s 0 < low <= high")
        if not self.spike_latency_s >= 0.0:
            raise ValueError("FaultSettings.spike_latency_s must be >= 0")
        unknown = set(self.occluded_stages) - set(STAGES)
        if unknown:
            raise ValueError(f"FaultSettings.occluded_stages: unknown stages {sorted(unknown)}; use {STAGES}")
        if not 0.0 <= self.outlier_probability <= 1.0:
            raise ValueError("FaultSettings.outlier_probability must be in [0, 1]")
        if not 0.0 <= self.planner_fault_probability <= 1.0:
            raise ValueError("FaultSettings.planner_fault_probability must be in [0, 1]")
        if self.planner_fault not in PLANNER_FAULTS:
            raise ValueError(f"FaultSettings.planner_fault must be one of {PLANNER_FAULTS}")

    @property
    def active(self) -> bool:
        """Whether any fault is switched on."""
        return (
            self.drop_rate_hz > 0.0
            or self.spike_rate_hz > 0.0
            or bool(self.occluded_stages)
            or self.outlier_probability > 0.0
            or self.planner_fault_probability > 0.0
        )


class PlannerFault(RuntimeError):
    """The injected failure of a planner call."""


def _stretches(
    rate_hz: float, length_s: tuple[float, float], rng, until_s: float
) -> list[tuple[float, float]]:
    """Seeded (start, end) times (s) of stretches starting at rate_hz (Poisson), up to until_s."""
    stretches: list[tuple[float, float]] = []
    t = 0.0
    if rate_hz <= 0.0:
        return stretches
    while True:
        t += float(rng.exponential(1.0 / rate_hz))
        if t >= until_s:
            return stretches
        length = float(rng.uniform(*length_s))
        stretches.append((t, t + length))
        t += length


def drop_bursts(settings: FaultSettings, seed: int, until_s: float) -> list[tuple[float, float]]:
    """The (start, end) times (s) of the dropped-frame bursts up to ``until_s``, sorted."""
    rng = np.random.default_rng([_SALT, int(seed), 1])
    return _stretches(settings.drop_rate_hz, settings.drop_burst_s, rng, until_s)


def latency_spikes(settings: FaultSettings, seed: int, until_s: float) -> list[tuple[float, float]]:
    """The (start, end) times (s) of the latency spikes up to ``until_s``, sorted."""
    rng = np.random.default_rng([_SALT, int(seed), 3])
    return _stretches(settings.spike_rate_hz, settings.spike_s, rng, until_s)


class FaultyObservations:
    """An observation source that loses the chosen bodies' observations captured inside a burst.

    Args:
        source: the real source (the camera).
        settings: the faults; seed: the episode seed; until_s: bursts are drawn up to this time, s.
    """

    def __init__(self, source: Any, settings: FaultSettings, seed: int, until_s: float = 120.0) -> None:
        self.source = source
        self.settings = settings
        self.bursts = drop_bursts(settings, seed, until_s)
        self.spikes = latency_spikes(settings, seed, until_s)
        self._outliers = np.random.default_rng([_SALT, int(seed), 4])
        self._held: deque[tuple[float, Any]] = deque()  # (release time s, observation), capture order
        self.occlusions: list[list[float]] = []  # [start, end] of the occluded stretches, s (end: inf)
        self.dropped = 0  # observations lost to bursts so far
        self.delayed = 0  # observations held back by a latency spike so far
        self.occluded = 0  # target observations lost to occlusion so far
        self.outliers = 0  # observations moved off so far

    def note_stage(self, stage: str, t: float) -> None:
        """The loop enters ``stage`` at t (s): an occluded stretch begins or ends."""
        hidden = stage in self.settings.occluded_stages
        open_stretch = bool(self.occlusions) and self.occlusions[-1][1] == np.inf
        if hidden and not open_stretch:
            self.occlusions.append([t, np.inf])
        elif not hidden and open_stretch:
            self.occlusions[-1][1] = t

    def _hidden(self, observation: Any) -> bool:
        return observation.name == "target" and any(
            start <= observation.stamp_s < end for start, end in self.occlusions
        )

    def counts(self) -> dict[str, int]:
        """How many observations each fault touched so far."""
        return {
            "dropped": self.dropped,
            "delayed": self.delayed,
            "occluded": self.occluded,
            "outliers": self.outliers,
        }

    def _lost(self, observation: Any) -> bool:
        which = self.settings.drop_bodies
        if which == "target" and observation.name != "target":
            return False
        if which == "obstacles" and observation.name == "target":
            return False
        return any(start <= observation.stamp_s < end for start, end in self.bursts)

    def _moved_off(self, observation: Any) -> Any:
        s = self.settings
        if observation.name == "target" or s.outlier_probability <= 0.0:
            return observation
        draw, angle = self._outliers.random(2)
        if draw >= s.outlier_probability:
            return observation
        self.outliers += 1
        shift = s.outlier_offset_m * np.array([np.cos(2 * np.pi * angle), np.sin(2 * np.pi * angle), 0.0])
        return dataclasses.replace(observation, position=observation.position + shift)

    def poll(self, t_now: float) -> Sequence[Any]:
        """The source's new observations at t_now (s) but the lost ones, outliers moved off, those of
        a latency spike held back (all released in capture order)."""
        for observation in self.source.poll(t_now):
            if self._lost(observation):
                self.dropped += 1
                continue
            if self._hidden(observation):
                self.occluded += 1
                continue
            observation = self._moved_off(observation)
            release = observation.available_s
            if any(start <= observation.stamp_s < end for start, end in self.spikes):
                release += self.settings.spike_latency_s
                self.delayed += 1
            if self._held:
                release = max(release, self._held[-1][0])
            self._held.append((release, dataclasses.replace(observation, available_s=release)))
        out = []
        while self._held and self._held[0][0] <= t_now + 1e-9:
            out.append(self._held.popleft()[1])
        return out


class FaultyPlanner:
    """A trajectory planner whose calls fail with a seeded probability (raise, or no candidate).

    Args:
        planner: the real planner (its ``plan`` is called when the call does not fail).
        settings: the faults; seed: the episode seed.
    """

    def __init__(self, planner: Any, settings: FaultSettings, seed: int) -> None:
        self.planner = planner
        self.settings = settings
        self._rng = np.random.default_rng([_SALT, int(seed), 2])
        self.failed = 0  # calls failed so far

    def __getattr__(self, name: str) -> Any:
        return getattr(self.planner, name)

    def plan(self, *args: Any, **kwargs: Any) -> Any:
        """The planner's plan, or the injected failure."""
        if self._rng.random() < self.settings.planner_fault_probability:
            self.failed += 1
            if self.settings.planner_fault == "raise":
                raise PlannerFault("injected planner fault")
            result = self.planner.plan(*args, **kwargs)
            return _without_candidates(result)
        return self.planner.plan(*args, **kwargs)


def injected_counts(observations: Any, planner: Any) -> dict[str, int]:
    """What the faults of an episode's seam did: observations dropped, delayed, occluded, moved off,
    and planner calls failed (empty when no fault was injected)."""
    counts: dict[str, int] = {}
    if isinstance(observations, FaultyObservations):
        counts.update(observations.counts())
    if isinstance(planner, FaultyPlanner):
        counts["planner_failed"] = planner.failed
    return counts


def _without_candidates(result: Any) -> Any:
    """The planner's result with no candidate (a call that found nothing)."""
    return dataclasses.replace(result, candidates=[], best=None)
