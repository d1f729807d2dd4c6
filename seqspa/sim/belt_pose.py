"""A linear belt's pose in the robot base frame: where a user's conveyor stands (issue 20, item 5).

The linear conditions are generated in the *canonical* frame (the default belt: along +x, centre
line y = r, top at z = 0) and mapped to the world by the belt's pose. The belt frame B has its
origin at the centre of the belt's top surface, x along the direction of motion (+v), y across the
belt, z the surface normal: ``R_WB = rot_z(yaw) @ rot_y(-slope)`` (a positive slope makes the belt
rise along +x of B). A canonical point c maps to ``p = origin + R_WB (c - (0, r, 0))``. Static boxes
stand upright on the floor: they follow the pose's yaw, centre and height but not its slope
(:meth:`BeltPose.map_upright`).

The default pose maps every canonical point to itself (today's belt) and is never computed with:
:meth:`BeltPose.is_canonical` lets the callers keep the canonical numbers unchanged bit for bit.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from seqspa.se3 import rot_y, rot_z

__all__ = ["BASE_KEEPOUT_M", "BELT_REACH_M", "MAX_SLOPE_RAD", "BeltPose"]

BASE_KEEPOUT_M = (
    0.12  # the belt's footprint keeps this far from the base's z axis (the base's radius + margin), m
)
BELT_REACH_M = (
    0.85  # some point of the belt's centre line must lie within this of the shoulder, m (UR5 reach)
)
SHOULDER_Z_M = 0.089  # height of the UR5 shoulder above the base frame, m
MAX_SLOPE_RAD = math.radians(20.0)  # steeper belts are refused (the target would slide), rad
HEIGHT_RANGE_M = (-0.30, 0.60)  # belt top heights at the centre accepted, m (the floor is at -0.4 m)


@dataclass(frozen=True)
class BeltPose:
    """A linear belt's frame in the robot base frame (see the module docstring).

    Attributes:
        yaw_rad: direction of motion (+x of the belt frame) about the base z axis, rad (0: along +x).
        height_m: height of the belt's top surface at its centre, m (0: the base's plane).
        slope_rad: rise of the belt along its direction, rad, about its lateral axis (0: level).
        center_xy: (x, y) of the belt's centre in the base frame, m; None: the condition's centre
            (0, r) turned by ``yaw_rad`` about the base z axis (the whole layout turned).
    """

    yaw_rad: float = 0.0
    height_m: float = 0.0
    slope_rad: float = 0.0
    center_xy: tuple[float, float] | None = None

    def resolved(self, radius_m: float) -> BeltPose:
        """This pose with ``center_xy`` filled in for a condition of belt radius r = radius_m (m).

        Raises:
            ValueError: a non-finite field (naming it).
        """
        for name in ("yaw_rad", "height_m", "slope_rad"):
            value = getattr(self, name)
            if not math.isfinite(value):
                raise ValueError(f"BeltPose.{name} must be finite, got {value!r}")
        if self.center_xy is not None:
            return self
        if self.yaw_rad == 0.0:
            return BeltPose(0.0, self.height_m, self.slope_rad, (0.0, float(radius_m)))
        c, s = math.cos(self.yaw_rad), math.sin(self.yaw_rad)
        return BeltPose(self.yaw_rad, self.height_m, self.slope_rad, (-s * radius_m, c * radius_m))

    @property
    def center(self) -> tuple[float, float]:
        """The belt's centre (x, y), m (a resolved pose only)."""
        if self.center_xy is None:
            raise ValueError("BeltPose.center_xy is None: resolve the pose for a belt radius first")
        return self.center_xy

    def is_canonical(self, radius_m: float) -> bool:
        """Whether this is the default belt of radius r = radius_m (m): along +x at y = r, top z = 0."""
        centre = self.resolved(radius_m).center
        return (
            self.yaw_rad == 0.0
            and self.height_m == 0.0
            and self.slope_rad == 0.0
            and centre == (0.0, float(radius_m))
        )

    @property
    def level_along_x(self) -> bool:
        """Whether the belt runs along +x without a slope (only its centre and height may differ)."""
        return self.yaw_rad == 0.0 and self.slope_rad == 0.0

    @property
    def rotation(self) -> NDArray[np.float64]:
        """R_WB (3, 3): the belt frame's axes in the base frame."""
        if self.level_along_x:
            return np.eye(3)
        return rot_z(self.yaw_rad) @ rot_y(-self.slope_rad)

    @property
    def origin(self) -> NDArray[np.float64]:
        """(3,) the centre of the belt's top surface in the base frame, m."""
        return np.array([*self.center, self.height_m], dtype=np.float64)

    @property
    def direction(self) -> NDArray[np.float64]:
        """(3,) the unit direction of motion (+x of the belt frame) in the base frame."""
        return self.rotation[:, 0].copy()

    @property
    def normal(self) -> NDArray[np.float64]:
        """(3,) the belt surface's unit normal (up) in the base frame."""
        return self.rotation[:, 2].copy()

    def frame(self) -> NDArray[np.float64]:
        """T_WB (4, 4): the belt frame in the base frame."""
        pose = np.eye(4)
        pose[:3, :3] = self.rotation
        pose[:3, 3] = self.origin
        return pose

    def to_belt(self, points: ArrayLike) -> NDArray[np.float64]:
        """Base-frame points (..., 3) m in the belt frame (x along the belt, z above its top), m."""
        return (np.asarray(points, dtype=np.float64) - self.origin) @ self.rotation

    def map(self, canonical: ArrayLike, radius_m: float) -> NDArray[np.float64]:
        """Canonical points (..., 3) m (the default belt of radius r = radius_m) to the base frame."""
        c = np.asarray(canonical, dtype=np.float64) - np.array([0.0, radius_m, 0.0])
        return c @ self.rotation.T + self.origin

    def map_upright(self, canonical: ArrayLike, radius_m: float) -> NDArray[np.float64]:
        """As :meth:`map`, without the slope: for boxes standing upright on the floor (..., 3), m."""
        level = BeltPose(self.yaw_rad, self.height_m, 0.0, self.center)
        return level.map(canonical, radius_m)

    def unmap(self, points: ArrayLike, radius_m: float, upright: bool = False) -> NDArray[np.float64]:
        """Inverse of :meth:`map` (or of :meth:`map_upright`): base-frame points (..., 3) m to canonical."""
        pose = BeltPose(self.yaw_rad, self.height_m, 0.0, self.center) if upright else self
        return pose.to_belt(points) + np.array([0.0, radius_m, 0.0])

    def surface_z(self, xy: ArrayLike) -> float:
        """Height (m) of the belt's top plane over the base-frame point (x, y) (m)."""
        n, o = self.normal, self.origin
        x, y = (float(v) for v in np.asarray(xy, dtype=np.float64)[:2])
        return float(o[2] - (n[0] * (x - o[0]) + n[1] * (y - o[1])) / n[2])

    def check(self, length_m: float, width_m: float) -> None:
        """Refuse a belt of this length and width (m) through the robot's base or out of its reach.

        Raises:
            ValueError: naming the field and the value.
        """
        self.resolved(0.0)  # the finite checks
        if abs(self.slope_rad) > MAX_SLOPE_RAD:
            raise ValueError(
                f"BeltPose.slope_rad = {self.slope_rad:.3f} rad: at most {MAX_SLOPE_RAD:.3f} rad "
                "(20 deg) either way"
            )
        if not HEIGHT_RANGE_M[0] <= self.height_m <= HEIGHT_RANGE_M[1]:
            raise ValueError(
                f"BeltPose.height_m = {self.height_m} m: must lie in "
                f"[{HEIGHT_RANGE_M[0]}, {HEIGHT_RANGE_M[1]}] m"
            )
        cx, cy = self.center
        if not (math.isfinite(cx) and math.isfinite(cy)):
            raise ValueError(f"BeltPose.center_xy must be finite, got {self.center_xy!r}")
        # the footprint: the rectangle of half sizes (l/2 cos(slope), w/2) about the centre, turned by yaw
        c, s = math.cos(self.yaw_rad), math.sin(self.yaw_rad)
        along = -(c * cx + s * cy)  # the base axis in the footprint's own coordinates
        across = s * cx - c * cy
        half_along = 0.5 * length_m * math.cos(self.slope_rad)
        gap = math.hypot(max(abs(along) - half_along, 0.0), max(abs(across) - width_m / 2, 0.0))
        if gap < BASE_KEEPOUT_M:
            raise ValueError(
                f"BeltPose.center_xy = ({cx:.3f}, {cy:.3f}) m with yaw_rad = {self.yaw_rad:.3f}: the belt "
                f"passes {gap:.3f} m from the robot's base axis, under {BASE_KEEPOUT_M} m (through the base)"
            )
        t = min(max(along, -half_along), half_along)  # the centre line's point nearest the base axis
        nearest = self.origin + t / math.cos(self.slope_rad) * self.direction
        reach = float(np.linalg.norm(nearest - np.array([0.0, 0.0, SHOULDER_Z_M])))
        if reach > BELT_REACH_M:
            raise ValueError(
                f"BeltPose: the belt's centre line comes no nearer than {reach:.3f} m to the arm's "
                f"shoulder (centre_xy = ({cx:.3f}, {cy:.3f}) m, height_m = {self.height_m} m): out of "
                f"the arm's reach ({BELT_REACH_M} m)"
            )
