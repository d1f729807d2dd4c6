"""Concave objects get convex parts (CoACD, cached by mesh digest) that physics and the gripper checks use.

Real CoACD runs on a small revolved cup (a low resolution keeps it to seconds); the shipped mug and
bowl load their parts from ``assets/decompositions`` without running CoACD; pybullet, given the parts,
has an inside: a ball dropped into the mug stays in it.
"""

from __future__ import annotations

import numpy as np
import pytest
from grasping_helpers import cup_profile, revolved

from seqspa.decomposition import (
    DecompositionSettings,
    cached_parts_path,
    convex_parts,
    read_parts,
    wants_parts,
    write_parts,
)
from seqspa.generated_objects import generate_object
from seqspa.grasping.object_collider import ObjectCollider
from seqspa.grasping.sampling import SamplingSettings, sample_antipodal
from seqspa.object_registry import object_entry, object_urdf
from seqspa.objects import CONCAVE_NAMES, OBJECT_NAMES, load_object, object_from_mesh
from seqspa.robot_description import assets_dir

FAST = DecompositionSettings(resolution=500, threshold=0.08, max_convex_hull=12)


def test_settings_refuse_bad_values_by_name():
    with pytest.raises(ValueError, match="mode"):
        DecompositionSettings(mode="sometimes")
    with pytest.raises(ValueError, match="threshold"):
        DecompositionSettings(threshold=0.0)
    with pytest.raises(ValueError, match="convex_fill"):
        DecompositionSettings(convex_fill=1.5)


def test_auto_mode_decomposes_only_what_fills_less_than_three_quarters_of_its_hull():
    auto = DecompositionSettings()
    assert wants_parts(0.3, auto) and not wants_parts(0.9, auto) and not wants_parts(None, auto)
    assert wants_parts(0.99, DecompositionSettings(mode="always"))
    assert not wants_parts(0.1, DecompositionSettings(mode="never"))
    assert FAST.key != DecompositionSettings().key  # CoACD parameters name the cache file
    assert DecompositionSettings(mode="always").key == DecompositionSettings().key  # the mode does not


@pytest.mark.parametrize("name", OBJECT_NAMES)
def test_the_five_convex_objects_keep_their_hull(name):
    obj = load_object(name)
    assert obj.collision_parts == () and obj.decomposition is None
    assert obj.fill is not None and obj.fill > 0.95


def test_parts_files_round_trip(tmp_path):
    cube = np.array([[x, y, z] for x in (0, 1) for y in (0, 1) for z in (0, 1)], dtype=float) * 0.01
    parts = [read_parts(write_parts([(cube, np.zeros((0, 3), int))], tmp_path / "a.obj"))[0]] * 2
    path = write_parts(parts, tmp_path / "b.obj", "two cubes")
    again = read_parts(path)
    assert len(again) == 2 and all(len(v) == 8 and len(f) == 12 for v, f in again)
    assert oct(path.stat().st_mode & 0o777) == "0o644"
    (tmp_path / "bad.obj").write_text("v 0 0 0\n")
    with pytest.raises(ValueError, match="convex-parts"):
        read_parts(tmp_path / "bad.obj")


def test_a_concave_cup_is_decomposed_once_then_read_from_the_cache(tmp_path, monkeypatch):
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    cup = revolved(cup_profile(0.04, 0.09, 0.006), sections=24)
    obj = object_from_mesh(cup.vertices, cup.faces, "cup", 0.2, decomposition=FAST)
    assert obj.fill is not None and obj.fill < 0.5
    assert 2 <= len(obj.collision_parts) <= FAST.max_convex_hull and obj.decomposition == FAST
    cached = cached_parts_path(obj.digest, FAST)
    assert cached is not None and cached.is_relative_to(tmp_path)
    again = convex_parts(obj.vertices, obj.faces, obj.digest, FAST)
    assert len(again) == len(obj.collision_parts)
    for (v0, _), (v1, _) in zip(again, obj.collision_parts, strict=True):
        np.testing.assert_allclose(np.sort(v0, axis=0), np.sort(v1, axis=0), atol=1e-6)
    hull_only = object_from_mesh(
        cup.vertices, cup.faces, "cup", 0.2, decomposition=DecompositionSettings(mode="never")
    )
    assert hull_only.collision_parts == ()
    # Every part lies inside the hull (the collider's broad phase relies on it) and the parts leave
    # the cup's inside free: a 2 cm box at the centre touches the hull but no part.
    hull = obj.hull()
    for vertices, _ in obj.collision_parts:
        assert np.all(
            hull.contains(vertices * 0.98) | (np.abs(hull.nearest.signed_distance(vertices)) < 1e-3)
        )
    center = np.array([0.0, 0.0, 0.01])
    assert ObjectCollider(hull_only).box_touches(np.full(3, 0.01), np.eye(3), center)
    assert not ObjectCollider(obj).box_touches(np.full(3, 0.01), np.eye(3), center)


@pytest.mark.parametrize("name", CONCAVE_NAMES)
def test_the_shipped_concave_objects_load_their_shipped_parts(name):
    obj = load_object(name)
    assert obj.watertight and obj.fill is not None and obj.fill < 0.4
    assert len(obj.collision_parts) >= 10 and obj.decomposition == DecompositionSettings()
    cached = cached_parts_path(obj.digest, obj.decomposition)
    assert cached is not None and cached.parent == assets_dir() / "decompositions"
    info = generate_object(name, DecompositionSettings(mode="never"))
    assert np.allclose(info.extents, obj.extents, atol=1e-5) and info.mass_kg == obj.mass_kg


def test_pybullet_gives_the_mug_an_inside():
    import pybullet as p

    from seqspa.sim.pybullet_utils import connect_direct, silenced_output

    obj = load_object("mug")
    client = connect_direct()
    try:
        p.setGravity(0.0, 0.0, -9.81, physicsClientId=client)
        plane = p.createCollisionShape(p.GEOM_PLANE, physicsClientId=client)
        p.createMultiBody(0.0, plane, physicsClientId=client)
        with silenced_output():
            mug = p.loadURDF(
                str(object_urdf(object_entry("mug"))),
                (0.0, 0.0, -obj.bottom_z + 0.001),
                physicsClientId=client,
            )
        shape = p.getCollisionShapeData(mug, -1, physicsClientId=client)[0]
        assert shape[4].decode().endswith("mug.collision.obj")  # one file, a compound of its parts
        ball_shape = p.createCollisionShape(p.GEOM_SPHERE, radius=0.012, physicsClientId=client)
        cup_center = np.array([0.0, 0.0, 0.25])  # above the cup's axis (the handle is at +x)
        ball = p.createMultiBody(0.01, ball_shape, basePosition=cup_center.tolist(), physicsClientId=client)
        for _ in range(600):
            p.stepSimulation(physicsClientId=client)
        position = np.array(p.getBasePositionAndOrientation(ball, physicsClientId=client)[0])
        top = (
            float(p.getBasePositionAndOrientation(mug, physicsClientId=client)[0][2])
            + obj.vertices[:, 2].max()
        )
    finally:
        p.disconnect(physicsClientId=client)
    assert position[2] < top - 0.03  # resting inside, on the cup's bottom, not on a lid of air
    assert np.hypot(position[0], position[1]) < 0.04


def _wall_and_handle(obj, candidates) -> tuple[np.ndarray, np.ndarray]:
    """Which candidates pinch the cup's wall, and which hold the handle (at +x of the cup)."""
    x_cup = obj.vertices[:, 0].min() + 0.040  # the cup's axis in O
    radius = np.hypot(candidates.g[:, 0] - x_cup, candidates.g[:, 1])
    off_handle = np.abs(candidates.g[:, 1]) > 0.015  # the handle's root widens the wall at y = 0
    return (radius > 0.033) & (radius < 0.041) & off_handle, candidates.g[:, 0] - x_cup > 0.045


def test_rim_and_handle_grasps_become_candidates():
    settings = SamplingSettings(n_surface_points=3000, seed=0)
    obj = load_object("mug")
    candidates = sample_antipodal(obj, settings)
    on_wall, on_handle = _wall_and_handle(obj, candidates)
    assert on_wall.sum() > 100 and on_handle.sum() > 10
    assert np.all(candidates.l[on_wall] < 0.012)  # pinching the 6 mm wall, not the 80 mm body
    hull_only = load_object("mug", decompose="never")  # the mug as one convex hull: no rim
    on_wall, _ = _wall_and_handle(hull_only, sample_antipodal(hull_only, settings))
    assert on_wall.sum() == 0
