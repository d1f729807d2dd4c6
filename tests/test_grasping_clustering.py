"""K-Means of grasps under the grasp distance (METHOD.md section 3)."""

from __future__ import annotations

import numpy as np
import pytest
from grasping_helpers import synthetic_database, top_down

from seqspa.grasping.clustering import cluster_grasps, grasp_distance
from seqspa.se3 import SYMMETRY_POSE, rotation_about


def test_distance_ignores_the_gripper_symmetry_and_weighs_angles_by_rho():
    T = top_down((0.01, 0.02, 0.03), yaw=0.3)
    assert grasp_distance(T, T @ SYMMETRY_POSE) == pytest.approx(0.0, abs=1e-7)
    turned = T.copy()
    turned[:3, :3] = T[:3, :3] @ rotation_about((0, 0, 1), np.radians(10.0))
    assert grasp_distance(T, turned) == pytest.approx(0.05 * np.radians(10.0), rel=1e-6)
    moved = T.copy()
    moved[:3, 3] += (0.003, 0.004, 0.0)
    assert grasp_distance(T, moved) == pytest.approx(0.005)


def test_clustering_is_deterministic_for_a_seed():
    db = synthetic_database()
    a = cluster_grasps(db.T_OG, k=4, seed=3, success_rate=db.success_rate)
    b = cluster_grasps(db.T_OG, k=4, seed=3, success_rate=db.success_rate)
    np.testing.assert_array_equal(a.labels, b.labels)
    np.testing.assert_array_equal(a.representative, b.representative)
    np.testing.assert_allclose(a.center_R, b.center_R)


def test_k_non_empty_clusters_and_each_representative_is_a_member_nearest_its_centre():
    db = synthetic_database(n_per_group=15)
    for k in (3, 4, 10):
        clusters = cluster_grasps(db.T_OG, k=k, seed=0, success_rate=db.success_rate)
        assert clusters.k == k
        assert np.all(clusters.size > 0) and clusters.size.sum() == len(db)
        centres = clusters.center_poses()
        for j, rep in enumerate(clusters.representative):
            assert clusters.labels[rep] == j
            members = np.flatnonzero(clusters.labels == j)
            d = grasp_distance(db.T_OG[members], centres[j])
            assert grasp_distance(db.T_OG[rep], centres[j]) <= d.min() + 1e-12
        assert np.all(np.diff(clusters.representative) > 0)  # numbered by representative rank


def test_separated_groups_are_recovered_and_a_symmetric_pair_shares_a_cluster():
    db = synthetic_database()
    poses = db.T_OG.copy()
    poses[1] = poses[0] @ SYMMETRY_POSE  # the 180-deg twin of grasp 0
    clusters = cluster_grasps(poses, k=4, seed=1)
    groups = np.repeat(np.arange(4), 6)
    for group in range(4):
        assert len(set(clusters.labels[groups == group])) == 1
    assert len(set(clusters.labels)) == 4
    assert clusters.labels[0] == clusters.labels[1]


def test_fewer_grasps_than_k_give_one_cluster_per_grasp_and_bad_input_is_refused():
    db = synthetic_database(n_per_group=1)
    clusters = cluster_grasps(db.T_OG, k=10, seed=0)
    assert clusters.k == 4 and np.all(clusters.size == 1)
    with pytest.raises(ValueError, match="no grasps"):
        cluster_grasps(np.zeros((0, 4, 4)))
    with pytest.raises(ValueError, match="shape"):
        cluster_grasps(np.zeros((3, 3, 3)))
