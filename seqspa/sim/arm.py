"""The pybullet arm behind the loop's :class:`~seqspa.framework.interfaces.RobotInterface`."""

from __future__ import annotations

from numpy.typing import ArrayLike

from seqspa.framework.interfaces import JointState
from seqspa.sim.world import World

__all__ = ["PybulletArm"]


class PybulletArm:
    """A :class:`~seqspa.framework.interfaces.RobotInterface` on a :class:`World`: position control
    with velocity feed-forward, one physics step per control period (the world's ``time_step_s``)."""

    def __init__(self, world: World) -> None:
        self.world = world

    @property
    def control_period_s(self) -> float:
        """The physics step, s (240 Hz by default)."""
        return self.world.settings.time_step_s

    def read(self) -> JointState:
        """Measured joints (6,) rad and rates (6,) rad/s, stamped with the simulated time."""
        q, qd = self.world.arm_state()
        return JointState(self.world.time, q, qd)

    def command(self, q: ArrayLike, qd: ArrayLike | None = None) -> None:
        """Position targets q (6,) rad with feed-forward qd (6,) rad/s (:meth:`World.command_positions`)."""
        self.world.command_positions(q, qd)

    def gripper_open(self) -> None:
        """Open the fingers (:meth:`World.gripper_open`)."""
        self.world.gripper_open()

    def gripper_close(self) -> None:
        """Close the fingers (:meth:`World.gripper_close`)."""
        self.world.gripper_close()

    def wait_for_next_cycle(self) -> None:
        """Step the physics by one control period."""
        self.world.step(self.control_period_s)
