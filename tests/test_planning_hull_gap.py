"""The validation's certified gap (OBBs refined by the links' convex hulls) against the exact meshes."""

from __future__ import annotations

import numpy as np
import pytest

import seqspa
from seqspa.collision_check import ExactCollisionChecker
from seqspa.planning import Obstacle, Planner, PlannerSettings


@pytest.fixture(scope="module")
def checker(robot) -> ExactCollisionChecker:
    return ExactCollisionChecker(robot)


def test_a_certified_gap_is_a_lower_bound_of_the_meshes_distance(robot, checker):
    """Small boxes placed at random on the surface of a link's OBB (where the OBB overlaps them and a
    round link's hull often keeps away): wherever the planner certifies a gap, the meshes are at least
    that far plus the margin from the box; and the hulls certify some of the boxes the OBBs cannot."""
    settings = PlannerSettings()
    planner = Planner(robot, settings)
    rng = np.random.default_rng(11)
    certified_inside_obb = rejected = 0
    for _ in range(150):
        q = rng.uniform(-np.pi, np.pi, 6)
        obbs = robot.obbs(q)
        i = int(rng.integers(len(obbs.centers)))
        corner = obbs.centers[i] + obbs.rotations[i] @ (
            obbs.half_extents[i] * rng.choice([-1.0, 1.0], 3) * rng.uniform(0.6, 1.0, 3)
        )
        half = rng.uniform(0.003, 0.01, 3)
        obstacle = Obstacle.box(corner, half)
        gap = planner.clearance_bound(q, 0.0, [obstacle])
        exact = checker.min_distance(
            q, seqspa.OrientedBoxes(corner[None], np.eye(3)[None], half[None], ("box",))
        )
        if gap < 0:
            rejected += 1
            continue
        assert exact >= gap + settings.validation_margin_m - 1e-6, (q, corner, gap, exact)
        inflation = settings.validation_margin_m + settings.validation_min_gap_m
        certified_inside_obb += int(planner.in_collision(q, 0.0, [obstacle], inflation))
    assert certified_inside_obb >= 5  # the hulls' refinement at work
    assert rejected >= 5  # and boxes that touch a link are still refused
