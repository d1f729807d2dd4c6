"""The loop's two windows on the world: a robot interface and an observation source (the seam).

The episode loop (:mod:`seqspa.framework.episode`) decides from nothing else: it reads the arm's joint
state through a :class:`RobotInterface`, sends it a joint command every control period, opens and
closes the gripper, and takes time-stamped, delayed poses of the target and the obstacles from an
:class:`ObservationSource`. The pybullet world is one implementation of each
(:class:`seqspa.sim.arm.PybulletArm` and :class:`seqspa.sim.observations.Camera`); a real arm's driver
and a camera pipeline would be others. The harness's own success and failure checks read the
simulator's true state separately (:mod:`seqspa.framework.judge`); they never feed the plans.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Protocol, runtime_checkable

import numpy as np
from numpy.typing import ArrayLike, NDArray

if TYPE_CHECKING:
    from seqspa.sim.observations import Observation

__all__ = ["JointState", "ObservationSource", "RobotInterface"]


@dataclass(frozen=True)
class JointState:
    """The arm's measured joint state at one instant.

    Attributes:
        stamp_s: when it was measured, s (the loop's clock).
        q: (6,) joint positions, rad.  qd: (6,) joint velocities, rad/s.
    """

    stamp_s: float
    q: NDArray[np.float64]
    qd: NDArray[np.float64]


@runtime_checkable
class RobotInterface(Protocol):
    """The arm and gripper as the loop drives them, at a fixed control rate."""

    @property
    def control_period_s(self) -> float:
        """The control period, s (every stage commands the arm once per period)."""
        ...

    def read(self) -> JointState:
        """The newest measured joint state, with its time stamp (the loop's clock)."""
        ...

    def command(self, q: ArrayLike, qd: ArrayLike | None = None) -> None:
        """Joint position targets q (6,) rad with optional velocity feed-forward qd (6,) rad/s for the
        coming control period."""
        ...

    def gripper_open(self) -> None:
        """Open the fingers fully."""
        ...

    def gripper_close(self) -> None:
        """Close the fingers with the force limit."""
        ...

    def wait_for_next_cycle(self) -> None:
        """Return at the start of the next control period (a simulator steps its physics)."""
        ...


@runtime_checkable
class ObservationSource(Protocol):
    """Time-stamped poses of the target and the obstacles, each available after its latency.

    An observation carries its capture time (``stamp_s``), the time it became available
    (``available_s``), the body's name and kind, position (3,) m, rotation (3, 3) and box half extents
    (3,) m (:class:`seqspa.sim.observations.Observation`)."""

    def poll(self, t_now: float) -> Sequence[Observation]:
        """Every observation that became available by t_now (s) since the last poll, oldest first."""
        ...
