"""Obstacles for the planner: oriented boxes that stay put or move along a predicted :class:`Motion`."""

from __future__ import annotations

import threading
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from seqspa import _core
from seqspa.arrays import real_array
from seqspa.prediction import Motion


def body_motion(motion: Motion) -> _core.BodyMotion:
    """The C++ form of a predicted motion (the same curve, evaluated in C++). The latest conversions
    are kept (a Motion is immutable: frozen, read-only control points), since the loop hands the same
    predictions to the planner and to every collision check of a tick."""
    entry = _CORE_MOTIONS.get(id(motion))
    if entry is not None and entry[0] is motion:
        return entry[1]
    points = real_array(motion.control_points, "motion.control_points")
    yaw = {}
    if motion.yaw_ref is not None:  # the target's yaw turns its pregrasps (Planner.plan)
        yaw = {"yaw_ref": motion.yaw_ref, "yaw_rate": motion.yaw_rate, "t_observed": motion.t_observed}
    core = _core.BodyMotion(points, float(motion.t_start), float(motion.duration), **yaw)
    with _CORE_MOTIONS_LOCK:
        if len(_CORE_MOTIONS) >= _CORE_MOTIONS_KEPT:
            del _CORE_MOTIONS[next(iter(_CORE_MOTIONS))]  # the oldest
        _CORE_MOTIONS[id(motion)] = (motion, core)  # the Motion kept too, so that its id is not reused
    return core


_CORE_MOTIONS: dict[int, tuple[Motion, _core.BodyMotion]] = {}
_CORE_MOTIONS_KEPT = 64
_CORE_MOTIONS_LOCK = threading.Lock()


@dataclass(frozen=True)
class Obstacle:
    """An oriented box whose centre follows ``motion``; its orientation is held fixed.

    Attributes:
        half_extents: (3,) half sizes along the box axes, m.
        rotation: (3, 3) world_R_box.
        motion: the centre's motion (``Motion.static`` for a fixed box).
        clearance_m: clearance the optimizer keeps from the arm's collision spheres, m.
        gripper_clearance_m: the same for the gripper's spheres, m.
        ignore_gripper: True for the grasp target: the gripper may come close (the approach is the
            Cartesian controller's business); the arm links still keep away.

    An obstacle is a value: its arrays are read-only float64 copies, so its C++ form is made once
    (the loop hands the same obstacles to the filter, the planner and every check of a tick).
    """

    half_extents: NDArray[np.float64]
    rotation: NDArray[np.float64]
    motion: Motion
    clearance_m: float = 0.05
    gripper_clearance_m: float = 0.01
    ignore_gripper: bool = False

    def __post_init__(self) -> None:
        for name in ("half_extents", "rotation"):
            try:
                array = np.array(getattr(self, name), dtype=np.float64)  # a copy the caller cannot change
            except (TypeError, ValueError):
                continue  # to_core() refuses it by name
            array.setflags(write=False)
            object.__setattr__(self, name, array)

    def __getstate__(self) -> dict:
        """Pickled without its C++ form (made again on use)."""
        return {k: v for k, v in self.__dict__.items() if k != "_core"}

    @classmethod
    def box(
        cls,
        center: ArrayLike,
        half_extents: ArrayLike,
        rotation: ArrayLike | None = None,
        t: float = 0.0,
        clearance_m: float = 0.05,
        gripper_clearance_m: float = 0.01,
        ignore_gripper: bool = False,
    ) -> Obstacle:
        """A static box with centre (3,) m at time t (s); the other fields as the class's."""
        return cls(
            half_extents=real_array(half_extents, "half_extents"),
            rotation=np.eye(3) if rotation is None else real_array(rotation, "rotation"),
            motion=Motion.static(real_array(center, "center"), t),
            clearance_m=clearance_m,
            gripper_clearance_m=gripper_clearance_m,
            ignore_gripper=ignore_gripper,
        )

    def center(self, t: float | ArrayLike) -> NDArray[np.float64]:
        """Box centre, m: (3,) at absolute time t (s), (k, 3) at times (k,)."""
        return self.motion.position(t)

    def to_core(self) -> _core.Obstacle:
        """The C++ obstacle (validates shapes, finiteness, rotation and clearances), made once."""
        core: _core.Obstacle | None = self.__dict__.get("_core")
        if core is None:
            core = _core.Obstacle(
                real_array(self.half_extents, "half_extents"),
                real_array(self.rotation, "rotation"),
                body_motion(self.motion),
                float(self.clearance_m),
                float(self.gripper_clearance_m),
                bool(self.ignore_gripper),
            )
            object.__setattr__(self, "_core", core)
        return core
