"""Seeded UR5 planning scenes: a belt, a moving target with 10 pregrasps, and 0-3 obstacles.

The layout follows METHOD.md section 12: belt along world x at y = r (top at z = 0), the target riding
it at 0.05-0.10 m/s, and obstacles of three kinds: static boxes in the regions around the robot, a box
riding the belt beside the target, and an external box sweeping above the belt at 0.2-0.8 m.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cache

import numpy as np
from numpy.typing import NDArray

from seqspa.planning.obstacles import Obstacle
from seqspa.prediction import Motion
from seqspa.robot import HOME_Q, Robot
from seqspa.se3 import rot_y, rot_z

PREGRASPS = 10
BACK_OFF_M = 0.05  # pregrasp distance behind the grasp along the approach axis (METHOD 4)
HORIZON_S = 12.0  # the scene's motions are defined (as straight lines) over this long
START_CLEARANCE_M = 0.05  # static posts keep at least this far from the arm's OBBs at the start


@cache
def _planner():
    from seqspa.planning.planner import Planner

    return Planner(Robot())


@dataclass(frozen=True)
class Scene:
    """One planning problem (world frame = UR5 base_link, SI units)."""

    seed: int
    q_start: NDArray[np.float64]
    t_now: float
    target_motion: Motion
    target_rotation: NDArray[np.float64]
    target_half_extents: NDArray[np.float64]
    pregrasps: NDArray[np.float64]  # (k, 4, 4) object_T_tool
    obstacles: tuple[Obstacle, ...]  # the belt, the target (ignore_gripper) and 0-3 others
    kinds: tuple[str, ...]  # kinds of the other obstacles: "static", "belt", "external"


def _line(start: NDArray[np.float64], velocity: NDArray[np.float64], t0: float = 0.0) -> Motion:
    """Uniform straight motion from ``start`` at t0 (a degree-1 Bezier over HORIZON_S, then its tail)."""
    return Motion(np.array([start, start + velocity * HORIZON_S]), t0, HORIZON_S, t0)


def pregrasps_for(half_extents: NDArray[np.float64], count: int = PREGRASPS) -> NDArray[np.float64]:
    """object_T_tool of ``count`` pregrasps around the top of a box: approach tilted 0 or +-25 deg from
    straight down, closing axis turned in even steps about the object's z axis."""
    out = []
    for k in range(count):
        yaw = math.pi * k / count
        tilt = (0.0, math.radians(25.0), -math.radians(25.0))[k % 3]
        rotation = rot_z(yaw) @ rot_y(tilt) @ np.diag([1.0, -1.0, -1.0])  # z_G points down (tilted)
        grasp = np.array([0.0, 0.0, half_extents[2] - 0.02])  # 2 cm below the top face
        pose = np.eye(4)
        pose[:3, :3] = rotation
        pose[:3, 3] = grasp - BACK_OFF_M * rotation[:, 2]
        out.append(pose)
    return np.array(out)


def make_scene(seed: int, n_obstacles: int | None = None) -> Scene:
    """The seeded scene number ``seed`` (0-3 obstacles unless ``n_obstacles`` is given)."""
    rng = np.random.default_rng([20261212, seed])
    r = rng.uniform(0.35, 0.55)
    speed = rng.uniform(0.05, 0.10) * rng.choice([-1.0, 1.0])
    half = np.array([rng.uniform(0.025, 0.04), rng.uniform(0.025, 0.045), rng.uniform(0.04, 0.09)])
    start = np.array([-math.copysign(rng.uniform(0.30, 0.50), speed), r, half[2]])
    velocity = np.array([speed, 0.0, 0.0])
    target_motion = _line(start, velocity)
    target_rotation = rot_z(rng.uniform(-math.pi, math.pi))
    obstacles = [
        Obstacle.box([0.0, r, -0.01], [1.2, 0.15, 0.01], clearance_m=0.02, gripper_clearance_m=0.01),
        Obstacle(half, target_rotation, target_motion, clearance_m=0.03, ignore_gripper=True),
    ]
    kinds: list[str] = []
    count = int(rng.integers(0, 4)) if n_obstacles is None else n_obstacles
    for kind in rng.choice(["static", "belt", "external"], size=count):
        kinds.append(str(kind))
        if kind == "static":  # a post in one of the regions around the robot (METHOD 12.2, condition 2)
            sector = [(10, 60), (120, 170), (200, 340)][int(rng.integers(0, 3))]
            while True:
                azimuth = math.radians(rng.uniform(*sector))
                radius = rng.uniform(0.30, 0.55)
                center = np.array([radius * math.cos(azimuth), radius * math.sin(azimuth)])
                height = rng.uniform(0.3, 0.6)
                post = Obstacle.box([*center, height / 2], [0.03, 0.03, height / 2])
                if abs(center[1] - r) > 0.2 and not _planner().in_collision(
                    HOME_Q, 0.0, [post], START_CLEARANCE_M
                ):
                    break
            obstacles.append(post)
        elif kind == "belt":  # riding the belt beside the target (condition 3)
            side = rng.uniform(0.025, 0.04, size=2)
            height = rng.uniform(0.04, 0.10)
            offset = np.array(
                [rng.choice([-1.0, 1.0]) * rng.uniform(0.12, 0.20), rng.uniform(-0.05, 0.05), 0]
            )
            center = start + offset
            center[2] = height
            obstacles.append(Obstacle(np.array([*side, height]), np.eye(3), _line(center, velocity)))
        else:  # sweeping above the belt (condition 4)
            half_side = float(rng.uniform(0.04, 0.075))
            center = np.array(
                [start[0] + rng.uniform(-0.3, 0.3), r + rng.uniform(-0.1, 0.1), rng.uniform(0.2, 0.8)]
            )
            sweep = np.array([rng.uniform(0.05, 0.15) * rng.choice([-1.0, 1.0]), 0.0, 0.0])
            obstacles.append(Obstacle(np.full(3, half_side), np.eye(3), _line(center, sweep)))
    return Scene(
        seed=seed,
        q_start=HOME_Q.copy(),
        t_now=0.0,
        target_motion=target_motion,
        target_rotation=target_rotation,
        target_half_extents=half,
        pregrasps=pregrasps_for(half),
        obstacles=tuple(obstacles),
        kinds=tuple(kinds),
    )
