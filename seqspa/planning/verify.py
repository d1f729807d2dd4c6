"""Independent verification of planned trajectories: exact meshes at 1 ms, limits, terminal accuracy.

Every trajectory the planner labels feasible can be checked here without the planner's own code:
robot meshes from Pinocchio/coal's Python API (:class:`seqspa.collision_check.ExactCollisionChecker`),
obstacles moved along their Python :class:`Motion`, the spline sampled by :class:`Trajectory`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from seqspa.collision_check import ExactCollisionChecker
from seqspa.planning.obstacles import Obstacle
from seqspa.planning.trajectory import Trajectory
from seqspa.robot import Robot

CLEARANCE_CAP_M = 0.05  # clearances above this are reported as this value (saves exact queries)
POSITION_TOLERANCE_M = 0.005
ANGLE_TOLERANCE_RAD = math.radians(2.0)
VELOCITY_TOLERANCE_MPS = 0.01


@dataclass(frozen=True)
class VerificationReport:
    """What the independent check found for one trajectory (distances m, ratios to the robot's limits)."""

    min_clearance_m: float  # exact, capped at CLEARANCE_CAP_M
    max_velocity_ratio: float
    max_acceleration_ratio: float
    within_position_limits: bool
    terminal_position_error_m: float
    terminal_angle_rad: float
    terminal_velocity_error_mps: float
    samples: int

    @property
    def ok(self) -> bool:
        """Collision-free, within every joint limit, and at the pregrasp with the target's velocity."""
        return (
            self.min_clearance_m > 0.0
            and self.max_velocity_ratio <= 1.0
            and self.max_acceleration_ratio <= 1.0
            and self.within_position_limits
            and self.terminal_position_error_m < POSITION_TOLERANCE_M
            and self.terminal_angle_rad < ANGLE_TOLERANCE_RAD
            and self.terminal_velocity_error_mps < VELOCITY_TOLERANCE_MPS
        )


class TrajectoryVerifier:
    """Checks trajectories of one robot against obstacles with exact meshes.

    Args:
        robot: the robot; its hardware limits (``robot.limits``) are the ones checked.
        step_s: sampling step, s (1 ms by default).
    """

    def __init__(self, robot: Robot, step_s: float = 1e-3) -> None:
        self.robot = robot
        self.step_s = float(step_s)
        self.checker = ExactCollisionChecker(robot)
        gripper = dict(zip(robot.obbs().bodies, robot.obb_gripper, strict=True))
        self._gripper = np.array([gripper[body] for body in self.checker.bodies])
        # Bounding radius of each geometry about its frame origin, for a cheap far-away test.
        local = robot.obbs()
        index = {body: i for i, body in enumerate(local.bodies)}
        self._reach = np.array(
            [
                self._geometry_reach(i, local.centers[index[body]], local.half_extents[index[body]])
                for i, body in enumerate(self.checker.bodies)
            ]
        )

    def _geometry_reach(self, i: int, obb_center, obb_half) -> float:
        # The OBB (which contains the mesh, a tested invariant) is in the joint frame; the geometry
        # frame sits at its placement in that frame, so the reach bounds both offsets.
        placement = self.checker.geometry.geometryObjects[i].placement.translation
        return float(np.linalg.norm(np.asarray(obb_center) - placement) + np.linalg.norm(obb_half))

    def verify(
        self,
        trajectory: Trajectory,
        obstacles: Sequence[Obstacle],
        pregrasp_pose: ArrayLike,
        pregrasp_velocity: ArrayLike,
    ) -> VerificationReport:
        """Sample the trajectory every ``step_s`` and check clearance, limits and the end state.

        Gripper geometries are not checked against obstacles marked ``ignore_gripper`` (the target),
        as in the planner.
        """
        robot, limits = self.robot, self.robot.limits
        times = np.arange(trajectory.t_start, trajectory.t_end, self.step_s)
        times = np.append(times, trajectory.t_end)
        q, qd, qdd = trajectory.sample(times)
        min_clearance = CLEARANCE_CAP_M
        centers = [obstacle.center(times) for obstacle in obstacles]  # (k, 3) each
        n_geometry = len(self._reach)
        # lower[j, i]: a lower bound of the distance from geometry i to obstacle j, carried from the
        # last exact query minus every possible motion since (frame translation + rotation angle x
        # reach, plus the obstacle's translation). An exact query is made only where both this bound
        # and the far test fall below the running minimum, so the reported minimum stays exact.
        lower = np.full((len(obstacles), n_geometry), -np.inf)
        previous_positions = previous_rotations = None
        for k, q_t in enumerate(q):
            self.checker.update(q_t)
            positions = np.array([self.checker.geometry_position(i) for i in range(n_geometry)])
            rotations = np.array([self.checker.geometry_rotation(i) for i in range(n_geometry)])
            if previous_positions is not None:
                cosine = (np.einsum("nij,nij->n", previous_rotations, rotations) - 1.0) / 2.0
                motion = np.linalg.norm(positions - previous_positions, axis=1)
                motion += np.arccos(np.clip(cosine, -1.0, 1.0)) * self._reach
                for j, center in enumerate(centers):
                    lower[j] -= motion + np.linalg.norm(center[k] - center[k - 1])
            previous_positions, previous_rotations = positions, rotations
            for j, (obstacle, center) in enumerate(zip(obstacles, centers, strict=True)):
                # Far test: each geometry lies within its reach of its frame origin.
                local = np.abs((positions - center[k]) @ np.asarray(obstacle.rotation))
                outside = np.maximum(local - np.asarray(obstacle.half_extents), 0.0)
                gap = np.linalg.norm(outside, axis=1) - self._reach
                for i in np.flatnonzero((gap < min_clearance) & (lower[j] < min_clearance)):
                    if obstacle.ignore_gripper and self._gripper[i]:
                        continue
                    distance = self.checker.distance_to_box(
                        int(i), center[k], obstacle.rotation, obstacle.half_extents
                    )
                    lower[j, i] = distance
                    min_clearance = min(min_clearance, distance)
        end_pose = robot.fk(q[-1])
        end_velocity = (robot.jacobian(q[-1]) @ qd[-1])[:3]
        rotation_error = end_pose[:3, :3].T @ np.asarray(pregrasp_pose)[:3, :3]
        angle = math.acos(float(np.clip((np.trace(rotation_error) - 1) / 2, -1.0, 1.0)))
        return VerificationReport(
            min_clearance_m=float(min_clearance),
            max_velocity_ratio=float(np.max(np.abs(qd) / limits.velocity)),
            max_acceleration_ratio=float(np.max(np.abs(qdd) / limits.acceleration)),
            within_position_limits=bool(np.all(q >= limits.lower) and np.all(q <= limits.upper)),
            terminal_position_error_m=float(
                np.linalg.norm(end_pose[:3, 3] - np.asarray(pregrasp_pose)[:3, 3])
            ),
            terminal_angle_rad=angle,
            terminal_velocity_error_mps=float(np.linalg.norm(end_velocity - np.asarray(pregrasp_velocity))),
            samples=int(times.size),
        )
