"""The ``seqspa`` command line: ``seqspa demo``, ``replay``, ``urdf``, ``grasps``, ``bench run|report``."""

from __future__ import annotations

import argparse
import math
import os
import sys
from pathlib import Path

import numpy as np

from seqspa.cli_bench import add_bench_commands
from seqspa.cli_objects import add_object_dir, one_object, register_dirs
from seqspa.cli_replay import add_replay_command


def _pregrasp_pose(position: tuple[float, float, float], yaw: float) -> np.ndarray:
    """A top-down tool pose (4, 4): approach axis z_G pointing down, closing axis at ``yaw`` rad."""
    c, s = math.cos(yaw), math.sin(yaw)
    pose = np.eye(4)
    pose[:3, :3] = np.array([[-s, c, 0.0], [c, s, 0.0], [0.0, 0.0, -1.0]])  # columns x_G, y_G, z_G
    pose[:3, 3] = position
    return pose


def _format_pose(pose: np.ndarray) -> str:
    from scipy.spatial.transform import Rotation

    xyzw = Rotation.from_matrix(pose[:3, :3]).as_quat()
    return (
        f"position [m] = {np.array2string(pose[:3, 3], precision=4)}\n"
        f"  quaternion (xyzw) = {np.array2string(xyzw, precision=4)}"
    )


def demo(args: argparse.Namespace) -> int:
    """One seeded condition-5 episode of the full method, headless: outcome, animation, trajectory plot."""
    from seqspa.demo import run_demo

    try:
        name = one_object(args.object, args.object_dir)
    except (ValueError, FileNotFoundError) as error:
        print(f"seqspa demo: {error}", file=sys.stderr)
        return 2
    frame_size = None if args.no_animation else ((240, 180) if args.test else (480, 360))
    if args.rrd:
        try:
            from seqspa.viz.rerun_replay import import_rerun

            import_rerun()
        except ImportError as error:
            print(f"seqspa demo: {error}", file=sys.stderr)
            return 2
    output = run_demo(
        args.out,
        condition=args.condition,
        object_name=name,
        seed=args.seed,
        method=args.method,
        measured=args.measured,
        frame_size=frame_size,
        frame_rate_hz=4.0 if args.test else 10.0,
        recording=args.rrd,
    )
    r = output.result
    outcome = "SUCCESS" if r.success else f"FAILURE ({r.failure})"
    print(f"seqspa demo: condition {r.condition}, {r.object_name}, seed {r.seed}, method {r.method}")
    print(f"outcome: {outcome}: {r.detail}")
    if r.grasp_time_s is not None:
        print(f"dynamic grasping time: {r.grasp_time_s:.2f} s (first motion to gripper closed)")
    times_ms = 1e3 * np.asarray(r.planning_times_s)
    if times_ms.size:
        print(
            f"plans: {r.n_plans} calls, {r.n_feasible_plans} feasible; planning wall time per call "
            f"median {np.median(times_ms):.2f} ms, max {times_ms.max():.2f} ms"
        )
    print(
        f"minimum clearance to obstacles: {100 * r.min_clearance_m:.1f} cm; "
        f"episode ended at {r.end_time_s:.2f} s"
    )
    if output.animation is not None:
        print(f"animation: {output.animation}")
    print(f"trajectory plot: {output.figure}")
    if output.trace_file is not None:
        print(f"trace: {output.trace_file} (3D replay: seqspa replay {output.trace_file})")
    if output.recording is not None:
        print(f"3D replay: {output.recording} (open it with: rerun {output.recording})")
    return 0 if r.success else 1


def kinematics(args: argparse.Namespace) -> int:
    """Robot kinematics on the defaults: FK of home, IK of a pregrasp, a picture of the result."""
    import seqspa
    from seqspa.sim.render import render_robot, save_png

    robot = seqspa.Robot()
    home = robot.fk(seqspa.HOME_Q)
    print(f"seqspa {seqspa.__version__}: UR5 + parallel gripper ({robot.urdf_path.name})")
    print(f"home q [rad] = {np.array2string(seqspa.HOME_Q, precision=4)}")
    print(f"FK(home), tool centre:\n  {_format_pose(home)}")

    object_center = (0.45, -0.15, 0.05)  # an object on a belt at z = 0, 10 cm tall
    pregrasp = _pregrasp_pose((object_center[0], object_center[1], 0.10 + 0.05), yaw=0.3)
    print(f"pregrasp (5 cm above a 10 cm object):\n  {_format_pose(pregrasp)}")
    solutions = robot.ik(pregrasp)
    print(f"IK: {len(solutions)} solutions [rad]")
    for k, q in enumerate(solutions):
        error = np.linalg.norm(robot.fk(q)[:3, 3] - pregrasp[:3, 3])
        print(f"  {k}: {np.array2string(q, precision=4, suppress_small=True)}  |FK - goal| = {error:.1e} m")
    nearest = robot.ik_nearest(pregrasp, seed=seqspa.HOME_Q)
    if nearest is None:
        print("pregrasp unreachable")
        return 1
    print(f"nearest to home: {np.array2string(nearest, precision=4, suppress_small=True)}")

    image = render_robot(
        robot,
        nearest,
        boxes=[(object_center, (0.03, 0.03, 0.05), (0.9, 0.4, 0.1, 1.0))],
        size=(400, 300) if args.test else (800, 600),
    )
    path = save_png(image, args.out, title="seqspa: UR5 at the pregrasp (IK nearest home)")
    print(f"picture: {path}")
    return 0


def urdf(args: argparse.Namespace) -> int:
    """Print (or write) the combined UR5 + gripper URDF."""
    from seqspa.robot_description import robot_urdf_path

    path = robot_urdf_path()
    if args.out:
        Path(args.out).write_text(path.read_text())
        print(args.out)
    else:
        print(path)
    return 0


def _database_out(out: str | None, name: str) -> Path:
    """``--out``: a folder (default ``.``) that receives ``<name>.grasps.npz``, or a ``.npz`` file."""
    target = Path(out or ".")
    return target if target.suffix == ".npz" else target / f"{name}.grasps.npz"


def grasps_build(args: argparse.Namespace) -> int:
    """Build grasp databases: antipodal sampling, noisy pybullet lifts, ranking; one file per object."""
    import logging

    from tqdm import tqdm

    from seqspa.grasping.build import BuildSettings, build_database, checkpoint_path
    from seqspa.grasping.database import save_database
    from seqspa.grasping.diagnosis import GraspBuildError
    from seqspa.grasping.evaluation import EvaluationSettings
    from seqspa.grasping.sampling import SamplingSettings
    from seqspa.object_folders import write_description
    from seqspa.objects import load_object

    logging.basicConfig(level=logging.INFO if args.verbose else logging.WARNING, format="%(message)s")
    if len(args.objects) > 1 and args.out and Path(args.out).suffix == ".npz":
        print("seqspa grasps build: --out must be a folder when building several objects", file=sys.stderr)
        return 2
    try:
        settings = BuildSettings(
            seed=args.seed,
            n_evaluate=args.candidates,
            keep=args.keep,
            min_grasps=args.min_grasps,
            sampling=SamplingSettings(n_surface_points=args.surface_points, seed=args.seed),
            evaluation=EvaluationSettings(n_trials=args.trials),
        )
    except ValueError as error:
        print(f"seqspa grasps build: {error}", file=sys.stderr)
        return 2
    for name in args.objects:
        try:
            obj = load_object(
                name, args.units, args.mass, check_size=not args.any_size, decompose=args.decompose
            )
        except (ValueError, FileNotFoundError) as error:
            print(f"seqspa grasps build: {error}", file=sys.stderr)
            return 2
        out = _database_out(args.out, obj.name)
        resume_file = checkpoint_path(out)
        bar = tqdm(total=0, desc=obj.name, unit="grasp", dynamic_ncols=True)

        def progress(done: int, total: int, bar: tqdm = bar) -> None:
            bar.total = total
            bar.n = done
            bar.refresh()

        try:
            db = build_database(
                obj,
                settings,
                workers=args.workers,
                checkpoint=resume_file,
                resume=args.resume,
                progress=progress,
            )
        except GraspBuildError as error:
            bar.close()
            print(f"seqspa grasps build: {error}", file=sys.stderr)
            print(f"seqspa grasps build: no database written for {obj.name!r}", file=sys.stderr)
            if resume_file.is_file():
                print(
                    f"seqspa grasps build: the lift results so far are kept in {resume_file}: add --resume "
                    "to reuse them (also with other --candidates, --keep or --min-grasps)",
                    file=sys.stderr,
                )
            return 2
        except ValueError as error:
            bar.close()
            print(f"seqspa grasps build: {error}", file=sys.stderr)
            return 2
        bar.close()
        save_database(db, out)
        resume_file.unlink(missing_ok=True)
        counts, timing = db.metadata["counts"], db.metadata["timing"]
        rate = db.success_rate
        print(
            f"{obj.name}: {len(db)} grasps kept of {counts['evaluated']} evaluated "
            f"({counts['collision_free']} collision-free candidates), success rate "
            f"best {rate.max() if len(rate) else 0:.2f} / median {np.median(rate) if len(rate) else 0:.2f}, "
            f"{timing['total_s']:.0f} s -> {out}"
        )
        print(f"  mass {obj.mass_kg:.3f} kg ({_mass_note(obj.mass_source)})")
        if Path(name).is_file() and out.name == f"{obj.name}.grasps.npz":  # a mesh: the folder layout
            description = write_description(
                out.parent, obj, name, args.units, not args.any_size, args.decompose or "auto"
            )
            print(f"  object {description}: seqspa demo --object {obj.name} --object-dir {out.parent}")
    return 0


def _mass_note(source: str) -> str:
    from seqspa.known_objects import DEFAULT_DENSITY_KG_M3

    return {
        "given": "given",
        "known_objects": "the YCB mass of a known object",
        "density": f"estimated: {DEFAULT_DENSITY_KG_M3:.0f} kg/m^3 x volume; pass --mass to set it",
    }.get(source, source)


def grasps_show(args: argparse.Namespace) -> int:
    """Summarise a grasp database file, or a registered object's entry and database (loads without
    pybullet); exit 1 if it has fewer than k grasps or the object cannot run an episode."""
    from seqspa.grasping.clustering import DEFAULT_CLUSTERS
    from seqspa.grasping.database import load_database
    from seqspa.grasping.diagnosis import shortfall

    try:
        register_dirs(args.object_dir)
        usable = True
        if Path(args.file).is_file():
            path = Path(args.file)
        else:
            entry, usable = _show_entry(args.file)
            path = Path(entry.grasps)
        db = load_database(path)
    except (ValueError, FileNotFoundError) as error:
        print(f"seqspa grasps show: {error}", file=sys.stderr)
        return 2
    meta = db.metadata
    gripper, seeds, counts = meta.get("gripper", {}), meta.get("seeds", {}), meta.get("counts", {})
    print(
        f"{path}: {meta['format']} v{meta['version']}, object {db.object_name!r}, gripper "
        f"{gripper.get('name')!r} ({gripper.get('digest')}), seed {seeds.get('build')}"
    )
    mass, mass_source = meta.get("object", {}).get("mass_kg"), meta.get("object", {}).get("mass_source")
    if mass is not None:
        print(f"  mass {mass:.3f} kg" + (f" ({_mass_note(mass_source)})" if mass_source else ""))
    if len(db):
        print(
            f"  {len(db)} grasps; success rate min {db.success_rate.min():.2f}, median "
            f"{np.median(db.success_rate):.2f}; openings {db.l.min():.3f}..{db.l.max():.3f} m"
        )
    print(f"  counts: {counts}")
    if len(db) < DEFAULT_CLUSTERS:
        print(f"seqspa grasps show: {path}: {shortfall(db.object_name, counts, len(db), DEFAULT_CLUSTERS)}")
        return 1
    return 0 if usable else 1


def _show_entry(name: str):
    """Print a registered object's entry and check it as an episode would: (entry, usable)."""
    from seqspa.object_registry import object_entry, validate_object

    entry = object_entry(name)
    mass = "default" if entry.mass_kg is None else f"{entry.mass_kg:.3f} kg"
    friction = "default" if entry.friction is None else f"{entry.friction:g}"
    print(f"object {entry.name!r} ({entry.source}): mesh {entry.mesh} ({entry.units})")
    print(f"  mass {mass}, friction {friction}")
    print(f"  urdf {entry.urdf or 'generated from the mesh (convex hull)'}; grasps {entry.grasps}")
    try:
        validate_object(name)
    except ValueError as error:
        print(f"  not usable in an episode: {error}")
        return entry, False
    return entry, True


def grasps_list(args: argparse.Namespace) -> int:
    """List the registered objects (shipped, --object-dir, $SEQSPA_OBJECT_PATH)."""
    from seqspa.object_registry import object_entry, object_names

    try:
        register_dirs(args.object_dir)
        entries = [object_entry(name) for name in object_names()]
    except ValueError as error:
        print(f"seqspa grasps list: {error}", file=sys.stderr)
        return 2
    for entry in entries:
        print(f"{entry.name}: {entry.source}; mesh {entry.mesh}; grasps {entry.grasps}")
    return 0


def grasps_objects(args: argparse.Namespace) -> int:
    """Write the project's generated object models (OBJ + JSON + URDF)."""
    from seqspa.generated_objects import main as objects_main

    return objects_main(["--write", args.write, *args.names])


def grasps_download_ycb(args: argparse.Namespace) -> int:
    """Download official YCB meshes (needs internet access)."""
    from seqspa.grasping.ycb import main as ycb_main

    return ycb_main([*args.names, "--out", args.out])


def _add_grasps_commands(commands) -> None:
    from seqspa.decomposition import DECOMPOSITION_MODES
    from seqspa.mesh_units import UNITS

    grasps = commands.add_parser("grasps", help="grasp databases: build, show, list, objects, download-ycb")
    sub = grasps.add_subparsers(dest="grasps_command", required=True)
    build = sub.add_parser("build", help="build grasp databases (physics; progress bar; resumable)")
    build.add_argument("objects", nargs="+", metavar="OBJECT", help="a shipped object name or a mesh file")
    build.add_argument("--seed", type=int, default=0, help="seed of sampling, subset and physics noise")
    build.add_argument("--workers", type=int, default=max(1, (os.cpu_count() or 1)), help="processes")
    build.add_argument("--resume", action="store_true", help="continue from the checkpoint next to --out")
    build.add_argument("--out", default=None, help="output folder (<name>.grasps.npz) or .npz file")
    build.add_argument("--candidates", type=int, default=800, help="candidates evaluated (0 = all)")
    build.add_argument("--trials", type=int, default=20, help="noisy lifts per candidate")
    build.add_argument("--keep", type=int, default=600, help="best grasps kept")
    build.add_argument(
        "--min-grasps", type=int, default=10, help="fail (no file) when fewer are kept (k = 10 pregrasps)"
    )
    build.add_argument("--surface-points", type=int, default=10_000, help="N_raw surface samples")
    build.add_argument("--units", choices=tuple(UNITS), default="m", help="length unit of a mesh file")
    build.add_argument(
        "--mass", type=float, default=None, help="object mass, kg (default: known YCB mass, else density)"
    )
    build.add_argument(
        "--any-size", action="store_true", help="load a mesh outside 1 cm..1 m across (no unit check)"
    )
    build.add_argument(
        "--decompose",
        choices=DECOMPOSITION_MODES,
        default=None,
        help="convex parts for physics and the gripper checks: auto (a concave mesh, the default), "
        "always, never",
    )
    build.add_argument("--verbose", action="store_true", help="log the pipeline's counts")
    build.set_defaults(handler=grasps_build)
    show = sub.add_parser("show", help="summarise a grasp database file, or a registered object's")
    show.add_argument("file", metavar="FILE_OR_OBJECT")
    add_object_dir(show)
    show.set_defaults(handler=grasps_show)
    listing = sub.add_parser("list", help="list the registered objects")
    add_object_dir(listing)
    listing.set_defaults(handler=grasps_list)
    objects = sub.add_parser("objects", help="write the generated object models")
    objects.add_argument("--write", default="assets/objects", help="output folder")
    objects.add_argument("names", nargs="*", help="objects (default: all seven)")
    objects.set_defaults(handler=grasps_objects)
    download = sub.add_parser("download-ycb", help="download official YCB meshes (internet)")
    download.add_argument("names", nargs="*", help="objects (default: the five seqspa uses)")
    download.add_argument("--out", default="ycb", help="output folder")
    download.set_defaults(handler=grasps_download_ycb)


def main(argv: list[str] | None = None) -> int:
    from seqspa.sim.conditions import CONDITIONS

    parser = argparse.ArgumentParser(prog="seqspa", description="Real-time dynamic grasping.")
    commands = parser.add_subparsers(dest="command", required=True)
    demo_parser = commands.add_parser(
        "demo", help="one seeded condition-5 episode, headless: prints the outcome, writes a GIF and a plot"
    )
    demo_parser.add_argument("--out", default="demo", help="output directory (default ./demo)")
    demo_parser.add_argument("--condition", type=int, default=5, choices=CONDITIONS, help="working condition")
    demo_parser.add_argument(
        "--object",
        default="mustard_bottle",
        help="target object: a registered name, or a path (folder, mesh)",
    )
    add_object_dir(demo_parser)
    demo_parser.add_argument("--seed", type=int, default=0, help="episode seed")
    demo_parser.add_argument("--method", default="full", help="method name (full, one_grasp, ...)")
    demo_parser.add_argument(
        "--measured", action="store_true", help="charge measured planning wall time (default: fixed 5 ms)"
    )
    demo_parser.add_argument("--no-animation", action="store_true", help="skip the GIF (faster)")
    demo_parser.add_argument("--test", action="store_true", help="small, few-frame animation (test suite)")
    demo_parser.add_argument(
        "--rrd", action="store_true", help="also write demo.rrd, a 3D replay for the Rerun viewer (extra viz)"
    )
    demo_parser.set_defaults(handler=demo)
    kin_parser = commands.add_parser("kinematics", help="FK of home, IK of a pregrasp, a picture")
    kin_parser.add_argument("--out", default="kinematics.png", help="picture file (PNG)")
    kin_parser.add_argument("--test", action="store_true", help="small picture, for the test suite")
    kin_parser.set_defaults(handler=kinematics)
    urdf_parser = commands.add_parser("urdf", help="path of the combined robot URDF")
    urdf_parser.add_argument("--out", default=None, help="copy it to this file")
    urdf_parser.set_defaults(handler=urdf)
    add_replay_command(commands)
    _add_grasps_commands(commands)
    add_bench_commands(commands)
    args = parser.parse_args(argv)
    return args.handler(args)


if __name__ == "__main__":
    sys.exit(main())
