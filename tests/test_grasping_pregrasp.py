"""Grasp -> pregrasp (METHOD.md section 4)."""

from __future__ import annotations

import numpy as np
import pytest
from grasping_helpers import synthetic_database

from seqspa.grasping.clustering import cluster_grasps
from seqspa.grasping.gripper import load_gripper
from seqspa.grasping.pregrasp import PregraspSettings, make_pregrasps
from seqspa.se3 import translation


def test_prismatic_fingers_have_no_opening_shift():
    gripper = load_gripper()
    assert gripper.opening_shift(0.03) == 0.0
    assert np.all(gripper.opening_shift(np.linspace(0.0, 0.085, 5)) == 0.0)
    assert gripper.max_opening_m == pytest.approx(0.085)


@pytest.mark.parametrize("backoff", [0.05, 0.08])
def test_pregrasp_backed_off_along_the_approach_axis_returns_to_the_grasp(backoff):
    db = synthetic_database()
    clusters = cluster_grasps(db.T_OG, k=4, seed=0, success_rate=db.success_rate)
    pregrasps = make_pregrasps(db, clusters, PregraspSettings(backoff_m=backoff))
    assert [p.index for p in pregrasps] == [0, 1, 2, 3]
    for p in pregrasps:
        np.testing.assert_allclose(p.T_OP @ translation(0.0, 0.0, p.backoff_m), p.T_OG, atol=1e-12)
        np.testing.assert_allclose(p.T_OP[:3, :3], p.T_OG[:3, :3])
        assert p.backoff_m == pytest.approx(backoff)
        assert np.linalg.norm(p.T_OP[:3, 3] - p.T_OG[:3, 3]) == pytest.approx(backoff)
        assert p.gripper_opening_m == pytest.approx(0.085)
        assert p.success_rate == db.success_rate[p.grasp_index]
        np.testing.assert_array_equal(p.T_OG, db.T_OG[p.grasp_index])


def test_world_placement_follows_the_object_pose():
    db = synthetic_database()
    pregrasp = make_pregrasps(db, cluster_grasps(db.T_OG, k=4, seed=0))[0]
    T_WO = translation(0.4, -0.2, 0.05)
    T_WO[:3, :3] = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
    T_WP = T_WO @ pregrasp.T_OP
    np.testing.assert_allclose(T_WP @ translation(0, 0, pregrasp.backoff_m), T_WO @ pregrasp.T_OG, atol=1e-12)


def test_negative_backoff_is_refused():
    with pytest.raises(ValueError, match="backoff_m"):
        PregraspSettings(backoff_m=-0.01)
