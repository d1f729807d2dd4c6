"""Independent verification of planned trajectories: exact meshes at 1 ms, limits, terminal accuracy.

Every trajectory the planner labels feasible can be checked here without the planner's own code:
robot meshes from Pinocchio/coal's Python API (:class:`seqspa.collision_check.ExactCollisionChecker`),
obstacles moved along their Python :class:`Motion`, the spline sampled by :class:`Trajectory`; and the
robot against itself, its non-adjacent geometry pairs (:mod:`seqspa.self_collision`) at the same
samples (:mod:`seqspa.planning.self_clearance`).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from seqspa.collision_check import ExactCollisionChecker
from seqspa.planning.obstacles import Obstacle
from seqspa.planning.self_clearance import min_self_clearance
from seqspa.planning.trajectory import Trajectory
from seqspa.robot import Robot
from seqspa.self_collision import self_collision_pairs

CLEARANCE_CAP_M = 0.05  # clearances above this are reported as this value (saves exact queries)
POSITION_TOLERANCE_M = 0.005
ANGLE_TOLERANCE_RAD = math.radians(2.0)
VELOCITY_TOLERANCE_MPS = 0.01


@dataclass(frozen=True)
class VerificationReport:
    """What the independent check found for one trajectory (distances m, ratios to the robot's limits)."""

    min_clearance_m: float  # exact, capped at CLEARANCE_CAP_M
    min_self_clearance_m: float  # robot to itself, exact below SELF_CLEARANCE_CAP_M (capped there)
    max_velocity_ratio: float
    max_acceleration_ratio: float
    within_position_limits: bool
    terminal_position_error_m: float
    terminal_angle_rad: float
    terminal_velocity_error_mps: float
    samples: int

    @property
    def ok(self) -> bool:
        """Collision-free (obstacles and itself), within every joint limit, and at the pregrasp with
        the target's velocity."""
        return (
            self.min_clearance_m > 0.0
            and self.min_self_clearance_m > 0.0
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
        self.self_pairs = self_collision_pairs(self.checker)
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

    def _min_clearance(self, q, centers, obstacles: Sequence[Obstacle], placed=None) -> float:
        """The exact smallest distance (capped at CLEARANCE_CAP_M) between the robot at the samples
        q (K, 6) and the obstacles at their sampled centres (K, 3) each (``placed``: the geometry
        frames' positions and rotations at q, when already computed).

        A lower bound of the distance from geometry i to obstacle j is carried from its last exact
        query minus every possible motion since (frame translation + rotation angle x reach, plus the
        obstacle's translation). An exact query is made only where both this bound and the far test
        (each geometry lies within its reach of its frame origin) fall below the running minimum, so
        the reported minimum stays exact. Frames are placed for all samples at once (vectorized FK) and
        so are the bounds; the exact queries then run in sample order."""
        n_samples, n_geometry = len(q), len(self._reach)
        if not obstacles:
            return CLEARANCE_CAP_M
        positions, rotations = self.checker.placements_along(q) if placed is None else placed
        motion = np.zeros((n_samples, n_geometry))
        cosine = (np.einsum("knij,knij->kn", rotations[:-1], rotations[1:]) - 1.0) / 2.0
        motion[1:] = np.linalg.norm(np.diff(positions, axis=0), axis=2)
        motion[1:] += np.arccos(np.clip(cosine, -1.0, 1.0)) * self._reach
        travelled, far_gaps = [], []  # per obstacle: (K, n) cumulative motion bound and far-test gap
        for obstacle, center in zip(obstacles, centers, strict=True):
            moved = np.zeros(n_samples)
            moved[1:] = np.linalg.norm(np.diff(center, axis=0), axis=1)
            travelled.append(np.cumsum(motion + moved[:, None], axis=0))
            local = np.abs((positions - center[:, None, :]) @ np.asarray(obstacle.rotation))
            outside = np.maximum(local - np.asarray(obstacle.half_extents), 0.0)
            gap = np.linalg.norm(outside, axis=2) - self._reach
            if obstacle.ignore_gripper:
                gap[:, self._gripper] = np.inf
            far_gaps.append(gap)
        gaps = np.stack(far_gaps, axis=1)  # (K, J, n)
        last_distance = np.full((len(obstacles), n_geometry), -np.inf)
        last_travelled = np.zeros((len(obstacles), n_geometry))
        min_clearance = CLEARANCE_CAP_M
        placed_at = -1
        for k, j, i in np.argwhere(gaps < CLEARANCE_CAP_M):  # sample order, as the bound needs
            if gaps[k, j, i] >= min_clearance:
                continue
            lower = last_distance[j, i] - (travelled[j][k, i] - last_travelled[j, i])
            if lower >= min_clearance:
                continue
            if placed_at != k:
                self.checker.update(q[k])
                placed_at = k
            obstacle = obstacles[j]
            distance = self.checker.distance_to_box(
                int(i), centers[j][k], obstacle.rotation, obstacle.half_extents
            )
            last_distance[j, i], last_travelled[j, i] = distance, travelled[j][k, i]
            min_clearance = min(min_clearance, distance)
        return float(min_clearance)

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
        placed = self.checker.placements_along(q)
        centers = [obstacle.center(times) for obstacle in obstacles]
        min_clearance = self._min_clearance(q, centers, obstacles, placed)
        self_clearance, _ = min_self_clearance(self.checker, self.self_pairs, q, placed[0])
        end_pose = robot.fk(q[-1])
        end_velocity = (robot.jacobian(q[-1]) @ qd[-1])[:3]
        rotation_error = end_pose[:3, :3].T @ np.asarray(pregrasp_pose)[:3, :3]
        angle = math.acos(float(np.clip((np.trace(rotation_error) - 1) / 2, -1.0, 1.0)))
        return VerificationReport(
            min_clearance_m=float(min_clearance),
            min_self_clearance_m=float(self_clearance),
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
