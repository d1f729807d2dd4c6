"""Antipodal sampling (METHOD.md section 2.2): contacts, friction cone, frames, collision, bad input."""

from __future__ import annotations

import math

import numpy as np
import pytest
import trimesh
from grasping_helpers import ycb_mesh

from seqspa.generated_objects import generate_object
from seqspa.grasping.gripper import load_gripper
from seqspa.grasping.sampling import SamplingSettings, open_gripper_clearance, sample_antipodal
from seqspa.objects import load_mesh, object_from_mesh

SETTINGS = SamplingSettings(n_surface_points=1500, seed=1)


def _surface_normals(obj, points):
    mesh = obj.mesh()
    _, _, triangles = trimesh.proximity.closest_point(mesh, points)
    return mesh.face_normals[triangles]


def _check_antipodal(obj, candidates, settings):
    cone = math.atan(settings.friction_coefficient)
    p1, p2 = candidates.contacts[:, 0], candidates.contacts[:, 1]
    a = candidates.axis
    # Both contacts lie on the surface; the axis is -n1 at contact 1 and within the cone at contact 2.
    mesh = obj.mesh()
    for p in (p1, p2):
        assert np.abs(trimesh.proximity.signed_distance(mesh, p)).max() < 1e-6
    n1, n2 = _surface_normals(obj, p1), _surface_normals(obj, p2)
    assert np.all(np.sum(-n1 * a, axis=1) > 1.0 - 1e-6)
    assert np.all(np.arccos(np.clip(np.sum(a * n2, axis=1), -1, 1)) <= cone + 1e-6)
    np.testing.assert_allclose(candidates.l, np.linalg.norm(p2 - p1, axis=1), atol=1e-9)
    assert np.all((candidates.l >= settings.min_opening_m) & (candidates.l <= settings.max_opening_m))
    np.testing.assert_allclose(candidates.g, 0.5 * (p1 + p2), atol=1e-12)
    # Frames: right-handed, y_G = a, centre at g, u within [-pi/3, pi/3].
    R = candidates.T_OG[:, :3, :3]
    np.testing.assert_allclose(np.einsum("nji,njk->nik", R, R), np.tile(np.eye(3), (len(R), 1, 1)), atol=1e-9)
    np.testing.assert_allclose(np.linalg.det(R), 1.0, atol=1e-9)
    np.testing.assert_allclose(R[:, :, 1], a, atol=1e-12)
    np.testing.assert_allclose(candidates.T_OG[:, :3, 3], candidates.g)
    assert np.all(np.abs(candidates.u) <= math.pi / 3 + 1e-12)


@pytest.mark.parametrize("name", ["sugar_box", "tomato_soup_can", "mustard_bottle"])
def test_sampled_grasps_are_antipodal_within_the_friction_cone(name):
    obj = generate_object(name)
    candidates = sample_antipodal(obj, SETTINGS)
    assert len(candidates) > 100
    _check_antipodal(obj, candidates, SETTINGS)
    assert np.all(open_gripper_clearance(obj, candidates.T_OG, load_gripper(), SETTINGS.plane_clearance_m)[1])


def test_the_top_down_reference_means_no_grasp_approaches_from_below():
    candidates = sample_antipodal(generate_object("tomato_soup_can"), SETTINGS)
    approach_z = candidates.T_OG[:, 2, 2]
    assert approach_z.max() <= math.sin(math.radians(30.0)) + 1e-9  # |u| <= 60 deg from top-down
    assert np.any(approach_z < -0.99)  # top-down grasps exist


def test_sampling_is_deterministic_for_a_seed():
    obj = generate_object("potted_meat_can")
    a, b = sample_antipodal(obj, SETTINGS), sample_antipodal(obj, SETTINGS)
    np.testing.assert_array_equal(a.T_OG, b.T_OG)


def test_a_tighter_friction_cone_keeps_fewer_grasps_on_a_tapered_shape():
    obj = generate_object("mustard_bottle")
    wide = sample_antipodal(obj, SETTINGS)
    narrow_settings = SamplingSettings(n_surface_points=1500, seed=1, friction_coefficient=0.05)
    narrow = sample_antipodal(obj, narrow_settings)
    assert narrow.counts["antipodal"] < wide.counts["antipodal"]
    _check_antipodal(obj, narrow, narrow_settings)


def test_real_scanned_mesh_with_holes_samples(tmp_path):
    obj = load_mesh(ycb_mesh("mustard_bottle"))
    holed = object_from_mesh(obj.vertices, obj.faces[::2].copy(), "holed_mustard", obj.mass_kg)
    assert not holed.watertight and holed.inertia_source == "convex_hull"
    candidates = sample_antipodal(holed, SETTINGS)
    assert candidates.counts["ray_hits"] < candidates.counts["surface_points"]  # misses are dropped
    assert len(candidates) > 50
    full = sample_antipodal(obj, SETTINGS)
    _check_antipodal(obj, full, SETTINGS)


def test_an_object_too_large_for_the_gripper_is_a_clear_error():
    big = trimesh.creation.box(extents=(0.2, 0.2, 0.2))
    with pytest.raises(ValueError, match="cannot be grasped"):
        sample_antipodal(object_from_mesh(big.vertices, big.faces, "big_box", 2.0), SETTINGS)
