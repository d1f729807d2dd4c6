"""Online collision filter and ranking of pregrasps (METHOD.md section 5)."""

from __future__ import annotations

import numpy as np
import pytest
from grasping_helpers import database_of, top_down

import seqspa
from seqspa.generated_objects import generate_object
from seqspa.grasping.clustering import cluster_grasps
from seqspa.grasping.filtering import FilterSettings, PregraspFilter, predicted_target_pose
from seqspa.grasping.pregrasp import make_pregrasps
from seqspa.robot import OrientedBoxes
from seqspa.se3 import SYMMETRY_POSE, angle_between, pose, symmetric_angle

CAN_CENTER = np.array([0.45, -0.15, 0.0505])  # a soup can standing on the belt (top at z = 0)


def _side(position, direction: float) -> np.ndarray:
    """A horizontal grasp approaching along +-x_O, closing along y_O."""
    z = np.array([direction, 0.0, 0.0])
    y = np.array([0.0, 1.0, 0.0])
    return pose(np.column_stack([np.cross(y, z), y, z]), position)


def _pregrasps(poses, rates=None):
    poses = np.array(poses)
    k = len(poses)
    rates = np.full(k, 0.9) if rates is None else np.asarray(rates, dtype=float)
    db = database_of(poses, rates, opening_m=0.066)
    clusters = cluster_grasps(poses, k=k, seed=0, success_rate=rates)  # k = K: one grasp per cluster
    return make_pregrasps(db, clusters)


@pytest.fixture(scope="module")
def can():
    return generate_object("tomato_soup_can")


@pytest.fixture(scope="module")
def pregrasps():
    # 0, 1: top-down (yaw 0 and 90 deg); 2, 3: from -x and +x at mid height.
    return _pregrasps(
        [
            top_down((0, 0, 0.02)),
            top_down((0, 0, 0.02), np.pi / 2),
            _side((0, 0, 0), 1.0),
            _side((0, 0, 0), -1.0),
        ]
    )


def _target(yaw: float = 0.0) -> np.ndarray:
    c, s = np.cos(yaw), np.sin(yaw)
    return pose([[c, -s, 0], [s, c, 0], [0, 0, 1]], CAN_CENTER)


def _boxes(centers, halves) -> OrientedBoxes:
    centers = np.atleast_2d(np.asarray(centers, dtype=float))
    return OrientedBoxes(
        centers, np.tile(np.eye(3), (len(centers), 1, 1)), np.atleast_2d(halves), ("box",) * len(centers)
    )


def test_a_box_over_the_target_removes_the_top_down_pregrasps_and_keeps_the_others(robot, can, pregrasps):
    grasp_filter = PregraspFilter(pregrasps, obj=can)
    ee = robot.fk(seqspa.HOME_Q)
    free = grasp_filter.filter_and_rank(_target(), None, ee, seqspa.HOME_Q, robot)
    assert sorted(free.indices) == [0, 1, 2, 3], free.rejected
    over = _boxes(CAN_CENTER + (0.0, 0.0, 0.30), (0.05, 0.05, 0.05))
    blocked = grasp_filter.filter_and_rank(_target(), over, ee, seqspa.HOME_Q, robot)
    top_down_ids = {p.index for p in pregrasps if p.T_OP[2, 2] < -0.9}
    assert top_down_ids and set(blocked.rejected) == top_down_ids
    assert all(reason == "obstacle" for reason in blocked.rejected.values())
    assert sorted(blocked.indices) == sorted({0, 1, 2, 3} - top_down_ids)
    # The margin m_c = 1 cm counts: a box 5 mm off the gripper still collides, one 3 cm off does not.
    side = next(r for r in free.ranked if r.index not in top_down_ids)
    outer_face = 0.0425 + 0.018  # the open finger's outer face, along y_G from the TCP
    for gap, hit in ((0.005, True), (0.03, False)):
        near = _boxes(side.T_WG[:3, 3] + side.T_WG[:3, 1] * (outer_face + gap + 0.02), (0.02, 0.02, 0.02))
        result = grasp_filter.filter_and_rank(_target(), near, ee, seqspa.HOME_Q, robot)
        assert (side.index in result.rejected) == hit


def test_obstacles_far_away_change_nothing_and_the_ranking_is_stable(robot, can, pregrasps):
    grasp_filter = PregraspFilter(pregrasps, obj=can)
    ee = robot.fk(seqspa.HOME_Q)
    far = _boxes([[-0.5, 0.5, 0.3], [0.0, -0.6, 0.2], [0.8, 0.8, 0.1]], [[0.05, 0.05, 0.3]] * 3)
    a = grasp_filter.filter_and_rank(_target(0.4), None, ee, seqspa.HOME_Q, robot)
    b = grasp_filter.filter_and_rank(_target(0.4), far, ee, seqspa.HOME_Q, robot)
    assert a.indices == b.indices and len(a) == 4
    assert [r.f for r in a.ranked] == sorted(r.f for r in a.ranked)
    # Identical pregrasps tie on f: the index breaks the tie, every time.
    twins = _pregrasps([top_down((0, 0, 0.02))] * 3)
    twin_filter = PregraspFilter(twins, obj=can)
    for _ in range(3):
        assert twin_filter.filter_and_rank(_target(), far, ee, seqspa.HOME_Q, robot).indices == [0, 1, 2]


def test_f_matches_the_formula_and_the_nearer_symmetry_variant_is_used(robot, can, pregrasps):
    settings = FilterSettings()
    grasp_filter = PregraspFilter(pregrasps, obj=can, settings=settings)
    ee = robot.fk(seqspa.HOME_Q)
    result = grasp_filter.filter_and_rank(_target(0.7), None, ee, seqspa.HOME_Q, robot)
    for r in result.ranked:
        raw = _target(0.7) @ r.pregrasp.T_OP
        np.testing.assert_allclose(r.T_WP, raw @ SYMMETRY_POSE if r.flipped else raw, atol=1e-12)
        assert (
            angle_between(r.T_WP[:3, :3], ee[:3, :3])
            <= angle_between((r.T_WP @ SYMMETRY_POSE)[:3, :3], ee[:3, :3]) + 1e-12
        )
        expected = (
            np.linalg.norm(r.T_WP[:3, 3] - ee[:3, 3])
            + settings.rho_f * symmetric_angle(r.T_WP[:3, :3], ee[:3, :3])
            + settings.w_success * (1.0 - r.pregrasp.success_rate)
            + settings.w_approach * 0.5 * (1.0 + r.T_WP[2, 2])
        )
        assert r.f == pytest.approx(expected, abs=1e-12)
        assert r.q is not None
        np.testing.assert_allclose(robot.fk(r.q), r.T_WP, atol=1e-6)
    # The gripper points down at home: top-down pregrasps rank first.
    assert result.ranked[0].T_WP[2, 2] < -0.9


def test_belt_and_target_collisions_and_unreachable_targets(robot, can):
    below = _pregrasps([top_down((0, 0, 0.02)), _side((0, 0, -0.045), 1.0), _side((0, 0, 0.0), 1.0)])
    grasp_filter = PregraspFilter(below, obj=can)
    result = grasp_filter.filter_and_rank(_target(), None, robot.fk(seqspa.HOME_Q), seqspa.HOME_Q, robot)
    assert result.rejected == {1: "belt"}
    # A grasp whose gripper sits inside the can is dropped once, at construction.
    inside = PregraspFilter(_pregrasps([top_down((0, 0, -0.02)), top_down((0, 0, -0.04))]), obj=can)
    assert inside.filter_and_rank(_target()).rejected == {0: "target", 1: "target"}
    # Out of reach: dropped by default, penalised by w_ik when asked.
    far = pose(np.eye(3), (2.5, 0.0, 0.05))
    dropped = grasp_filter.filter_and_rank(far, None, robot.fk(seqspa.HOME_Q), seqspa.HOME_Q, robot)
    assert len(dropped) == 0 and set(dropped.rejected.values()) == {"belt", "ik"}
    soft = PregraspFilter(below, obj=can, settings=FilterSettings(drop_unreachable=False))
    penalised = soft.filter_and_rank(far, None, robot.fk(seqspa.HOME_Q), seqspa.HOME_Q, robot)
    assert len(penalised) == 2 and all(r.q is None and r.f > 0.5 for r in penalised.ranked)


def test_predicted_target_pose_holds_the_orientation():
    motion = seqspa.Motion.static((0.4, 0.1, 0.05), t=0.0)
    R = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
    T = predicted_target_pose(motion, 1.0, R)
    np.testing.assert_allclose(T[:3, 3], (0.4, 0.1, 0.05))
    np.testing.assert_allclose(T[:3, :3], R)


def test_the_pregrasp_box_test_agrees_with_coal_and_the_belt_formula_on_random_boxes():
    """seqspa._core.PregraspBoxes (the filter's per-call test, C++): one box per pregrasp on a turned
    target, against coal's exact box-box collision and against the lowest-corner belt formula."""
    import coal

    from seqspa import _core
    from seqspa.se3 import rotvec_to_matrix

    rng = np.random.default_rng(7)
    n = 400
    ca, cb = rng.uniform(-0.06, 0.06, (n, 3)), rng.uniform(-0.06, 0.06, (n, 3))
    ha, hb = rng.uniform(0.005, 0.06, (n, 3)), rng.uniform(0.005, 0.06, (n, 3))
    Ra = np.array([rotvec_to_matrix(v) for v in rng.normal(0.0, 2.0, (n, 3))])
    Rb = np.array([rotvec_to_matrix(v) for v in rng.normal(0.0, 2.0, (n, 3))])
    T = pose(rotvec_to_matrix([0.3, -0.2, 1.1]), [0.4, -0.1, 0.2])
    Rb[:50] = T[:3, :3] @ Ra[:50]  # parallel edges in the world: the degenerate edge-edge axes
    boxes = _core.PregraspBoxes(ca, Ra, ha, list(range(n)), n)
    request, result = coal.CollisionRequest(), coal.CollisionResult()
    overlaps, lowest = [], []
    for i in range(n):
        center, rotation = T[:3, :3] @ ca[i] + T[:3, 3], T[:3, :3] @ Ra[i]
        world_b = T[:3, 3] + cb[i]
        result.clear()
        a_box, b_box = coal.Box(*(2 * ha[i])), coal.Box(*(2 * hb[i]))
        pair = (a_box, coal.Transform3s(rotation, center), b_box, coal.Transform3s(Rb[i], world_b))
        overlaps.append(coal.collide(*pair, request, result))
        lowest.append(center[2] - np.abs(rotation[2]) @ ha[i])
    overlaps, lowest = np.array(overlaps), np.array(lowest)
    alive = [True] * n
    # one obstacle at a time (box b_i): is box a_i blocked by it
    ours = [
        boxes.blocked(T, (T[:3, 3] + cb[i])[None], Rb[i][None], hb[i][None], np.nan, alive)[i]
        for i in range(n)
    ]
    assert set(ours) <= {0, 2}
    assert 0.2 < overlaps.mean() < 0.8  # both outcomes are well represented
    # coal's GJK and the SAT may disagree on pairs that merely touch; there are none at this seed.
    np.testing.assert_array_equal(np.array(ours) == 2, overlaps)
    none = (np.zeros((0, 3)), np.zeros((0, 3, 3)), np.zeros((0, 3)))
    belt_top = float(np.median(lowest))
    np.testing.assert_array_equal(boxes.blocked(T, *none, belt_top, alive) == 1, lowest < belt_top)
    # pregrasps not alive are not tested
    assert not boxes.blocked(T, *none, 10.0, [False] * n).any()
    with pytest.raises(ValueError, match="owners"):
        _core.PregraspBoxes(ca[:2], Ra[:2], ha[:2], [1, 0], 2)


def test_the_support_plane_of_a_raised_or_sloped_belt_rejects_what_the_belt_rejects_at_z_0(can, pregrasps):
    """The filter's belt test in the support's frame: a target sunk into a raised belt loses the same
    pregrasps as on the default belt (settings.belt_height_m), and a whole scene turned and tilted onto a
    sloped belt (target, support and a box together) keeps the same verdicts."""
    from seqspa.sim.belt_pose import BeltPose

    grasp_filter = PregraspFilter(pregrasps, obj=can)
    sunk = _target()
    sunk[2, 3] -= 0.03  # low enough for the side pregrasps to reach below the belt
    box = _boxes(CAN_CENTER + (0.0, 0.0, 0.30), (0.05, 0.05, 0.05))
    plain = grasp_filter.filter_and_rank(sunk, box)
    assert "belt" in plain.rejected.values() and "obstacle" in plain.rejected.values()
    raised = PregraspFilter(pregrasps, obj=can, settings=FilterSettings(belt_height_m=0.2))
    lifted = sunk.copy()
    lifted[2, 3] += 0.2
    lifted_box = _boxes(CAN_CENTER + (0.0, 0.0, 0.50), (0.05, 0.05, 0.05))
    assert raised.filter_and_rank(lifted, lifted_box).rejected == plain.rejected
    for belt in (BeltPose(height_m=0.2, center_xy=(0.0, 0.5)), BeltPose(0.7, 0.1, 0.15, (0.2, 0.4))):
        B = belt.frame()
        turned_box = OrientedBoxes(
            (B[:3, :3] @ box.centers[0] + B[:3, 3])[None],
            (B[:3, :3] @ box.rotations[0])[None],
            box.half_extents,
            box.bodies,
        )
        result = grasp_filter.filter_and_rank(B @ sunk, turned_box, support=B)
        assert result.rejected == plain.rejected
        assert (
            grasp_filter.filter_and_rank(B @ sunk, turned_box).rejected != plain.rejected
            or belt.height_m == 0
        )
    with pytest.raises(ValueError, match="support"):
        grasp_filter.filter_and_rank(sunk, support=np.eye(3))
