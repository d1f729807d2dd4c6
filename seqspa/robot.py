"""The UR5 + parallel-gripper robot: kinematics, IK, joint limits and the optimizer's collision model.

All poses are 4x4 homogeneous matrices in the world frame (= the UR5 ``base_link`` frame, z up);
joint values in rad, lengths in m. The compiled core does the work; this module validates inputs and
returns plain numpy values.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike, NDArray

from seqspa import _core
from seqspa.arrays import joint_vector, pose_matrix
from seqspa.robot_description import robot_urdf_path
from seqspa.self_collision import cached_pair_names, certified_pair_names

UR5_JOINTS = (
    "shoulder_pan_joint",
    "shoulder_lift_joint",
    "elbow_joint",
    "wrist_1_joint",
    "wrist_2_joint",
    "wrist_3_joint",
)
HOME_Q = np.array([0.0, -math.pi / 2, math.pi / 2, -math.pi / 2, -math.pi / 2, 0.0])
"""Home configuration (rad): the gripper points down (METHOD.md section 12.1)."""


@dataclass(frozen=True)
class SphereLayout:
    """Layout of the collision control spheres (mirrors C++ ``seqspa::SphereLayout``)."""

    max_spacing_m: float = 0.06  # largest gap between neighbouring sphere centres along a body, m
    bodies_without_spheres: tuple[str, ...] = ("base_link",)  # static bodies need no spheres


@dataclass(frozen=True)
class RobotSpec:
    """What the model needs beyond the URDF (mirrors C++ ``seqspa::RobotSpec``).

    Defaults are the UR5 with the project's 2F-85-like gripper. UR5 datasheet: 180 deg/s on every
    joint, no acceleration limit (torque-limited); 5 rad/s^2 is the ROS-Industrial MoveIt value.
    """

    arm_joints: tuple[str, ...] = UR5_JOINTS  # the 6 arm joints, base to tip
    tool_frame: str = "gripper_tcp"  # tool-centre frame between the finger pads
    flange_frame: str = "tool0"  # the arm's flange frame
    finger_joints: tuple[str, ...] = ("gripper_left_finger_joint", "gripper_right_finger_joint")
    finger_opening_m: float = 0.085  # opening the fingers are locked at, m (0 .. 0.085)
    velocity_limit: tuple[float, ...] = (math.pi,) * 6  # rad/s per joint
    acceleration_limit: tuple[float, ...] = (5.0,) * 6  # rad/s^2 per joint
    spheres: SphereLayout = field(default_factory=SphereLayout)
    # link pairs checked for self-collision; None: the list certified from the model
    # (seqspa.self_collision: adjacent, attached and never-touching pairs left out)
    self_collision_pairs: tuple[tuple[str, str], ...] | None = None

    def to_core(self, self_collision_pairs: tuple[tuple[str, str], ...] = ()) -> _core.RobotSpec:
        """The C++ struct with the same fields; the self-collision pairs are this spec's, else
        ``self_collision_pairs`` (empty: every two links with at least two joints between them)."""
        spec = _core.RobotSpec()
        layout = _core.SphereLayout()
        layout.max_spacing_m = float(self.spheres.max_spacing_m)
        layout.bodies_without_spheres = list(self.spheres.bodies_without_spheres)
        spec.arm_joints = list(self.arm_joints)
        spec.tool_frame = self.tool_frame
        spec.flange_frame = self.flange_frame
        spec.finger_joints = list(self.finger_joints)
        spec.finger_opening_m = float(self.finger_opening_m)
        spec.velocity_limit = joint_vector(self.velocity_limit, "RobotSpec.velocity_limit")
        spec.acceleration_limit = joint_vector(self.acceleration_limit, "RobotSpec.acceleration_limit")
        spec.spheres = layout
        pairs = self.self_collision_pairs if self.self_collision_pairs is not None else self_collision_pairs
        spec.self_collision_pairs = [(str(a), str(b)) for a, b in pairs]
        return spec


@dataclass(frozen=True)
class JointLimits:
    """Arm joint limits, base to tip: positions (rad), velocity (rad/s), acceleration (rad/s^2)."""

    lower: NDArray[np.float64]
    upper: NDArray[np.float64]
    velocity: NDArray[np.float64]
    acceleration: NDArray[np.float64]


@dataclass(frozen=True)
class OrientedBoxes:
    """n oriented boxes: centres (n, 3) m, rotations (n, 3, 3) (columns = box axes), half extents (n, 3) m."""

    centers: NDArray[np.float64]
    rotations: NDArray[np.float64]
    half_extents: NDArray[np.float64]
    bodies: tuple[str, ...]


@dataclass(frozen=True)
class ControlSpheres:
    """m collision control spheres: centres (m, 3) m, radii (m,) m, index of the OBB holding each,
    joint index (1..6) each is fixed to, and whether it is on a gripper part."""

    centers: NDArray[np.float64]
    radii: NDArray[np.float64]
    obb_index: NDArray[np.int64]
    joint: NDArray[np.int64]
    gripper: NDArray[np.bool_]


class Robot:
    """UR5 + gripper: forward kinematics, Jacobians, analytic IK, limits and collision model.

    Args:
        urdf_path: a combined arm + gripper URDF; default the project's UR5 + 2F-85-like gripper,
            composed from the ``example-robot-data`` wheel and ``assets/``.
        spec: joint names, frames, gripper opening and limits (:class:`RobotSpec`).

    Raises:
        SeqspaError: (a ValueError) for a missing or malformed URDF or a spec that does not fit it.
    """

    def __init__(self, urdf_path: str | Path | None = None, spec: RobotSpec | None = None) -> None:
        self.spec = spec or RobotSpec()
        self.urdf_path = Path(urdf_path) if urdf_path is not None else robot_urdf_path()
        pairs = self.spec.self_collision_pairs
        if pairs is None:
            pairs = cached_pair_names(self)
        if pairs is None:  # (the model's own errors first, for a bad URDF or spec)
            _core.RobotModel(str(self.urdf_path), self.spec.to_core(), [])
            pairs = certified_pair_names(self)
        self._core = _core.RobotModel(str(self.urdf_path), self.spec.to_core(pairs), [])
        self._core.tabulate_self_collision()  # (~1 s once per process, not in the first planning call)
        self.joint_names: tuple[str, ...] = tuple(self._core.joint_names)
        self.link_names: tuple[str, ...] = tuple(self._core.link_names)
        self.limits = JointLimits(
            lower=np.array(self._core.lower),
            upper=np.array(self._core.upper),
            velocity=np.array(self._core.velocity_limit),
            acceleration=np.array(self._core.acceleration_limit),
        )
        self.dh_parameters: dict[str, float] = dict(self._core.dh_parameters)

    @property
    def dof(self) -> int:
        """Number of arm joints (6)."""
        return len(self.joint_names)

    def fk(self, q: ArrayLike) -> NDArray[np.float64]:
        """Tool-centre pose world_T_tcp (4, 4) at joint values q (6,), rad."""
        return self._core.frame_pose(joint_vector(q, "q"), None)

    def frame_pose(self, q: ArrayLike, frame: str) -> NDArray[np.float64]:
        """Pose (4, 4) of a named frame (any link or joint frame of the URDF) at q (6,), rad."""
        return self._core.frame_pose(joint_vector(q, "q"), frame)

    def link_poses(self, q: ArrayLike) -> dict[str, NDArray[np.float64]]:
        """World pose (4, 4) of every link frame at q (6,), keyed by link name."""
        poses = self._core.link_poses(joint_vector(q, "q"))
        return dict(zip(self.link_names, poses, strict=True))

    def jacobian(self, q: ArrayLike, frame: str | None = None) -> NDArray[np.float64]:
        """Jacobian (6, 6) of a frame's origin (default: tool centre), world-aligned, rows (v; w).

        Maps joint velocities (rad/s) to the frame's linear (m/s) and angular (rad/s) velocity.
        """
        return self._core.jacobian(joint_vector(q, "q"), frame)

    def ik(self, pose: ArrayLike, q6_hint: float = 0.0) -> NDArray[np.float64]:
        """All analytic IK solutions (n, 6), rad, of a tool-centre pose (4, 4); n = 0 if unreachable.

        Each branch (up to 8) is wrapped into the joint limits and verified by forward kinematics.
        At the wrist singularity (sin q5 = 0) q6 is free and set to ``q6_hint``.
        """
        return self._core.ik_all(pose_matrix(pose), float(q6_hint))

    def ik_nearest(
        self, pose: ArrayLike, seed: ArrayLike, weights: ArrayLike | None = None
    ) -> NDArray[np.float64] | None:
        """The IK solution (6,) nearest ``seed`` (rad), or None when the pose is unreachable.

        Distance: sum_j w_j (q_j - seed_j)^2, each joint shifted by 2 pi multiples towards the seed
        within the limits.
        """
        w = None if weights is None else joint_vector(weights, "weights")
        return self._core.ik_nearest(pose_matrix(pose), joint_vector(seed, "seed"), w)

    def ik_nearest_checked_inputs(
        self, pose: NDArray[np.float64], seed: NDArray[np.float64]
    ) -> NDArray[np.float64] | None:
        """:meth:`ik_nearest` (unit weights) without its argument checks, for hot loops whose pose
        (4, 4) and seed (6,) rad are float64 arrays checked once by the caller."""
        return self._core.ik_nearest(pose, seed, None)

    def within_limits(self, q: ArrayLike) -> bool:
        """True if q (6,) lies within the position limits."""
        array = joint_vector(q, "q")
        return bool(np.all(array >= self.limits.lower) and np.all(array <= self.limits.upper))

    def self_clear(self, q: ArrayLike, margin_m: float = 0.003) -> bool:
        """True if every checked self-collision pair at q (6,) rad is provably at least margin_m (m)
        apart (the planner's goal check: bounding spheres, OBBs, else the links' convex hulls; the
        default is its self_collision_margin_m + validation_min_gap_m). Conservative: the hulls can
        call a pair near whose meshes are not."""
        bounds = self._core.self_gap_bounds(joint_vector(q, "q"), float(margin_m))
        return bool(np.all(bounds >= margin_m))

    def obbs(self, q: ArrayLike | None = None) -> OrientedBoxes:
        """The collision OBBs: in their joint frames when q is None, else in the world at q."""
        centers, rotations, halves = (
            self._core.local_obbs() if q is None else self._core.world_obbs(joint_vector(q, "q"))
        )
        return OrientedBoxes(centers, rotations, halves, tuple(self._core.obb_bodies))

    @property
    def obb_gripper(self) -> tuple[bool, ...]:
        """Whether each OBB is a gripper part (a body below the flange frame)."""
        return tuple(self._core.obb_gripper)

    @property
    def obb_joints(self) -> tuple[int, ...]:
        """Joint index (0 = fixed base, 1..6 arm joints) each OBB is fixed to."""
        return tuple(self._core.obb_joints)

    def spheres(self, q: ArrayLike | None = None) -> ControlSpheres:
        """The collision control spheres: in their joint frames when q is None, else in the world."""
        centers, radii, obb_index, joint, gripper = self._core.local_spheres()
        if q is not None:
            centers = self._core.world_spheres(joint_vector(q, "q"))
        return ControlSpheres(centers, radii, np.asarray(obb_index), np.asarray(joint), np.asarray(gripper))
