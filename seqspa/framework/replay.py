"""Record what the loop reads from the world, and feed it back: the same loop, no simulator.

A recording (:class:`LoopInputs`) keeps, per control period, the arm's joint state the loop read and
the observations it polled, and, in call order, every value the outcome judge read from the true
state. :func:`replay_episode` runs the loop on a :class:`ReplayArm`, a :class:`ReplayObservations`
and a :class:`ReplayTruth` made from it, with no pybullet world: in deterministic mode
(``charge_planning_time="fixed"``) it makes the recorded episode's planning requests and joint
commands again, bit for bit, which shows that nothing but the two interfaces of the seam
(:mod:`seqspa.framework.interfaces`) feeds the loop's decisions.

Record with ``EpisodeTrace(record_inputs=True)`` (:func:`seqspa.framework.run_episode` fills
``trace.inputs``).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from seqspa.framework.interfaces import JointState, ObservationSource, RobotInterface
from seqspa.framework.methods import MethodConfig
from seqspa.framework.result import EpisodeResult
from seqspa.framework.settings import EpisodeSettings

__all__ = [
    "TRUTH_READS",
    "LoopInputs",
    "RecordingArm",
    "RecordingObservations",
    "RecordingTruth",
    "ReplayArm",
    "ReplayObservations",
    "ReplayTruth",
    "replay_episode",
]

TRUTH_READS = (
    "target_height_above_belt",
    "target_tilt",
    "target_pose",
    "target_robot_contact",
    "min_clearance",
)
"""The outcome judge's reads of the true state that a recording keeps (and ``contact_log``)."""


@dataclass
class LoopInputs:
    """Everything the loop of one episode read from the world.

    Attributes:
        control_period_s: the arm's control period, s.
        joint_states: the arm's state at the start of every control period.
        polls: the observations of every poll (one per control period), in order.
        truth: judge read name -> its values in call order; ``contact_log`` lengths likewise.
        contacts: the world's whole contact log at the end.
        commands: every command the loop sent: ("arm", q, qd) or ("gripper", "open" / "close").
    """

    control_period_s: float
    joint_states: list[JointState] = field(default_factory=list)
    polls: list[list[Any]] = field(default_factory=list)
    truth: dict[str, list[Any]] = field(default_factory=dict)
    contacts: list[Any] = field(default_factory=list)
    commands: list[tuple] = field(default_factory=list)


def _arm_command(q: ArrayLike, qd: ArrayLike | None) -> tuple:
    return ("arm", np.array(q, dtype=np.float64), None if qd is None else np.array(qd, dtype=np.float64))


class RecordingArm:
    """A :class:`RobotInterface` that passes everything to ``arm`` and writes it into ``inputs``."""

    def __init__(self, arm: RobotInterface, inputs: LoopInputs) -> None:
        self.arm, self.inputs = arm, inputs
        self._tick = 0

    @property
    def control_period_s(self) -> float:
        """The wrapped arm's control period, s."""
        return self.arm.control_period_s

    def read(self) -> JointState:
        """The wrapped arm's state (the first read of every period is recorded)."""
        state = self.arm.read()
        if len(self.inputs.joint_states) == self._tick:
            self.inputs.joint_states.append(state)
        return state

    def command(self, q: ArrayLike, qd: ArrayLike | None = None) -> None:
        """Record, then send, the command."""
        self.inputs.commands.append(_arm_command(q, qd))
        self.arm.command(q, qd)

    def gripper_open(self) -> None:
        """Record, then open."""
        self.inputs.commands.append(("gripper", "open"))
        self.arm.gripper_open()

    def gripper_close(self) -> None:
        """Record, then close."""
        self.inputs.commands.append(("gripper", "close"))
        self.arm.gripper_close()

    def wait_for_next_cycle(self) -> None:
        """The next period."""
        self.arm.wait_for_next_cycle()
        self._tick += 1


class RecordingObservations:
    """An :class:`ObservationSource` that passes ``source``'s observations on and records them."""

    def __init__(self, source: ObservationSource, inputs: LoopInputs) -> None:
        self.source, self.inputs = source, inputs

    def poll(self, t_now: float) -> list:
        """The wrapped source's observations available by t_now (s)."""
        observations = list(self.source.poll(t_now))
        self.inputs.polls.append(observations)
        return observations


class RecordingTruth:
    """The world's true state for the judge, its reads recorded; anything else (the trace's) passes
    through unrecorded."""

    def __init__(self, world: Any, inputs: LoopInputs) -> None:
        self._world, self._inputs = world, inputs

    @property
    def contact_log(self) -> list:
        """The world's contact log (its length at every read is recorded)."""
        log = self._world.contact_log
        self._inputs.truth.setdefault("contact_log", []).append(len(log))
        self._inputs.contacts = list(log)
        return log

    def __getattr__(self, name: str) -> Any:
        value = getattr(self._world, name)
        if name not in TRUTH_READS:
            return value

        def recorded(*args: Any, **kwargs: Any) -> Any:
            out = value(*args, **kwargs)
            self._inputs.truth.setdefault(name, []).append(out)
            return out

        return recorded


class ReplayArm:
    """A :class:`RobotInterface` that plays the recorded joint states back, one per control period,
    and keeps the commands it is sent (in :attr:`commands`, as :attr:`LoopInputs.commands`)."""

    def __init__(self, inputs: LoopInputs) -> None:
        self.inputs = inputs
        self.commands: list[tuple] = []
        self._tick = 0

    @property
    def control_period_s(self) -> float:
        """The recorded control period, s."""
        return self.inputs.control_period_s

    def read(self) -> JointState:
        """The recorded state of this period."""
        if self._tick >= len(self.inputs.joint_states):
            raise RuntimeError(f"replay: the recording ends after {self._tick} control periods")
        return self.inputs.joint_states[self._tick]

    def command(self, q: ArrayLike, qd: ArrayLike | None = None) -> None:
        """Keep the command."""
        self.commands.append(_arm_command(q, qd))

    def gripper_open(self) -> None:
        """Keep the command."""
        self.commands.append(("gripper", "open"))

    def gripper_close(self) -> None:
        """Keep the command."""
        self.commands.append(("gripper", "close"))

    def wait_for_next_cycle(self) -> None:
        """The next recorded period."""
        self._tick += 1


class ReplayObservations:
    """An :class:`ObservationSource` that returns the recorded polls in order."""

    def __init__(self, inputs: LoopInputs) -> None:
        self._polls = iter(inputs.polls)

    def poll(self, t_now: float) -> list:
        """The next recorded poll's observations."""
        try:
            return next(self._polls)
        except StopIteration:
            raise RuntimeError(f"replay: no recorded observations left at t={t_now:.4f} s") from None


class ReplayTruth:
    """The judge's reads of the true state, returned in the recorded order."""

    def __init__(self, inputs: LoopInputs) -> None:
        self._contacts = inputs.contacts
        self._reads = {name: iter(values) for name, values in inputs.truth.items()}

    def _next(self, name: str) -> Any:
        try:
            return next(self._reads[name])
        except (KeyError, StopIteration):
            raise RuntimeError(f"replay: the loop read {name} more often than it was recorded") from None

    @property
    def contact_log(self) -> list:
        """The contact log as long as it was at this read."""
        return self._contacts[: self._next("contact_log")]

    def target_height_above_belt(self) -> float:
        """The recorded value."""
        return self._next("target_height_above_belt")

    def target_tilt(self) -> float:
        """The recorded value."""
        return self._next("target_tilt")

    def target_pose(self):
        """The recorded value."""
        return self._next("target_pose")

    def target_robot_contact(self) -> bool:
        """The recorded value."""
        return self._next("target_robot_contact")

    def min_clearance(self, max_distance_m: float = 0.3) -> float:
        """The recorded value."""
        return self._next("min_clearance")


def replay_episode(
    spec,
    method: str | MethodConfig,
    inputs: LoopInputs,
    seed: int,
    settings: EpisodeSettings | None = None,
    requests: list | None = None,
) -> tuple[EpisodeResult, list[tuple]]:
    """Run the loop of ``method`` on the recording ``inputs`` of an episode of ``spec`` (seed: its
    camera seed), without a simulator. Returns the result and the commands the loop sent."""
    from seqspa.framework.episode import run_loop

    arm = ReplayArm(inputs)
    result = run_loop(
        spec, method, arm, ReplayObservations(inputs), ReplayTruth(inputs), seed, settings, None, requests
    )
    return result, arm.commands
