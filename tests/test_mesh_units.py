"""Mesh size sanity: a file read in the wrong unit is refused, naming the unit that fits; the override."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh
from grasping_helpers import ycb_mesh

from seqspa.cli import main
from seqspa.grasping import load_database
from seqspa.known_objects import DEFAULT_DENSITY_KG_M3
from seqspa.mesh_units import MAX_SIZE_M, MIN_SIZE_M, check_object_size, plausible_units
from seqspa.objects import load_mesh, object_from_mesh


@pytest.fixture(scope="module")
def mustard_mm(tmp_path_factory):
    """The real YCB mustard bottle scan, written as a millimetre STL (as CAD tools export)."""
    real = load_mesh(ycb_mesh("mustard_bottle"))
    path = tmp_path_factory.mktemp("mm") / "mustard_mm.stl"
    trimesh.Trimesh(real.vertices * 1000.0, real.faces).export(path)
    return real, path


def test_a_millimetre_file_read_in_metres_is_refused_naming_millimetres(mustard_mm):
    real, path = mustard_mm
    size_m = float(real.extents.max())
    with pytest.raises(ValueError) as caught:
        load_mesh(path, mass_kg=0.6)
    text = str(caught.value)
    assert f"object 'mustard_mm' is {size_m * 1000:.3g} m across (over 1 m, read in metres)" in text
    assert "is the file in millimetres? pass units='mm' (--units mm)" in text
    assert f"makes it {size_m:.3g} m across" in text and "check_size=False" in text
    right = load_mesh(path, units="mm", mass_kg=0.6)
    np.testing.assert_allclose(right.extents, real.extents, atol=1e-6)
    forced = load_mesh(path, mass_kg=0.6, check_size=False)  # the override loads it as it is
    assert forced.extents.max() == pytest.approx(1000.0 * size_m, rel=1e-6)


def test_a_metre_file_read_in_millimetres_is_refused_naming_metres():
    with pytest.raises(ValueError, match=r"under 1 cm, read in millimetres\): is the file in metres\?"):
        load_mesh(ycb_mesh("tomato_soup_can"), units="mm")


def test_a_centimetre_file_lists_every_unit_that_would_fit(tmp_path):
    box = trimesh.creation.box(extents=(4.0, 6.0, 10.0))  # a 10 cm box written in centimetres
    box.export(tmp_path / "box_cm.obj")
    with pytest.raises(ValueError) as caught:
        load_mesh(tmp_path / "box_cm.obj", mass_kg=0.1)
    text = str(caught.value)
    assert "is the file in another unit?" in text
    assert "centimetres 0.1 m (units='cm')" in text and "millimetres 0.01 m (units='mm')" in text
    assert "inches 0.254 m (units='in')" in text
    np.testing.assert_allclose(load_mesh(tmp_path / "box_cm.obj", units="cm").extents, (0.04, 0.06, 0.10))


def test_the_bounds_are_inclusive_and_a_hopeless_size_says_so():
    for size in (MIN_SIZE_M, 0.3, MAX_SIZE_M):
        check_object_size("ok", size)
    with pytest.raises(ValueError, match="over 1 m"):
        check_object_size("big", 1.01)
    with pytest.raises(ValueError, match=r"9.9 mm across \(under 1 cm"):
        check_object_size("small", 0.0099)
    with pytest.raises(ValueError, match="no length unit makes it a graspable size"):
        check_object_size("planet", 1.0e5)
    assert plausible_units(187.0, "m") == ["mm"]
    assert plausible_units(0.19, "mm") == ["m"]


def test_raw_meshes_are_checked_too():
    box = trimesh.creation.box(extents=(187.0, 60.0, 50.0))
    with pytest.raises(ValueError, match="is the file in millimetres"):
        object_from_mesh(box.vertices, box.faces, "part", 0.2)
    assert object_from_mesh(box.vertices, box.faces, "part", 0.2, check_size=False).extents[0] == 187.0


def test_cli_refuses_the_wrong_unit_and_builds_with_the_right_one(mustard_mm, tmp_path, capsys):
    _, path = mustard_mm
    common = [
        "--workers",
        "1",
        "--candidates",
        "14",
        "--trials",
        "2",
        "--keep",
        "10",
        "--surface-points",
        "400",
    ]
    assert main(["grasps", "build", str(path), *common, "--out", str(tmp_path)]) == 2
    assert "pass units='mm' (--units mm)" in capsys.readouterr().err
    assert main(["grasps", "build", str(path), *common, "--any-size", "--out", str(tmp_path)]) == 2
    assert "cannot be grasped" in capsys.readouterr().err  # loaded as it is: 191 m wide
    assert not list(tmp_path.iterdir())
    assert main(["grasps", "build", str(path), *common, "--units", "mm", "--out", str(tmp_path)]) == 0
    assert "kg (estimated: 500 kg/m^3 x volume; pass --mass to set it)" in capsys.readouterr().out
    db = load_database(tmp_path / "mustard_mm.grasps.npz")
    obj = load_mesh(path, units="mm")
    assert db.metadata["object"]["mass_source"] == "density" and len(db) >= 10
    assert db.metadata["object"]["mass_kg"] == pytest.approx(DEFAULT_DENSITY_KG_M3 * obj.mesh().volume)
