"""Grasp database: versioned .npz I/O (no pickle), bad files, the build pipeline with resume, the CLI."""

from __future__ import annotations

import json

import numpy as np
import pytest
import trimesh
from grasping_helpers import synthetic_database

from seqspa.cli import main
from seqspa.generated_objects import generate_object
from seqspa.grasping.build import BuildSettings, build_database, checkpoint_path
from seqspa.grasping.database import DATABASE_VERSION, DatabaseError, load_database, save_database
from seqspa.grasping.evaluation import EvaluationSettings
from seqspa.grasping.gripper import load_gripper
from seqspa.grasping.sampling import SamplingSettings
from seqspa.objects import write_object

TINY = BuildSettings(
    seed=3,
    n_evaluate=10,
    keep=6,
    min_grasps=3,  # a small test build: not a database for an episode (k = 10)
    sampling=SamplingSettings(n_surface_points=600, seed=3),
    evaluation=EvaluationSettings(n_trials=2, min_success=0.5),
)


def _with_metadata(db, **metadata):
    gripper = load_gripper()
    meta = {"object": {"name": "synthetic"}, "gripper": {"name": gripper.name, "digest": gripper.digest}}
    meta.update(metadata)
    return type(db)(**{**db.__dict__, "metadata": meta})


def test_save_and_load_round_trip_without_pickle(tmp_path):
    db = _with_metadata(synthetic_database())
    path = save_database(db, tmp_path / "db.npz")
    loaded = load_database(path, gripper=load_gripper(), object_name="synthetic")
    for name in ("T_OG", "g", "axis", "u", "l", "contacts", "success_rate", "trials", "candidate_index"):
        np.testing.assert_array_equal(getattr(loaded, name), getattr(db, name))
    assert loaded.w == db.w and loaded.metadata["version"] == DATABASE_VERSION
    with np.load(path, allow_pickle=False) as raw:  # plain arrays and one JSON string
        assert json.loads(str(raw["metadata"]))["format"] == "seqspa.grasp_database"
        assert all(raw[name].dtype != object for name in raw.files)


def test_files_of_another_version_gripper_or_object_are_refused(tmp_path):
    db = _with_metadata(synthetic_database())
    path = save_database(db, tmp_path / "db.npz")
    with np.load(path, allow_pickle=False) as raw:
        arrays = {name: raw[name] for name in raw.files}
    meta = json.loads(str(arrays["metadata"]))
    meta["version"] = DATABASE_VERSION + 1
    np.savez(tmp_path / "future.npz", **{**arrays, "metadata": np.array(json.dumps(meta))})
    with pytest.raises(DatabaseError, match="version"):
        load_database(tmp_path / "future.npz")
    other = save_database(
        _with_metadata(synthetic_database(), gripper={"name": "robotiq_3f", "digest": "0"}),
        tmp_path / "g.npz",
    )
    with pytest.raises(DatabaseError, match="gripper"):
        load_database(other, gripper=load_gripper())
    with pytest.raises(DatabaseError, match="grasps of"):
        load_database(path, object_name="mustard_bottle")
    np.savez(tmp_path / "random.npz", x=np.zeros(3))
    with pytest.raises(DatabaseError, match="not a seqspa grasp database"):
        load_database(tmp_path / "random.npz")
    np.save(tmp_path / "pickled.npy", np.array([{"a": 1}], dtype=object), allow_pickle=True)
    (tmp_path / "pickled.npz").write_bytes((tmp_path / "pickled.npy").read_bytes())
    with pytest.raises(DatabaseError):
        load_database(tmp_path / "pickled.npz")
    with pytest.raises(FileNotFoundError):
        load_database(tmp_path / "missing.npz")


@pytest.mark.parametrize("damage", ["truncated", "flipped_byte", "empty", "text"])
def test_corrupt_files_are_a_clear_error(tmp_path, damage):
    path = save_database(_with_metadata(synthetic_database()), tmp_path / "db.npz")
    data = path.read_bytes()
    damaged = {
        "truncated": data[: len(data) // 2],
        "flipped_byte": data[:200] + bytes([data[200] ^ 0xFF]) + data[201:],  # inside compressed data
        "empty": b"",
        "text": b"T_OG = [[1, 0, 0, 0]]\n",
    }[damage]
    path.write_bytes(damaged)
    with pytest.raises(DatabaseError, match="not a readable .npz grasp database"):
        load_database(path)


def test_arrays_of_wrong_shape_or_values_are_refused(tmp_path):
    path = save_database(_with_metadata(synthetic_database()), tmp_path / "db.npz")
    with np.load(path, allow_pickle=False) as raw:
        arrays = {name: raw[name] for name in raw.files}
    for name, bad, message in [
        ("T_OG", arrays["T_OG"][:, :3], "'T_OG' has shape"),
        ("l", arrays["l"][:-1], "'l' has shape"),
        ("g", np.full_like(arrays["g"], np.nan), "non-finite"),
        ("success_rate", arrays["success_rate"] * 2.0, r"outside \[0, 1\]"),
        ("axis", arrays["axis"].astype(str), "dtype"),
    ]:
        np.savez(tmp_path / "bad.npz", **{**arrays, name: bad})
        with pytest.raises(DatabaseError, match=message):
            load_database(tmp_path / "bad.npz")


def test_build_is_ranked_seeded_and_resumable(tmp_path):
    obj = generate_object("sugar_box")
    fresh = build_database(obj, TINY)
    assert 0 < len(fresh) <= TINY.keep
    assert np.all(np.diff(fresh.success_rate) <= 0) and np.all(fresh.success_rate >= 0.5)
    assert fresh.metadata["counts"]["evaluated"] == 10 and fresh.metadata["seeds"]["build"] == 3

    checkpoint = tmp_path / "box.grasps.npz.partial.npz"
    assert checkpoint == checkpoint_path(tmp_path / "box.grasps.npz")
    calls = []

    def interrupt(done, total):
        calls.append(done)
        if done >= 8:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        build_database(obj, TINY, checkpoint=checkpoint, progress=interrupt)
    assert checkpoint.is_file()
    seen = []
    resumed = build_database(
        obj, TINY, checkpoint=checkpoint, resume=True, progress=lambda d, t: seen.append(d)
    )
    assert seen[0] == 8 and seen[-1] == 10  # only the last 2 candidates were evaluated again
    np.testing.assert_array_equal(resumed.T_OG, fresh.T_OG)
    np.testing.assert_array_equal(resumed.successes, fresh.successes)
    other = BuildSettings(**{**TINY.__dict__, "seed": 4})
    with pytest.raises(ValueError, match="checkpoint"):
        build_database(obj, other, checkpoint=checkpoint, resume=True)


def test_cli_builds_shows_and_reports_bad_input(tmp_path, capsys):
    obj = generate_object("tomato_soup_can")
    write_object(obj, tmp_path / "mesh")
    args = [
        "grasps",
        "build",
        str(tmp_path / "mesh" / "tomato_soup_can.obj"),
        "--candidates",
        "10",
        "--trials",
        "2",
        "--keep",
        "10",
        "--surface-points",
        "400",
        "--workers",
        "1",
        "--out",
        str(tmp_path / "out"),
    ]
    assert main(args) == 0
    out = tmp_path / "out" / "tomato_soup_can.grasps.npz"
    assert out.is_file() and not checkpoint_path(out).exists()
    assert main(["grasps", "show", str(out)]) == 0
    assert "tomato_soup_can" in capsys.readouterr().out
    big = trimesh.creation.box(extents=(0.3, 0.3, 0.3))
    big.export(tmp_path / "crate.stl")
    assert (
        main(
            [
                "grasps",
                "build",
                str(tmp_path / "crate.stl"),
                "--mass",
                "3",
                "--workers",
                "1",
                "--out",
                str(tmp_path / "out"),
            ]
        )
        == 2
    )
    assert "cannot be grasped" in capsys.readouterr().err


def test_a_database_loads_clusters_and_ranks_without_pybullet(tmp_path):
    """The offline products are plain arrays: the online side never imports the physics engine."""
    import subprocess
    import sys

    db = _with_metadata(synthetic_database())
    path = save_database(db, tmp_path / "db.npz")
    code = (
        "import sys; sys.modules['pybullet'] = None\n"  # any import of pybullet now fails
        "from seqspa.grasping import load_database, cluster_grasps, make_pregrasps, PregraspFilter\n"
        "import numpy as np\n"
        f"db = load_database({str(path)!r})\n"
        "c = cluster_grasps(db.T_OG, k=4, seed=0, success_rate=db.success_rate)\n"
        "f = PregraspFilter(make_pregrasps(db, c), settings=None)\n"
        "T = np.eye(4); T[:3, 3] = (0.4, 0.0, 0.5)\n"
        "print(len(f.filter_and_rank(T)))\n"
        "assert 'pybullet' not in [m for m in sys.modules if sys.modules[m] is not None]\n"
    )
    out = subprocess.run(  # cwd: not the source tree, whose seqspa/ has no built _core
        [sys.executable, "-c", code], capture_output=True, text=True, check=True, cwd=tmp_path
    )
    assert out.stdout.strip() == "4"
