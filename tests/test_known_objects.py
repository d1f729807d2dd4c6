"""Masses without a given mass: the YCB table by name (exact names only), else the density default."""

from __future__ import annotations

import dataclasses
import shutil

import pytest
import trimesh
from grasping_helpers import small_build, ycb_mesh

from seqspa.grasping import build_database
from seqspa.known_objects import (
    DEFAULT_DENSITY_KG_M3,
    KNOWN_MASSES_KG,
    MASS_SOURCES,
    default_mass,
    known_object_id,
)
from seqspa.objects import YCB_MASSES_KG, load_mesh, load_object, object_from_mesh


def test_names_match_the_ycb_id_or_its_short_name_and_nothing_looser():
    assert known_object_id("025_mug") == known_object_id("mug") == known_object_id("Mug") == "025_mug"
    assert known_object_id("002_master_chef_can") == "002_master_chef_can"
    for name in ("travel_mug", "mug2", "025_mug_copy", "my_mustard_bottle", ""):
        assert known_object_id(name) is None
    assert default_mass("024_bowl", 1.0) == (0.147, "known_objects")
    assert default_mass("salad_bowl", 2.0e-4) == (pytest.approx(0.1), "density")


def test_the_table_holds_the_21_ycb_video_objects_and_the_shipped_five():
    assert len(KNOWN_MASSES_KG) == 21 and all(0.005 < m < 2.0 for m in KNOWN_MASSES_KG.values())
    assert YCB_MASSES_KG == {
        "mustard_bottle": 0.603,
        "bleach_cleanser": 1.131,
        "potted_meat_can": 0.370,
        "sugar_box": 0.514,
        "tomato_soup_can": 0.349,
    }
    assert MASS_SOURCES == ("given", "known_objects", "density")


def test_a_real_ycb_scan_without_a_mass_gets_its_ycb_mass(tmp_path):
    box = load_mesh(ycb_mesh("cracker_box"))  # not one of the five shipped objects
    assert box.mass_kg == 0.411 and box.mass_source == "known_objects"
    layout = tmp_path / "003_cracker_box" / "google_16k"  # the official archive's layout
    layout.mkdir(parents=True)
    shutil.copy(ycb_mesh("cracker_box"), layout / "textured.obj")
    again = load_mesh(layout / "textured.obj")
    assert again.name == "003_cracker_box" and again.mass_kg == 0.411
    given = load_mesh(ycb_mesh("cracker_box"), mass_kg=0.5)
    assert given.mass_kg == 0.5 and given.mass_source == "given"


def test_an_unknown_object_gets_the_density_times_its_solid_volume():
    box = trimesh.creation.box(extents=(0.10, 0.05, 0.04))
    obj = object_from_mesh(box.vertices, box.faces, "brick", None)
    assert obj.mass_source == "density"
    assert obj.mass_kg == pytest.approx(DEFAULT_DENSITY_KG_M3 * 2.0e-4, rel=1e-9)  # 0.1 kg
    opened = object_from_mesh(box.vertices, box.faces[2:], "open_brick", None)  # a hole: the hull counts
    assert opened.inertia_source == "convex_hull" and opened.mass_kg == pytest.approx(obj.mass_kg)


def test_scanned_meshes_get_within_a_factor_three_of_their_ycb_mass_from_the_density():
    for name in ("bleach_cleanser", "cracker_box", "mustard_bottle", "potted_meat_can", "tomato_soup_can"):
        real = load_mesh(ycb_mesh(name))
        guess = object_from_mesh(real.vertices, real.faces, f"unnamed_{name}", None)
        assert guess.mass_source == "density"
        assert 1 / 3 < guess.mass_kg / real.mass_kg < 3, name


def test_shipped_objects_and_builds_record_where_the_mass_came_from():
    shipped = load_object("sugar_box")
    assert shipped.mass_kg == 0.514 and shipped.mass_source == "known_objects"
    assert load_object("sugar_box", mass_kg=0.6).mass_source == "given"
    # (the metadata, not the count: some of the 10 candidates of this small build never lift)
    settings = dataclasses.replace(small_build(seed=1, surface_points=400), min_grasps=0)
    meta = build_database(shipped, settings).metadata["object"]
    assert meta["mass_kg"] == 0.514 and meta["mass_source"] == "known_objects"
