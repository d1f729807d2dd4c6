"""The verifier's self-collision check: a folded arm collides with itself (as pybullet's own
closest-point query agrees), HOME and planned trajectories do not, and the carried bound never
changes the minimum (against every checked pair's exact distance at every sample)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from seqspa.planning.self_clearance import SELF_CLEARANCE_CAP_M, min_self_clearance
from seqspa.planning.trajectory import Trajectory
from seqspa.planning.verify import TrajectoryVerifier
from seqspa.robot import HOME_Q

FOLDED_Q = np.array([0.0, -math.pi / 2, 2.9, 0.0, 0.0, 0.0])
"""Upper arm up, elbow folded back: the wrist and the gripper inside the upper arm and shoulder."""


@pytest.fixture(scope="module")
def verifier(robot) -> TrajectoryVerifier:
    return TrajectoryVerifier(robot)


def _pair_distances(verifier: TrajectoryVerifier, q) -> dict[tuple[str, str], float]:
    checker = verifier.checker
    checker.update(q)
    return {
        names: checker.pair_distance(i, j)
        for names, (i, j) in zip(verifier.self_pairs.bodies, verifier.self_pairs.pairs, strict=True)
    }


def _pybullet_distances(robot, q, pairs: list[tuple[str, str]]) -> dict[tuple[str, str], float]:
    """pybullet's closest distance (m, negative = penetration) of each link pair at q (its convex
    hulls of the same meshes)."""
    from seqspa.sim.pybullet_utils import connect_direct, import_pybullet, pose_robot, silenced_output

    p = import_pybullet()
    client = connect_direct()
    try:
        with silenced_output():
            body = p.loadURDF(str(robot.urdf_path), useFixedBase=True, physicsClientId=client)
        joints = pose_robot(body, client, robot, q)
        links = {p.getJointInfo(body, j, physicsClientId=client)[12].decode(): j for j in joints.values()}
        out = {}
        for a, b in pairs:
            points = p.getClosestPoints(body, body, 0.2, links[a], links[b], physicsClientId=client)
            out[(a, b)] = min((float(point[8]) for point in points), default=0.2)
        return out
    finally:
        p.disconnect(physicsClientId=client)


def test_a_folded_arm_collides_with_itself_and_pybullet_agrees(robot, verifier):
    exact = _pair_distances(verifier, FOLDED_Q)
    touching = [names for names, d in exact.items() if d <= 0.0]
    assert ("upper_arm_link", "wrist_2_link") in touching and ("upper_arm_link", "gripper_palm") in touching
    hulls = _pybullet_distances(robot, FOLDED_Q, list(exact))
    for names in touching:  # pybullet's hulls hold the meshes: they touch too
        assert hulls[names] < 0.0, names
    clear = [names for names, d in exact.items() if d > 0.02]
    assert clear and all(hulls[names] > 0.0 for names in clear)  # and it sees the clear ones apart


def test_home_is_clear_of_itself_in_both(robot, verifier):
    exact = _pair_distances(verifier, HOME_Q)
    assert min(exact.values()) > 0.01
    assert min(_pybullet_distances(robot, HOME_Q, list(exact)).values()) > 0.005


def test_a_trajectory_through_the_fold_fails_verification_as_self_collision(verifier):
    points = np.linspace(HOME_Q, FOLDED_Q, 8)
    trajectory = Trajectory(points, 0.3, 0.0)
    report = verifier.verify(trajectory, [], np.eye(4), np.zeros(3))
    assert report.min_self_clearance_m <= 0.0 and not report.ok
    still = Trajectory(np.tile(HOME_Q, (6, 1)), 0.2, 0.0)
    assert verifier.verify(still, [], np.eye(4), np.zeros(3)).min_self_clearance_m == SELF_CLEARANCE_CAP_M


def test_the_carried_bound_never_changes_the_minimum(verifier):
    """A sweep that brings the upper arm within a few mm of the base and back (found by a seeded
    search), against the brute-force minimum of every checked pair at every sample."""
    checker, pairs = verifier.checker, verifier.self_pairs
    t = np.linspace(0.0, 1.0, 150)
    start = np.array([-1.87, 1.82, -2.2, -0.6, -0.35, -0.06])
    q = start + np.outer(np.sin(np.pi * t), [0.31, -0.18, -0.32, -0.14, 1.09, -0.03])
    found, queries = min_self_clearance(checker, pairs, q, checker.placements_along(q)[0])
    brute = SELF_CLEARANCE_CAP_M
    for q_k in q:
        checker.update(q_k)
        brute = min(brute, *(checker.pair_distance(i, j) for i, j in pairs.pairs))
    assert 0.0 < brute < SELF_CLEARANCE_CAP_M  # clear, and close enough to matter
    assert found == pytest.approx(brute, abs=1e-12)
    assert queries < len(q) * len(pairs) / 4  # the bound skips most of the queries


def test_random_clear_configurations_pass_and_agree_with_the_pair_minimum(robot, verifier):
    """Seeded random configurations: the check at one sample is the brute-force pair minimum."""
    checker, pairs = verifier.checker, verifier.self_pairs
    rng = np.random.default_rng(3)
    seen_clear = seen_touching = 0
    for q in rng.uniform(-np.pi, np.pi, size=(30, 6)):
        found, _ = min_self_clearance(checker, pairs, q[None], checker.placements_along(q[None])[0])
        brute = min(_pair_distances(verifier, q).values())
        if brute > SELF_CLEARANCE_CAP_M:
            assert found == SELF_CLEARANCE_CAP_M
            seen_clear += 1
        else:
            assert found == pytest.approx(brute, abs=1e-12) or (found <= 0.0 and brute <= 0.0)
            seen_touching += brute <= 0.0
    assert seen_clear > 5 and seen_touching > 0
