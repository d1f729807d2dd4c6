"""The self-collision pair set: adjacent and attached links left out, the hazards kept, and the
"never touching" certificates and Lipschitz constants checked on seeded random configurations."""

from __future__ import annotations

import numpy as np
import pytest

from seqspa.collision_check import ExactCollisionChecker
from seqspa.robot import HOME_Q
from seqspa.self_collision import SelfCollisionPairs, _cache_file, _read, self_collision_pairs


@pytest.fixture(scope="module")
def checker(robot) -> ExactCollisionChecker:
    return ExactCollisionChecker(robot)


@pytest.fixture(scope="module")
def pairs(checker) -> SelfCollisionPairs:
    return self_collision_pairs(checker)


def _joint_path(checker: ExactCollisionChecker, i: int, j: int) -> set[int]:
    model, objects = checker.model, checker.geometry.geometryObjects

    def ancestors(joint: int) -> set[int]:
        out = set()
        while joint:
            out.add(joint)
            joint = model.parents[joint]
        return out

    return ancestors(objects[i].parentJoint) ^ ancestors(objects[j].parentJoint)


def test_every_pair_is_checked_or_excluded_and_no_checked_pair_is_adjacent(checker, pairs):
    n = len(checker.bodies)
    assert len(pairs) + len(pairs.excluded) == n * (n - 1) // 2
    for i, j in pairs.pairs:
        assert len(_joint_path(checker, i, j)) >= 2, (checker.bodies[i], checker.bodies[j])
    # links on either side of one joint (also across tool0, which has no geometry), and the gripper
    assert pairs.excluded[("base_link", "shoulder_link")] == "adjacent"
    assert pairs.excluded[("forearm_link", "wrist_1_link")] == "adjacent"
    assert pairs.excluded[("wrist_2_link", "gripper_palm")] == "adjacent"
    assert pairs.excluded[("wrist_3_link", "gripper_palm")] == "attached"
    assert pairs.excluded[("gripper_palm", "gripper_left_finger")] == "attached"
    assert pairs.excluded[("gripper_left_finger", "gripper_right_finger")] == "attached"


def test_the_real_hazards_are_checked(pairs):
    for hazard in [
        ("base_link", "forearm_link"),
        ("base_link", "gripper_palm"),
        ("shoulder_link", "gripper_palm"),
        ("upper_arm_link", "gripper_palm"),
        ("upper_arm_link", "gripper_left_finger"),
        ("shoulder_link", "wrist_2_link"),
        ("forearm_link", "wrist_2_link"),
    ]:
        assert hazard in pairs.bodies, hazard


def test_never_touching_pairs_keep_their_certified_distance(checker, pairs):
    """The certificate's bound holds on 500 seeded random configurations over the joint limits."""
    certified = {
        names: float(why.split(">= ")[1].split(" m")[0])
        for names, why in pairs.excluded.items()
        if why.startswith("never_touching")
    }
    assert certified  # the wrist 1 / gripper pairs at least
    index = {name: g for g, name in enumerate(checker.bodies)}
    model = checker.model
    rng = np.random.default_rng(11)
    for q in rng.uniform(model.lowerPositionLimit, model.upperPositionLimit, size=(500, 6)):
        checker.update(q)
        for (a, b), bound in certified.items():
            assert checker.pair_distance(index[a], index[b]) >= bound - 1e-9, (a, b, q)


def test_a_pairs_distance_changes_no_faster_than_its_lipschitz_constants(checker, pairs):
    model = checker.model
    rng = np.random.default_rng(12)
    worst = 0.0
    for q in rng.uniform(-np.pi, np.pi, size=(40, 6)):
        dq = rng.normal(scale=0.05, size=6)
        before, after = [], []
        for q_k, out in ((q, before), (q + dq, after)):
            checker.update(np.clip(q_k, model.lowerPositionLimit, model.upperPositionLimit))
            out.extend(checker.pair_distance(i, j) for i, j in pairs.pairs)
        for p, (d0, d1) in enumerate(zip(before, after, strict=True)):
            if d0 > 0.0 and d1 > 0.0:  # (a touching mesh pair reads 0: no depth)
                allowed = float(np.abs(dq) @ pairs.lipschitz[p])
                assert abs(d1 - d0) <= allowed + 1e-9, pairs.bodies[p]
                worst = max(worst, abs(d1 - d0) / allowed)
    assert worst > 0.05  # the constants are bounds, but not vacuous ones


def test_the_cached_pair_set_reads_back_equal(checker, pairs):
    again = _read(_cache_file(checker), checker.bodies)
    assert again is not None
    assert again.pairs == pairs.pairs and again.bodies == pairs.bodies and again.excluded == pairs.excluded
    assert np.array_equal(again.lipschitz, pairs.lipschitz) and np.array_equal(again.reach_m, pairs.reach_m)


def test_the_planners_model_checks_exactly_the_certified_pairs(robot, pairs):
    planned = {frozenset(pair) for pair in robot._core.self_collision_pairs}
    assert planned == {frozenset(pair) for pair in pairs.bodies}
    assert len(robot._core.self_collision_pairs) == len(planned)  # each once


def test_a_spec_can_name_its_own_pairs_and_refuses_adjacent_ones(robot):
    import dataclasses

    from seqspa import Robot, SeqspaError

    spec = dataclasses.replace(robot.spec, self_collision_pairs=(("wrist_3_link", "base_link"),))
    assert Robot(spec=spec)._core.self_collision_pairs == [("base_link", "wrist_3_link")]
    adjacent = dataclasses.replace(robot.spec, self_collision_pairs=(("forearm_link", "wrist_1_link"),))
    with pytest.raises(SeqspaError, match="adjacent"):
        Robot(spec=adjacent)


def test_the_cpp_bounds_hold_against_the_python_meshes(robot, checker):
    """The C++ model's mesh distances are coal's through Pinocchio's Python (the same meshes), and its
    sphere and hull bounds never exceed them, on seeded random configurations."""
    index = {
        frozenset((checker.bodies[i], checker.bodies[j])): (i, j)
        for i in range(len(checker.bodies))
        for j in range(i + 1, len(checker.bodies))
    }
    names = robot._core.self_collision_pairs
    touching = 0
    for q in np.random.default_rng(5).uniform(-np.pi, np.pi, size=(40, 6)):
        spheres, hulls, meshes = robot._core.self_distances(q)
        checker.update(q)
        python = np.array([checker.pair_distance(*index[frozenset(pair)]) for pair in names])
        np.testing.assert_allclose(meshes, python, rtol=2e-5, atol=1e-9)  # (GJK: relative 1e-5 in C++)
        assert np.all(spheres <= python + 1e-9) and np.all(hulls <= python + 1e-4 * np.abs(python) + 1e-9)
        touching += int(np.sum(python <= 0.0))
    assert touching > 0


def test_self_clear_is_the_goal_checks_conservative_answer(robot, checker):
    """Robot.self_clear: True only where every pair's meshes are at least the margin apart (seeded
    random configurations, against the Python meshes), and it says so for home; bad input is refused."""
    names = robot._core.self_collision_pairs
    index = {
        frozenset((checker.bodies[i], checker.bodies[j])): (i, j)
        for i in range(len(checker.bodies))
        for j in range(i + 1, len(checker.bodies))
    }
    verdicts = []
    for q in np.random.default_rng(8).uniform(-np.pi, np.pi, size=(60, 6)):
        checker.update(q)
        nearest = min(checker.pair_distance(*index[frozenset(pair)]) for pair in names)
        clear = robot.self_clear(q, margin_m=0.003)
        assert not clear or nearest >= 0.003 - 1e-9
        verdicts.append(clear)
    assert any(verdicts) and not all(verdicts)
    assert robot.self_clear(HOME_Q)
    with pytest.raises(Exception, match="enough_m"):
        robot.self_clear(np.zeros(6), margin_m=float("nan"))
    with pytest.raises(Exception, match="q"):
        robot.self_clear(np.zeros(5))
