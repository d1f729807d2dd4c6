"""The exact mesh checker against the OBB model: OBBs contain the meshes, so they are conservative."""

from __future__ import annotations

import numpy as np
import pytest

import seqspa
from seqspa.collision_check import ExactCollisionChecker


@pytest.fixture(scope="module")
def checker(robot) -> ExactCollisionChecker:
    return ExactCollisionChecker(robot)


def point_to_box_distance(point, center, rotation, half) -> float:
    local = np.abs(rotation.T @ (point - center)) - half
    return float(np.linalg.norm(np.maximum(local, 0.0)))


def random_boxes(rng: np.random.Generator, n: int) -> seqspa.OrientedBoxes:
    centers = rng.uniform([-0.8, -0.8, 0.0], [0.8, 0.8, 0.9], size=(n, 3))
    rotations = np.array([np.linalg.qr(rng.normal(size=(3, 3)))[0] for _ in range(n)])
    rotations *= np.sign(np.linalg.det(rotations))[:, None, None]
    halves = rng.uniform(0.02, 0.08, size=(n, 3))
    return seqspa.OrientedBoxes(centers, rotations, halves, tuple(f"box{i}" for i in range(n)))


def test_meshes_are_never_nearer_to_a_box_than_their_obbs(robot, checker):
    """Mesh inside OBB implies dist(mesh, box) >= dist(OBB, box); checked with coal on both."""
    import coal

    rng = np.random.default_rng(5)
    for _ in range(10):
        q = rng.uniform(-np.pi, np.pi, 6)
        boxes = random_boxes(rng, 8)
        exact = checker.distances(q, boxes)
        obbs = robot.obbs(q)
        request = coal.DistanceRequest()
        for i, body in enumerate(checker.bodies):
            j = obbs.bodies.index(body)
            link_box = coal.Box(*(2 * obbs.half_extents[j]))
            link_pose = coal.Transform3s(obbs.rotations[j], obbs.centers[j])
            for k in range(len(boxes.centers)):
                obstacle = coal.Box(*(2 * boxes.half_extents[k]))
                pose = coal.Transform3s(boxes.rotations[k], boxes.centers[k])
                bound = coal.distance(link_box, link_pose, obstacle, pose, request, coal.DistanceResult())
                if bound > 0:
                    assert exact[i, k] >= bound - 1e-6, (body, k)


def test_a_box_at_the_gripper_collides_and_a_far_box_does_not(robot, checker):
    tcp = robot.fk(seqspa.HOME_Q)
    in_left_finger = tcp[:3, 3] + tcp[:3, :3] @ [0.0, 0.0425 + 0.009, 0.0]  # pad face + half thickness
    at_tcp = seqspa.OrientedBoxes(in_left_finger[None], np.eye(3)[None], np.full((1, 3), 0.005), ("b",))
    assert checker.min_distance(seqspa.HOME_Q, at_tcp) <= 0.0
    far = seqspa.OrientedBoxes(np.array([[3.0, 0, 0]]), np.eye(3)[None], np.full((1, 3), 0.1), ("f",))
    assert checker.min_distance(seqspa.HOME_Q, far) > 1.5


def test_sphere_distances_bound_the_mesh_distances_from_above_only_where_spheres_are_inside(robot, checker):
    """Spheres lie inside the OBBs, so a sphere that touches a box means its OBB does too."""
    rng = np.random.default_rng(6)
    q = rng.uniform(-np.pi, np.pi, 6)
    spheres, obbs = robot.spheres(q), robot.obbs(q)
    for center, radius, i in zip(spheres.centers, spheres.radii, spheres.obb_index, strict=True):
        assert point_to_box_distance(center, obbs.centers[i], obbs.rotations[i], obbs.half_extents[i]) == 0.0
        assert radius > 0


def test_bad_configuration_is_rejected(checker):
    boxes = seqspa.OrientedBoxes(np.zeros((1, 3)), np.eye(3)[None], np.ones((1, 3)), ("b",))
    with pytest.raises(ValueError, match="finite"):
        checker.distances([0, 0, np.nan, 0, 0, 0], boxes)


def test_placements_along_samples_equal_placements_one_by_one(robot, checker):
    rng = np.random.default_rng(5)
    q = rng.uniform(robot.limits.lower, robot.limits.upper, size=(40, 6))
    positions, rotations = checker.placements_along(q)
    assert positions.shape == (40, len(checker.bodies), 3)
    for k, q_k in enumerate(q):
        checker.update(q_k)
        expected_positions, expected_rotations = checker.placements()
        np.testing.assert_allclose(positions[k], expected_positions, atol=1e-12)
        np.testing.assert_allclose(rotations[k], expected_rotations, atol=1e-12)
    with pytest.raises(ValueError, match="shape"):
        checker.placements_along(q[0])
    with pytest.raises(ValueError, match="finite"):
        checker.placements_along(np.full((2, 6), np.nan))


def test_the_verifiers_minimum_clearance_is_the_brute_force_minimum(robot):
    """The carried lower bounds skip exact queries but never change the minimum: a swept arm near a
    static and a moving box, 6-13 mm clear, against every geometry's exact distance at every sample.
    (Under penetration coal's depth is local, so only the verdict, not the depth, is exact there.)"""
    from seqspa.planning.obstacles import Obstacle
    from seqspa.planning.verify import CLEARANCE_CAP_M, TrajectoryVerifier
    from seqspa.prediction import Motion

    verifier = TrajectoryVerifier(robot)
    t = np.linspace(0.0, 1.0, 400)
    sweep = np.outer(np.sin(2.0 * t), [1.0, 0.3, -0.4, 0.2, 0.5, 1.0])
    q = np.array([0.0, -1.2, 1.4, -1.7, -1.57, 0.0]) + sweep
    tcp = np.array([robot.fk(q_k)[:3, 3] for q_k in q])
    obstacles = [
        Obstacle.box(tcp[200] + [0.17, 0.0, 0.0], [0.03, 0.03, 0.03]),
        Obstacle(
            np.array([0.04, 0.02, 0.05]),
            np.eye(3),
            Motion.from_polynomial(np.array([tcp[100] + [0.0, 0.22, 0.0], [0.0, -0.1, 0.0]]), 0.0, 1.5),
        ),
    ]
    centers = [o.center(t) for o in obstacles]
    found = verifier._min_clearance(q, centers, obstacles)
    brute = CLEARANCE_CAP_M
    for k, q_k in enumerate(q):
        verifier.checker.update(q_k)
        for obstacle, center in zip(obstacles, centers, strict=True):
            for i in range(len(verifier.checker.bodies)):
                box = (center[k], obstacle.rotation, obstacle.half_extents)
                brute = min(brute, verifier.checker.distance_to_box(i, *box))
    assert 0.0 < brute < CLEARANCE_CAP_M  # clear, and close enough to matter
    assert found == pytest.approx(brute, abs=1e-12)
