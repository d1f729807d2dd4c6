"""The planner's escapes from two traps found in harness episodes (issue 3): a start that lies inside
the belt's clearance (by the sphere model), and a straight joint path that sweeps the forearm through
a static post. Both scenes are the first planning calls of seeded Table 1 episodes, rebuilt by hand."""

from __future__ import annotations

import numpy as np
import pytest

from seqspa.planning import PlannerSettings
from seqspa.planning.obstacles import Obstacle
from seqspa.planning.planner import Planner
from seqspa.planning.verify import TrajectoryVerifier
from seqspa.prediction import Motion
from seqspa.robot import HOME_Q

T0 = 0.55  # s, when the first plan is requested in those episodes


def _yaw(angle: float) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def _pregrasp(rotation: list[list[float]], offset: tuple[float, float, float]) -> np.ndarray:
    """object_T_tool with the given rotation and tool-centre offset (m)."""
    pose = np.eye(4)
    pose[:3, :3] = rotation
    pose[:3, 3] = offset
    return pose


C20, S20 = np.cos(np.radians(20.0)), np.sin(np.radians(20.0))  # grasps from above, tilted 20 degrees


def _belt_and_target(y: float, start_x: float, z: float, speed: float, half: tuple[float, float, float]):
    motion = Motion(np.array([[start_x, y, z], [start_x + 2.0 * speed, y, z]]), T0, 2.0, T0)
    belt = Obstacle.box([0.0, y, -0.02], [1.0, 0.15, 0.02], clearance_m=0.02, gripper_clearance_m=0.01)
    target = Obstacle(np.array(half), np.eye(3), motion, clearance_m=0.03, gripper_clearance_m=0.005)
    return motion, [belt, target]


def _sphere_gap(robot, q, box: Obstacle) -> float:
    """Smallest gap (m) of the arm's (non-gripper) control spheres at q to a static box."""
    spheres = robot.spheres(q)
    center = box.center(0.0)
    gaps = []
    for x, radius, gripper in zip(spheres.centers, spheres.radii, spheres.gripper, strict=True):
        excess = np.abs((x - center) @ box.rotation) - box.half_extents
        outside = np.linalg.norm(np.maximum(excess, 0.0)) + min(excess.max(), 0.0)
        if not gripper:
            gaps.append(outside - radius)
    return float(min(gaps))


def _plan(robot, settings: PlannerSettings, motion, rotation, pregrasp, obstacles):
    """The planner's candidate for one pregrasp from HOME_Q at T0."""
    result = Planner(robot, settings).plan(HOME_Q, T0, motion, rotation, pregrasp[None], obstacles)
    return result.candidates[0]


def _assert_verified(robot, candidate, obstacles) -> None:
    assert candidate.status == "ok"
    report = TrajectoryVerifier(robot).verify(
        candidate.trajectory, obstacles, candidate.pregrasp_pose, candidate.pregrasp_velocity
    )
    assert report.ok, report


def test_a_start_inside_the_belt_clearance_is_planned_away_from_it(robot):
    # Belt centre line 0.354 m from the base: at HOME_Q the upper arm's lowest control sphere already
    # reaches into the belt slab, which no trajectory from this start can undo.
    motion, obstacles = _belt_and_target(0.354, -0.49, 0.125, 0.088, (0.0325, 0.049, 0.125))
    belt = obstacles[0]
    assert _sphere_gap(robot, HOME_Q, belt) < belt.clearance_m
    pregrasp = _pregrasp([[0, 1, 0], [C20, 0, S20], [S20, 0, -C20]], (0.0, -0.017, 0.158))
    candidate = _plan(robot, PlannerSettings(time_budget_s=0.0), motion, _yaw(-2.685), pregrasp, obstacles)
    _assert_verified(robot, candidate, obstacles)


POSTS = [
    ((0.2849, 0.2365, 0.2618), (0.03, 0.03, 0.2642)),
    ((-0.3284, 0.0573, 0.2581), (0.03, 0.03, 0.2581)),
    ((0.2569, -0.3417, 0.2475), (0.03, 0.03, 0.2521)),
]


@pytest.mark.parametrize("lifted", [False, True])
def test_the_lifted_guess_clears_a_post_the_straight_path_hits(robot, lifted):
    motion, obstacles = _belt_and_target(0.4576, -0.32, 0.042, 0.069, (0.025, 0.0485, 0.041))
    obstacles += [Obstacle.box(center, half, clearance_m=0.05) for center, half in POSTS]
    pregrasp = _pregrasp([[0, -1, 0], [-C20, 0, -S20], [S20, 0, -C20]], (0.0, -0.003, 0.075))
    # (no rescue: its longer runs from the approach guess find a way round since the hull gaps)
    settings = PlannerSettings(time_budget_s=0.0, lifted_guess=lifted, rescue_max_iterations=0)
    candidate = _plan(robot, settings, motion, _yaw(0.2187), pregrasp, obstacles)
    if lifted:
        _assert_verified(robot, candidate, obstacles)
    else:  # the trap this guess exists for: without it the optimizer ends in a local minimum
        assert candidate.status in ("collision", "limit_violation")
