"""Object models: the generated YCB stand-ins, user meshes (units flag), real scanned meshes, bad input."""

from __future__ import annotations

import json

import numpy as np
import pytest
import trimesh
from grasping_helpers import YCB_OBJECTS, ycb_mesh

from seqspa.decomposition import DecompositionSettings
from seqspa.generated_objects import generate_object
from seqspa.known_objects import DEFAULT_DENSITY_KG_M3
from seqspa.objects import (
    OBJECT_NAMES,
    SHIPPED_NAMES,
    YCB_MASSES_KG,
    load_mesh,
    load_object,
    object_from_mesh,
    objects_dir,
    write_object,
)

SIZES = {  # METHOD.md section 2.4, m
    "sugar_box": (0.038, 0.089, 0.175),
    "tomato_soup_can": (0.066, 0.066, 0.101),
    "mustard_bottle": (0.050, 0.085, 0.175),
    "potted_meat_can": (0.050, 0.097, 0.082),
    "bleach_cleanser": (0.065, 0.098, 0.250),
}


@pytest.mark.parametrize("name", OBJECT_NAMES)
def test_generated_objects_have_the_ycb_sizes_and_masses(name):
    obj = generate_object(name)
    np.testing.assert_allclose(obj.extents, SIZES[name], atol=1e-6)
    assert obj.mass_kg == YCB_MASSES_KG[name]
    assert obj.watertight and obj.inertia_source == "mesh"
    np.testing.assert_allclose(obj.vertices.min(axis=0) + obj.vertices.max(axis=0), 0.0, atol=1e-9)
    assert np.all(np.linalg.eigvalsh(obj.inertia) > 0)


def test_box_inertia_is_the_analytic_one():
    obj = generate_object("sugar_box")
    a, b, c = SIZES["sugar_box"]
    m = obj.mass_kg
    np.testing.assert_allclose(
        np.diag(obj.inertia), np.array([b * b + c * c, a * a + c * c, a * a + b * b]) * m / 12, rtol=1e-9
    )
    np.testing.assert_allclose(obj.center_of_mass, 0.0, atol=1e-12)


@pytest.mark.parametrize("name", SHIPPED_NAMES)
def test_the_shipped_assets_are_what_the_generator_writes(name):
    shipped = load_object(name)
    generated = generate_object(name, DecompositionSettings(mode="never"))  # (parts: test_decomposition)
    # The same surface, not the same vertex list: the mug's booleans triangulate differently across
    # manifold3d versions (3.5: 2488 vertices, 4.0: 2282, both within 1 um of each other).
    np.testing.assert_allclose(shipped.mesh().bounds, generated.mesh().bounds, atol=1e-6)
    np.testing.assert_allclose(shipped.inertia, generated.inertia, rtol=1e-4, atol=1e-9)
    assert shipped.mesh().volume == pytest.approx(generated.mesh().volume, rel=1e-5)
    for a, b in ((shipped, generated), (generated, shipped)):
        gap = np.abs(trimesh.proximity.signed_distance(a.mesh(), b.vertices))
        assert gap.max() < 1e-5, f"{name}: the generated surface is {gap.max():.2e} m off the shipped one"
    info = json.loads((objects_dir() / f"{name}.json").read_text())
    assert info["mass_kg"] == (YCB_MASSES_KG[name] if name in OBJECT_NAMES else generated.mass_kg)
    assert (objects_dir() / f"{name}.urdf").is_file()


def test_write_and_load_round_trip_with_the_millimetre_flag(tmp_path):
    obj = generate_object("potted_meat_can")
    write_object(obj, tmp_path)
    again = load_mesh(tmp_path / "potted_meat_can.obj")
    assert again.mass_kg == pytest.approx(0.370)  # a YCB name: the default mass
    np.testing.assert_allclose(again.extents, obj.extents, atol=1e-6)
    mm = trimesh.Trimesh(obj.vertices * 1000.0, obj.faces)
    mm.export(tmp_path / "part.stl")
    part = load_mesh(tmp_path / "part.stl", units="mm", mass_kg=0.2)
    np.testing.assert_allclose(part.extents, obj.extents, atol=1e-6)
    assert part.name == "part" and part.mass_kg == 0.2 and part.mass_source == "given"
    guessed = load_mesh(tmp_path / "part.stl", units="mm")  # no mass: the density default
    assert guessed.mass_source == "density"
    assert guessed.mass_kg == pytest.approx(DEFAULT_DENSITY_KG_M3 * guessed.mesh().volume, rel=1e-9)
    with pytest.raises(ValueError, match="units"):
        load_mesh(tmp_path / "part.stl", units="inch", mass_kg=0.2)


@pytest.mark.parametrize("name", YCB_OBJECTS)
def test_real_ycb_meshes_load_with_a_stated_repair(name):
    raw = trimesh.load(ycb_mesh(name), force="mesh", process=False)
    assert not raw.is_watertight  # as shipped: texture seams duplicate vertices
    obj = load_mesh(ycb_mesh(name))
    assert obj.mass_kg == YCB_MASSES_KG[name]
    assert obj.repair == "merged coincident vertices" and obj.watertight and obj.inertia_source == "mesh"
    assert np.all(np.linalg.eigvalsh(obj.inertia) > 0)


def test_an_open_mesh_uses_its_convex_hull_for_volume_and_inertia():
    box = trimesh.creation.box(extents=(0.04, 0.06, 0.10))
    faces = box.faces[2:]  # drop two triangles: a hole
    obj = object_from_mesh(box.vertices, faces, "open_box", mass_kg=0.3)
    assert not obj.watertight and obj.inertia_source == "convex_hull"
    a, b, c = 0.04, 0.06, 0.10
    np.testing.assert_allclose(
        np.diag(obj.inertia), np.array([b * b + c * c, a * a + c * c, a * a + b * b]) * 0.3 / 12, rtol=1e-9
    )


def test_empty_and_degenerate_meshes_are_refused(tmp_path):
    with pytest.raises(ValueError, match="empty"):
        object_from_mesh(np.zeros((0, 3)), np.zeros((0, 3), int), "nothing", 0.1)
    flat = trimesh.creation.box(extents=(0.05, 0.05, 0.05))
    vertices = flat.vertices.copy()
    vertices[:, 2] = 0.0
    with pytest.raises(ValueError, match="degenerate"):
        object_from_mesh(vertices, flat.faces, "flat", 0.1)
    with pytest.raises(ValueError, match="mass_kg"):
        object_from_mesh(flat.vertices, flat.faces, "massless", 0.0)
    empty = tmp_path / "empty.obj"
    empty.write_text("# no geometry\n")
    with pytest.raises(ValueError, match="empty|could not be read"):
        load_mesh(empty, mass_kg=0.1)
    with pytest.raises(ValueError, match="'no_such_object' is not one of the registered objects"):
        load_object("no_such_object")  # a name: the registry's error (seqspa.object_registry)
    with pytest.raises(FileNotFoundError):
        load_object(tmp_path / "no_such_mesh.obj")


def test_the_planning_box_is_the_tighter_box_for_a_turned_object_and_axis_aligned_otherwise():
    box = trimesh.creation.box(extents=(0.05, 0.09, 0.18))
    turned = box.copy()
    turned.apply_transform(trimesh.transformations.rotation_matrix(np.radians(30.0), (0.0, 0.0, 1.0)))
    obj = object_from_mesh(turned.vertices, turned.faces, "turned_box", 0.4)
    half, axes = obj.planning_box
    assert np.prod(half) < 0.8 * np.prod(0.5 * obj.extents)  # the axis-aligned box is much larger
    np.testing.assert_allclose(np.sort(2.0 * half), [0.05, 0.09, 0.18], atol=1e-6)
    np.testing.assert_allclose(axes.T @ axes, np.eye(3), atol=1e-9)
    # every vertex lies in the planning box (about O's origin)
    local = obj.vertices @ axes
    assert np.all(np.abs(local) <= half + 1e-9)
    for name in OBJECT_NAMES:  # the shipped objects keep their axis-aligned box
        shipped = load_object(name)
        half, axes = shipped.planning_box
        np.testing.assert_array_equal(axes, np.eye(3))
        np.testing.assert_allclose(half, 0.5 * shipped.extents)
