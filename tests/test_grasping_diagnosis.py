"""Builds that keep fewer than k grasps fail where the problem is: the step, the counts, what to try.

Real builds (seeded, a few candidates, one process): a cup and a bowl (concave, revolved solids)
collided as their convex hull (decomposition off) lose every grasp to the open-gripper collision
check and fail before any physics; a flat box and a crate
lose them to the support plane and to the stroke; a 50 kg can passes sampling and fails the lift
test. Stored databases with fewer than k grasps are refused for episodes and summarised by
``seqspa grasps show`` without a traceback.
"""

from __future__ import annotations

import numpy as np
import pytest
import trimesh
from grasping_helpers import bowl_profile, cup_profile, database_of, revolved, small_build, top_down

from seqspa.cli import main
from seqspa.decomposition import DecompositionSettings
from seqspa.generated_objects import generate_object
from seqspa.grasping import (
    DEFAULT_CLUSTERS,
    BuildSettings,
    DatabaseError,
    GraspBuildError,
    build_database,
    checkpoint_path,
    load_database,
    load_pregrasps,
    save_database,
)
from seqspa.grasping.diagnosis import FUNNEL, explain, format_counts, lost_step, shortfall
from seqspa.grasping.gripper import load_gripper
from seqspa.grasping.sampling import sample_antipodal
from seqspa.objects import object_from_mesh, write_object

SMALL = small_build(seed=2, surface_points=800)
HULL_ONLY = DecompositionSettings(mode="never")


def _object(mesh: trimesh.Trimesh, name: str, mass_kg: float | None = 0.2):
    return object_from_mesh(mesh.vertices, mesh.faces, name, mass_kg)


def _no_physics(done: int, total: int) -> None:
    raise AssertionError("the build reached the physics")


@pytest.mark.parametrize(
    ("name", "mesh"),
    [
        ("cup", revolved(cup_profile(0.04, 0.09, 0.006))),
        ("bowl", revolved(bowl_profile(0.08, 0.055, 0.006))),
    ],
)
def test_concave_objects_collided_as_their_hull_fail_at_the_collision_check_before_any_physics(name, mesh):
    obj = object_from_mesh(mesh.vertices, mesh.faces, name, 0.2, decomposition=HULL_ONLY)
    assert obj.watertight and obj.inertia_source == "mesh"  # a clean, closed, concave solid
    with pytest.raises(GraspBuildError) as caught:
        build_database(obj, SMALL, progress=_no_physics)
    error = caught.value
    assert error.step == "collision_free" and error.object_name == name and error.required == 10
    assert error.counts["clear_of_support"] > 100  # plenty of grasps fit the stroke and clear the belt...
    assert error.counts["collision_free"] == 0  # ...and the open gripper hits the hull at every one
    text = str(error)
    assert f"object {name!r}: none of the {error.counts['orientations']} antipodal grasps" in text
    assert "Lost at step 'collision_free'" in text and "0 keep the open gripper off the object" in text
    assert "--surface-points" in text and "--decompose always" in text
    assert obj.fill is not None and obj.fill < 0.5
    assert f"the object fills {100 * obj.fill:.0f} % of its convex hull" in text


def test_a_flat_wide_box_loses_its_grasps_to_the_support_plane():
    box = trimesh.creation.box(extents=(0.15, 0.15, 0.02))
    with pytest.raises(GraspBuildError) as caught:
        build_database(_object(box, "tray"), SMALL, progress=_no_physics)
    error = caught.value
    assert error.step == "clear_of_support" and error.counts["clear_of_support"] == 0
    assert error.counts["antipodal"] > 0
    assert "none of the" in str(error) and "leaves the open gripper collision-free" in str(error)
    assert "too flat" in str(error)


def test_an_object_wider_than_the_stroke_everywhere_names_the_stroke_and_the_units():
    crate = trimesh.creation.box(extents=(0.2, 0.2, 0.2))
    with pytest.raises(GraspBuildError) as caught:
        sample_antipodal(_object(crate, "crate", 2.0), SMALL.sampling)
    error = caught.value
    assert error.step == "opening_fits" and error.counts["opening_fits"] == 0
    assert error.counts["ray_hits"] > 700
    assert "cannot be grasped" in str(error) and "--units" in str(error)


def test_a_can_too_heavy_to_lift_fails_at_the_lift_test_with_the_counts():
    can = generate_object("tomato_soup_can")
    heavy = object_from_mesh(can.vertices, can.faces, "lead_can", 50.0)  # 490 N; the pads hold ~150 N
    with pytest.raises(GraspBuildError) as caught:
        build_database(heavy, SMALL)
    error = caught.value
    assert error.step == "lifted"
    assert error.counts["collision_free"] > 100 and error.counts["evaluated"] == 10
    assert error.counts["lifted"] == 0 and error.counts["kept"] == 0
    text = str(error)
    assert "keeps 0 grasps" in text and "0 lifted in enough trials" in text
    assert "best 0.00" in text and "10 of 10 candidates never lifted" in text and "--mass" in text
    assert "convex hull" not in text  # the can is convex: no concave-object hint


def test_the_same_can_at_its_real_mass_builds():
    db = build_database(generate_object("tomato_soup_can"), SMALL)
    assert len(db) >= DEFAULT_CLUSTERS
    counts = db.metadata["counts"]
    assert counts["lifted"] >= counts["kept"] == len(db)
    assert counts["orientations"] >= counts["clear_of_support"] >= counts["collision_free"]
    assert lost_step(counts, DEFAULT_CLUSTERS) is None


def test_the_error_is_a_value_error_that_survives_pickling():
    import pickle

    error = explain("mug", {"surface_points": 100, "ray_hits": 0}, 10)
    assert isinstance(error, ValueError) and error.step == "ray_hits"
    again = pickle.loads(pickle.dumps(error))
    assert (str(again), again.step, again.counts, again.required) == (
        str(error),
        "ray_hits",
        error.counts,
        10,
    )


def test_settings_that_cannot_keep_k_grasps_are_refused():
    with pytest.raises(ValueError, match=r"keep \(5\) is below min_grasps \(10\)"):
        BuildSettings(keep=5)
    with pytest.raises(ValueError, match=r"n_evaluate \(3\) is below min_grasps \(10\)"):
        BuildSettings(n_evaluate=3)
    assert BuildSettings(n_evaluate=3, keep=3, min_grasps=3).min_grasps == 3
    assert BuildSettings(n_evaluate=0).n_evaluate == 0  # 0 = evaluate all


def test_the_lost_step_is_the_first_below_k_counting_pairs_as_grasps():
    counts = {"surface_points": 1000, "ray_hits": 990, "opening_fits": 40, "antipodal": 2, "orientations": 14}
    assert lost_step(counts, 10) is None  # 2 pairs x 7 rotations = 14 grasps
    assert lost_step(counts, 15) == "antipodal"
    assert lost_step({**counts, "clear_of_support": 14, "collision_free": 3}, 10) == "collision_free"
    assert lost_step({"ray_hits": 0}, 1) == "ray_hits"
    line = format_counts({**counts, "lifted": 0})
    assert line.startswith("1000 surface points sampled -> 990 found the other side")
    assert line.endswith("14 grasps (pairs x rotations) -> 0 lifted in enough trials")
    assert [step.key for step in FUNNEL][-2:] == ["lifted", "kept"]


def _gripper_metadata(**counts):
    gripper = load_gripper()
    return {
        "object": {"name": "mug", "mass_kg": 0.118, "mass_source": "known_objects"},
        "gripper": {"name": gripper.name, "digest": gripper.digest},
        "seeds": {"build": 0},
        "counts": counts,
    }


def _empty_database():
    db = database_of(np.zeros((0, 4, 4)), np.zeros(0), opening_m=0.05)
    old_counts = {  # what an older build wrote for the mug (no "lifted" count yet)
        "surface_points": 10000,
        "ray_hits": 9801,
        "opening_fits": 3202,
        "antipodal": 1024,
        "orientations": 7168,
        "collision_free": 29,
        "evaluated": 29,
        "dropped_low_success": 29,
        "kept": 0,
    }
    return type(db)(**{**db.__dict__, "metadata": _gripper_metadata(**old_counts)})


def test_an_empty_database_is_refused_for_an_episode_naming_its_lost_step(tmp_path):
    path = save_database(_empty_database(), tmp_path / "mug.grasps.npz")
    assert len(load_database(path)) == 0  # a valid file...
    with pytest.raises(DatabaseError) as caught:
        load_pregrasps(path)  # ...that cannot serve an episode (the framework's filter loads this way)
    text = str(caught.value)
    assert "holds 0 grasps of 'mug', fewer than the k = 10 pregrasps" in text
    assert "step 'lifted'" in text and "29 evaluated in physics -> 0 lifted" in text


def test_a_database_with_fewer_than_k_grasps_is_refused_and_k_of_them_is_enough(tmp_path):
    poses = [top_down((0.01 * i, 0.0, 0.0), yaw=0.3 * i) for i in range(6)]
    db = database_of(poses, np.linspace(1.0, 0.8, 6), opening_m=0.05)
    db = type(db)(**{**db.__dict__, "metadata": _gripper_metadata()})
    path = save_database(db, tmp_path / "six.grasps.npz")
    with pytest.raises(DatabaseError, match="holds 6 grasps of 'mug', fewer than the k = 10"):
        load_pregrasps(path)
    assert len(load_pregrasps(path, k=6)) == 6


def test_show_explains_an_empty_database_instead_of_a_traceback(tmp_path, capsys):
    path = save_database(_empty_database(), tmp_path / "mug.grasps.npz")
    assert main(["grasps", "show", str(path)]) == 1
    out = capsys.readouterr().out
    assert "object 'mug'" in out and "mass 0.118 kg (the YCB mass of a known object)" in out
    assert "holds 0 grasps" in out and "step 'lifted'" in out
    assert "Traceback" not in out
    assert "fewer than the k = 10" in shortfall("mug", {}, 0, 10)


def test_cli_build_failure_writes_no_database_keeps_the_lifts_and_resumes(tmp_path, capsys):
    can = generate_object("tomato_soup_can")
    write_object(object_from_mesh(can.vertices, can.faces, "lead_can", 50.0), tmp_path / "mesh")
    out = tmp_path / "out" / "lead_can.grasps.npz"
    args = ["grasps", "build", str(tmp_path / "mesh" / "lead_can.obj"), "--mass", "50", "--workers", "1"]
    args += ["--candidates", "10", "--trials", "2", "--keep", "10", "--surface-points", "800", "--seed", "2"]
    args += ["--out", str(out)]
    assert main(args) == 2
    err = capsys.readouterr().err
    assert "Lost at step 'lifted'" in err and "no database written for 'lead_can'" in err
    assert not out.exists() and checkpoint_path(out).is_file()
    assert "add --resume" in err
    # The lifts are reused with another --min-grasps (0: no check, for an inspectable empty file).
    assert main([*args, "--resume", "--min-grasps", "0"]) == 0
    assert out.is_file() and not checkpoint_path(out).exists()
    db = load_database(out)
    assert len(db) == 0 and db.metadata["timing"]["evaluated_this_run"] == 0
    assert main(["grasps", "show", str(out)]) == 1
    assert "step 'lifted'" in capsys.readouterr().out


def test_cli_refuses_settings_that_cannot_keep_k(tmp_path, capsys):
    assert main(["grasps", "build", "sugar_box", "--keep", "5", "--out", str(tmp_path)]) == 2
    assert "--min-grasps" in capsys.readouterr().err
    assert not list(tmp_path.iterdir())
