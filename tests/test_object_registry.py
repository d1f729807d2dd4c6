"""The object registry (seqspa.object_registry, object_entry, object_folders): a real YCB scan from
``../shared/ycb`` through a tiny seeded build (the CLI), registration from a temporary folder, one
deterministic episode through ``run_episode`` and ``seqspa demo``, and a two-episode campaign in the
process executor and in Ray with identical rows; then the registry's errors and rules on small files.
"""

from __future__ import annotations

import json
import os
import shutil
import time
from pathlib import Path

import numpy as np
import pytest
from grasping_helpers import ycb_mesh

import seqspa
import seqspa.framework
from seqspa import grasping
from seqspa.bench.campaign import (
    CAMPAIGN_FILE,
    EPISODES_FILE,
    CampaignError,
    episode_seed,
    read_episodes,
    row_key,
    run_campaign,
)
from seqspa.bench.campaign_rows import jsonable
from seqspa.cli import main
from seqspa.framework import EpisodeResult, EpisodeSettings, run_episode
from seqspa.grasping import DatabaseError, load_database, load_pregrasps
from seqspa.object_entry import ObjectEntry
from seqspa.object_registry import (
    OBJECT_PATH_ENV,
    ObjectRegistryError,
    object_entry,
    object_model,
    object_names,
    object_urdf,
    register_entry,
    register_folder,
    register_object,
    register_path,
    unregister_object,
    validate_object,
)
from seqspa.objects import OBJECT_NAMES
from seqspa.sim.conditions import make_episode

NAME = "scan_mustard"  # the real YCB mustard bottle scan, under a name the shipped objects do not use
BUILD = ["--candidates", "25", "--trials", "5", "--surface-points", "2000", "--workers", "1", "--seed", "0"]
FIXED = EpisodeSettings(charge_planning_time="fixed")
MEASURED_FIELDS = ("wall_time_s", "cpu_time_s", "planning_times_s")
"""Row fields that are wall or CPU times (never reproducible); every other field is."""


@pytest.fixture(autouse=True)
def clean_registry(monkeypatch: pytest.MonkeyPatch):
    """Every test starts with the shipped objects only and leaves them so."""
    monkeypatch.delenv(OBJECT_PATH_ENV, raising=False)
    yield
    for name in object_names():
        entry = object_entry(name)
        if not entry.shipped and not entry.source.startswith(OBJECT_PATH_ENV):
            unregister_object(name)


@pytest.fixture(scope="module")
def scan(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A folder with the real mustard scan and its tiny seeded database, built by the CLI (~10 s)."""
    folder = tmp_path_factory.mktemp("objects")
    shutil.copy(ycb_mesh("mustard_bottle"), folder / f"{NAME}.obj")
    started = time.perf_counter()
    assert main(["grasps", "build", str(folder / f"{NAME}.obj"), "--out", str(folder), *BUILD]) == 0
    print(f"tiny build of the real scan: {time.perf_counter() - started:.1f} s")
    return folder


@pytest.fixture(scope="module")
def episode(scan: Path) -> EpisodeResult:
    """Trial 0 of condition 1 of a seed-0 campaign of the scan, run in this process."""
    register_folder(scan)
    spec = make_episode(1, NAME, episode_seed(0, 1, NAME, 0))
    result = run_episode(spec, "full", settings=FIXED)
    unregister_object(NAME)
    return result


@pytest.fixture(scope="module")
def process_rows(scan: Path, tmp_path_factory: pytest.TempPathFactory) -> dict:
    """A two-episode campaign of the scan (its folder as the object) in two spawned processes."""
    out = tmp_path_factory.mktemp("campaign") / "process"
    summary = run_campaign([1], ["full"], [str(scan)], 2, 0, out, workers=2, settings=FIXED, progress=False)
    assert (summary.n_run, summary.n_errors) == (2, 0)
    unregister_object(NAME)
    return {row_key(row): row for row in read_episodes(out / EPISODES_FILE)}


def _reproducible(row: dict) -> dict:
    return {k: v for k, v in row.items() if k not in MEASURED_FIELDS}


# -- a real scan end to end ---------------------------------------------------------------------------


def test_the_build_writes_a_folder_that_registers_the_scan(scan: Path) -> None:
    db = load_database(scan / f"{NAME}.grasps.npz")
    counts = db.metadata["counts"]
    kept = len(db)
    print(f"build: {counts['collision_free']} collision-free, {counts['evaluated']} evaluated, {kept} kept")
    assert counts["evaluated"] == 25 and len(db) >= 10
    description = json.loads((scan / f"{NAME}.json").read_text())
    assert description["mesh"] == f"{NAME}.obj"  # relative: the folder can move
    assert description["mass_kg"] == pytest.approx(db.metadata["object"]["mass_kg"])
    (entry,) = register_folder(scan)
    assert object_entry(NAME) == entry and NAME in object_names()
    assert entry.source == f"folder {scan.resolve()}" and entry.urdf is None and entry.friction is None
    assert len(entry.mesh_sha256) == len(entry.grasps_sha256) == 16
    assert ObjectEntry.from_dict(json.loads(json.dumps(entry.to_dict()))) == entry
    model = object_model(NAME)
    assert model.digest == db.metadata["object"]["digest"]  # the episode's object is the one built
    assert main(["grasps", "show", NAME]) == 0
    assert model.mass_kg == pytest.approx(description["mass_kg"])
    assert len(load_pregrasps(NAME)) == 10
    urdf = object_urdf(entry)
    assert urdf.is_file() and urdf.with_suffix(".obj").is_file() and f'name="{NAME}"' in urdf.read_text()


def test_one_deterministic_episode_of_the_scan_through_run_episode_and_the_cli(
    scan: Path, episode: EpisodeResult, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert episode.object_name == NAME and episode.success, episode.detail
    arguments = ["demo", "--object", NAME, "--object-dir", str(scan), "--condition", "1"]
    arguments += ["--seed", str(episode.seed), "--no-animation", "--out", str(tmp_path)]
    capsys.readouterr()
    assert main(arguments) == 0
    out = capsys.readouterr().out
    assert f"condition 1, {NAME}, seed {episode.seed}, method full" in out
    assert "outcome: SUCCESS" in out and f"dynamic grasping time: {episode.grasp_time_s:.2f} s" in out


def test_a_two_episode_campaign_of_the_scan_in_processes_repeats_the_episode(
    scan: Path, episode: EpisodeResult, process_rows: dict
) -> None:
    assert sorted(k.trial for k in process_rows) == [0, 1]
    row = next(r for k, r in process_rows.items() if k.trial == 0)
    expected = _reproducible(jsonable(episode.to_dict()))
    assert {k: row[k] for k in expected} == expected  # a spawned worker ran the same object


def test_the_campaign_in_ray_gives_the_process_executors_rows(
    scan: Path, process_rows: dict, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    pytest.importorskip("ray", reason="Ray is an optional extra: pip install 'seqspa[ray]'")
    monkeypatch.chdir(tmp_path)  # Ray's workers start in the driver's directory: not the source tree
    out = tmp_path / "ray"
    summary = run_campaign(
        [1], ["full"], [str(scan)], 2, 0, out, workers=2, executor="ray", settings=FIXED, progress=False
    )
    assert (summary.n_run, summary.n_errors) == (2, 0)
    rows = {row_key(row): row for row in read_episodes(out / EPISODES_FILE)}
    assert {k: _reproducible(r) for k, r in rows.items()} == {
        k: _reproducible(r) for k, r in process_rows.items()
    }
    entries = json.loads((out / CAMPAIGN_FILE).read_text())["object_entries"]
    assert entries[NAME] == object_entry(NAME).to_dict()  # paths and digests of what the workers ran


# -- the registry's rules (no episode) ----------------------------------------------------------------


def _copy_object(scan: Path, folder: Path, name: str, mesh: bytes | None = None) -> Path:
    """``folder/<name>.obj`` (the scan, or ``mesh``) and ``<name>.grasps.npz`` (the scan's database)."""
    folder.mkdir(parents=True, exist_ok=True)
    (folder / f"{name}.obj").write_bytes(mesh if mesh is not None else (scan / f"{NAME}.obj").read_bytes())
    shutil.copy(scan / f"{NAME}.grasps.npz", folder / f"{name}.grasps.npz")
    return folder


def test_the_public_names_are_one_function() -> None:
    assert seqspa.register_object is grasping.register_object is register_object
    assert object_names()[: len(OBJECT_NAMES)] == OBJECT_NAMES
    assert object_entry("mustard_bottle").shipped


def test_unknown_names_and_missing_databases_say_what_to_do(scan: Path, tmp_path: Path, capsys) -> None:
    for call in (lambda: make_episode(1, "teapot", 0), lambda: object_entry("teapot")):
        with pytest.raises(ValueError, match=r"'teapot' is not one of the registered objects .*--object-dir"):
            call()
    with pytest.raises(CampaignError, match="objects: object 'teapot' is not one of"):
        run_campaign([1], ["full"], ["teapot"], 1, 0, tmp_path / "c", executor="serial", progress=False)
    meshes = tmp_path / "meshes"
    meshes.mkdir()
    shutil.copy(scan / f"{NAME}.obj", meshes / "mug.obj")
    with pytest.raises(
        ObjectRegistryError, match=r"holds no objects .*mug\.obj.*seqspa grasps build .*--out"
    ):
        register_folder(meshes)
    with pytest.raises(
        ObjectRegistryError, match=r"no grasp database .*mug\.grasps\.npz .*seqspa grasps build"
    ):
        register_path(meshes / "mug.obj")
    with pytest.raises(ObjectRegistryError, match="no grasp database .*build it first: `seqspa grasps build"):
        register_object("mug", meshes / "mug.obj", meshes / "mug.grasps.npz")
    assert main(["demo", "--object", str(meshes / "mug.obj"), "--out", str(tmp_path)]) == 2
    assert "seqspa grasps build" in capsys.readouterr().err
    assert main(["bench", "run", "--objects", "teapot", "--out", str(tmp_path / "c"), "--no-progress"]) == 2
    assert "'teapot' is not one of the registered objects" in capsys.readouterr().err
    with pytest.raises(ObjectRegistryError, match="object folder .* does not exist"):
        register_folder(tmp_path / "nowhere")
    with pytest.raises(ObjectRegistryError, match="object name 'my.mug'"):
        register_object("my.mug", meshes / "mug.obj", meshes / "mug.obj")


def test_unreadable_meshes_and_databases_of_another_mesh_are_refused(
    scan: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    folder = _copy_object(scan, tmp_path / "bad", "garbage", mesh=b"this is not a mesh\n")
    with pytest.raises(ObjectRegistryError, match=r"object 'garbage' .*(could not be read|empty)"):
        register_object("garbage", folder / "garbage.obj", folder / "garbage.grasps.npz")
    assert "garbage" not in object_names()  # a failed registration registers nothing
    lines = (scan / f"{NAME}.obj").read_text().splitlines()
    first = next(i for i, line in enumerate(lines) if line.startswith("v "))
    x, y, z = (float(v) for v in lines[first].split()[1:4])
    lines[first] = f"v {x + 0.001} {y} {z}"  # one vertex moved by 1 mm: another mesh
    folder = _copy_object(scan, tmp_path / "edited", "edited", mesh=("\n".join(lines) + "\n").encode())
    with pytest.raises(DatabaseError, match=r"built from another mesh .*rebuild it: `seqspa grasps build"):
        register_object("edited", folder / "edited.obj", folder / "edited.grasps.npz")
    (entry,) = register_folder(folder)  # a folder registers without loading: the episode refuses it
    with pytest.raises(DatabaseError, match="built from another mesh"):
        validate_object("edited")
    capsys.readouterr()
    assert main(["grasps", "show", "edited"]) == 1
    assert "not usable in an episode: " in capsys.readouterr().out
    with pytest.raises(DatabaseError, match="built from another mesh"):
        load_pregrasps(entry)


def test_names_of_shipped_objects_are_refused_unless_overriding(scan: Path, tmp_path: Path) -> None:
    folder = _copy_object(scan, tmp_path / "clash", "mustard_bottle")
    with pytest.raises(ObjectRegistryError, match="would replace the shipped object of that name"):
        register_folder(folder)
    assert object_entry("mustard_bottle").shipped
    mesh, grasps = folder / "mustard_bottle.obj", folder / "mustard_bottle.grasps.npz"
    entry = register_object("mustard_bottle", mesh, grasps, mass_kg=0.3, override=True)
    assert object_entry("mustard_bottle") == entry and not entry.shipped
    assert object_model("mustard_bottle").mass_kg == 0.3
    register_folder(scan)
    register_folder(scan)  # the same files again: no conflict
    with pytest.raises(ObjectRegistryError, match=f"object '{NAME}' .*would replace"):
        register_object(NAME, scan / f"{NAME}.obj", scan / f"{NAME}.grasps.npz", friction=0.5)
    unregister_object("mustard_bottle")
    assert object_entry("mustard_bottle").shipped


def test_the_environment_variable_and_the_json_description(scan: Path, tmp_path: Path, monkeypatch) -> None:
    clash = _copy_object(scan, tmp_path / "clash", "mustard_bottle")
    folders = [str(scan), str(tmp_path / "missing"), str(clash)]
    monkeypatch.setenv(OBJECT_PATH_ENV, os.pathsep.join(folders))
    assert NAME in object_names()  # a missing folder and a clashing object leave the others alone
    assert object_entry(NAME).source == f"{OBJECT_PATH_ENV} {scan.resolve()}"
    assert make_episode(1, "sugar_box", 0).object_name == "sugar_box"
    with pytest.raises(
        ObjectRegistryError, match=f"would replace the shipped object .*set in {OBJECT_PATH_ENV}"
    ):
        object_entry("mustard_bottle")  # asked for: the clash is an error, not the shipped object
    monkeypatch.setenv(OBJECT_PATH_ENV, str(scan))
    folder = _copy_object(scan, tmp_path / "described", "can")
    description = folder / "can.json"
    description.write_text(json.dumps({"mesh": "can.obj", "mass": 0.2}))
    with pytest.raises(ObjectRegistryError, match=r"unknown keys \['mass'\]"):
        register_folder(folder)
    description.write_text(json.dumps({"name": "tin", "mesh": "can.obj"}))
    with pytest.raises(ObjectRegistryError, match="names object 'tin', but its file names 'can'"):
        register_folder(folder)
    (folder / "can.obj").rename(folder / "elsewhere.obj")
    description.write_text(json.dumps({"mesh": "elsewhere.obj", "friction": 0.6, "mass_kg": 0.25}))
    (entry,) = register_folder(folder)
    assert entry.mesh == str((folder / "elsewhere.obj").resolve())
    assert (entry.friction, entry.mass_kg) == (0.6, 0.25)
    description.unlink()
    shutil.copy(folder / "elsewhere.obj", folder / "can.stl")
    shutil.copy(folder / "elsewhere.obj", folder / "can.obj")
    with pytest.raises(ObjectRegistryError, match=r"several meshes \(can\.obj, can\.stl\)"):
        register_folder(folder)


def test_changed_files_are_refused_in_workers_and_on_resume(scan: Path, tmp_path: Path, monkeypatch) -> None:
    folder = _copy_object(scan, tmp_path / "moving", "moving")
    (folder / "moving.json").write_text(json.dumps({"mass_kg": 0.3}))
    (entry,) = register_folder(folder)
    unregister_object("moving")
    with open(folder / "moving.grasps.npz", "ab") as stream:
        stream.write(b"\0")  # a rebuilt database, as a worker would see it
    with pytest.raises(ObjectRegistryError, match="grasps file .* changed since it was registered"):
        register_entry(entry)
    shutil.copy(scan / f"{NAME}.grasps.npz", folder / "moving.grasps.npz")

    def fake(spec, method="full", seed=None, settings=None) -> EpisodeResult:
        return EpisodeResult(
            condition=spec.condition, object_name=spec.object_name, seed=spec.seed, method=method,
            success=True, failure=None, grasp_time_s=4.0, end_time_s=6.0, n_plans=1, n_requests=1,
            n_feasible_plans=1, planning_times_s=(0.01,), charged_times_s=(0.005,), chosen_pregrasp=0,
            min_clearance_m=0.3, stage_times_s={}, aborts=0,
        )  # fmt: skip

    monkeypatch.setattr(seqspa.framework, "run_episode", fake)
    out = tmp_path / "campaign"
    arguments = ["bench", "run", "--conditions", "1", "--methods", "full", "--trials", "1", "--executor"]
    arguments += [
        "serial",
        "--no-progress",
        "--out",
        str(out),
        "--objects",
        f"sugar_box,{folder / 'moving.obj'}",
    ]
    assert main(arguments) == 0
    assert {row["object_name"] for row in read_episodes(out / EPISODES_FILE)} == {"sugar_box", "moving"}
    stored = json.loads((out / CAMPAIGN_FILE).read_text())
    assert stored["objects"] == ["sugar_box", "moving"]
    assert stored["object_entries"]["moving"]["mass_kg"] == 0.3
    assert stored["object_entries"]["sugar_box"]["source"] == "shipped"
    unregister_object("moving")
    (folder / "moving.json").write_text(json.dumps({"mass_kg": 0.5}))
    with pytest.raises(
        CampaignError, match=r"object 'moving' is not the campaign's any more \(mass_kg 0.3 -> 0.5"
    ):
        run_campaign([1], ["full"], ["sugar_box", folder], 1, 0, out, executor="serial", progress=False)
    unregister_object("moving")
    (folder / "moving.json").write_text(json.dumps({"mass_kg": 0.3}))
    again = run_campaign([1], ["full"], ["sugar_box", folder], 1, 0, out, executor="serial", progress=False)
    assert (again.n_skipped, again.n_run) == (2, 0)
    assert np.isclose(object_model("moving").mass_kg, 0.3)
