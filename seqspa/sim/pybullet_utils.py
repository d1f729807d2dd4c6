"""Small pybullet helpers: a quiet DIRECT connection and joint lookup by name."""

from __future__ import annotations

import contextlib
import os
import sys
from collections.abc import Iterator
from typing import Any, Self


@contextlib.contextmanager
def silenced_output() -> Iterator[None]:
    """Redirect the process's C-level stdout and stderr to /dev/null (pybullet prints from C).

    pybullet reports real errors as Python exceptions, which this does not touch."""
    sys.stdout.flush()
    sys.stderr.flush()
    with open(os.devnull, "w") as devnull:
        saved = [os.dup(1), os.dup(2)]
        try:
            os.dup2(devnull.fileno(), 1)
            os.dup2(devnull.fileno(), 2)
            yield
        finally:
            for fd, copy in zip((1, 2), saved, strict=True):
                os.dup2(copy, fd)
                os.close(copy)


def import_pybullet():
    """Import pybullet, or raise an ImportError that names the package to install."""
    try:
        with silenced_output():  # its import prints a build banner
            import pybullet
    except ImportError as error:  # pragma: no cover - pybullet is a core dependency
        raise ImportError("seqspa.sim needs pybullet: pip install pybullet") from error
    return pybullet


def connect_direct() -> int:
    """A new headless (DIRECT) pybullet client id, with its banner silenced."""
    pybullet = import_pybullet()
    with silenced_output():
        return pybullet.connect(pybullet.DIRECT)


def joint_indices(body: int, client: int) -> dict[str, int]:
    """Joint name -> pybullet joint index of a loaded body."""
    pybullet = import_pybullet()
    count = pybullet.getNumJoints(body, physicsClientId=client)
    return {pybullet.getJointInfo(body, j, physicsClientId=client)[1].decode(): j for j in range(count)}


def pose_robot(body: int, client: int, robot, q) -> dict[str, int]:
    """Put a loaded robot body at arm configuration q (6,) rad with its fingers half open, as the
    robot model places them; returns its joint indices by name."""
    pybullet = import_pybullet()
    joints = joint_indices(body, client)
    for name, value in zip(robot.joint_names, q, strict=True):
        pybullet.resetJointState(body, joints[name], float(value), physicsClientId=client)
    half_open = 0.5 * robot.spec.finger_opening_m
    for name in robot.spec.finger_joints:
        pybullet.resetJointState(body, joints[name], half_open, physicsClientId=client)
    return joints


class PybulletSession:
    """Owns one pybullet client (``self._p``, the module; ``self._client``, the id): a context
    manager whose ``close`` disconnects it once."""

    _p: Any
    _client: int | None = None

    def __enter__(self) -> Self:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def close(self) -> None:
        """Disconnect the pybullet client (idempotent)."""
        if self._client is not None:
            self._p.disconnect(physicsClientId=self._client)
            self._client = None
