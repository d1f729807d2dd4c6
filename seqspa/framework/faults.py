"""Injected faults of the loop's inputs (off by default; seeded by the episode seed).

- **Dropped camera frames**: bursts of ``drop_burst_s`` = (0.2, 1.0) s, uniform, starting as a
  Poisson process of ``drop_rate_hz`` bursts per second, in which every observation of the chosen
  bodies (``drop_bodies``: ``"target"``, ``"obstacles"`` or ``"all"``) is lost.
- **Planner faults**: each planner call raises (``planner_fault="raise"``) or returns no candidate
  (``"empty"``) with probability ``planner_fault_probability``.

Both wrap the seam (:class:`FaultyObservations` around the :class:`ObservationSource`,
:class:`FaultyPlanner` around the trajectory planner), so the loop sees what it would see from a
faulty camera or planner. How the loop copes (it must never move into a predicted collision because
information is missing) is the loop's business: :mod:`seqspa.framework.staleness` and the planner
call in :mod:`seqspa.framework.planning_cycle`.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

__all__ = [
    "DROP_BODIES",
    "PLANNER_FAULTS",
    "FaultSettings",
    "FaultyObservations",
    "FaultyPlanner",
    "PlannerFault",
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
        if not 0.0 <= self.planner_fault_probability <= 1.0:
            raise ValueError("FaultSettings.planner_fault_probability must be in [0, 1]")
        if self.planner_fault not in PLANNER_FAULTS:
            raise ValueError(f"FaultSettings.planner_fault must be one of {PLANNER_FAULTS}")

    @property
    def active(self) -> bool:
        """Whether any fault is switched on."""
        return self.drop_rate_hz > 0.0 or self.planner_fault_probability > 0.0


class PlannerFault(RuntimeError):
    """The injected failure of a planner call."""


def drop_bursts(settings: FaultSettings, seed: int, until_s: float) -> list[tuple[float, float]]:
    """The (start, end) times (s) of the dropped-frame bursts up to ``until_s``, sorted."""
    if settings.drop_rate_hz <= 0.0:
        return []
    rng = np.random.default_rng([_SALT, int(seed), 1])
    bursts: list[tuple[float, float]] = []
    t = 0.0
    while True:
        t += float(rng.exponential(1.0 / settings.drop_rate_hz))
        if t >= until_s:
            return bursts
        length = float(rng.uniform(*settings.drop_burst_s))
        bursts.append((t, t + length))
        t += length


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
        self.dropped = 0  # observations lost so far

    def _lost(self, observation: Any) -> bool:
        which = self.settings.drop_bodies
        if which == "target" and observation.name != "target":
            return False
        if which == "obstacles" and observation.name == "target":
            return False
        return any(start <= observation.stamp_s < end for start, end in self.bursts)

    def poll(self, t_now: float) -> Sequence[Any]:
        """The source's new observations at t_now (s) but the lost ones."""
        out = []
        for observation in self.source.poll(t_now):
            if self._lost(observation):
                self.dropped += 1
            else:
                out.append(observation)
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


def _without_candidates(result: Any) -> Any:
    """The planner's result with no candidate (a call that found nothing)."""
    import dataclasses

    return dataclasses.replace(result, candidates=[], best=None)
