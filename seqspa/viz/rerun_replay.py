"""A 3D replay of an episode trace as a Rerun recording (``.rrd``; open it with ``rerun FILE.rrd``).

Needs the optional extra ``viz`` (``pip install 'seqspa[viz]'``: ``rerun-sdk``); it is imported only
here, inside :func:`write_recording`. Nothing needs a viewer or a display: the recording is written
to a file through :class:`rerun.RecordingStream`.

One timeline, ``sim_time`` (simulated seconds of the trace's samples). Entities (world frame = UR5
``base_link``, z up, metres):

- ``world/robot/<link>``: each link's pose over time (the forward kinematics of the recorded joints,
  the fingers moved to the recorded opening); its shapes once, static, under ``.../visual_<k>``.
- ``world/target``: the object's pose over time, its mesh (static) under ``world/target/mesh``;
  ``world/target_predicted``: where the loop believed it was (a point).
- ``world/obstacles/<name>``: each box's pose over time, its box under ``.../box``.
- ``world/conveyor``: the belt's (ring's, table's) boxes, static.
- ``world/tcp``: the tool centre (a point) over time.
- ``world/plans/<k>/tcp_path`` and ``world/plans/<k>/predicted_target``: plan k's tool-centre path
  (FK of its sampled joints) and the target path it was planned for, shown from its delivery time;
  dimmed once the next plan is delivered.
- ``stage``: a text log of the stage changes and plan deliveries; ``timeline/stage_index`` (index into
  :data:`seqspa.framework.STAGES`) and ``timeline/gripper_opening_m`` as scalars.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from seqspa.framework.stage import STAGES
from seqspa.framework.trace import EpisodeTrace
from seqspa.framework.trace_scene import SceneBox, TraceScene

__all__ = ["TIMELINE", "import_rerun", "write_recording"]

TIMELINE = "sim_time"  # the recording's timeline: simulated time, s
APPLICATION_ID = "seqspa_replay"

_BOX_COLORS = {
    "static": (153, 77, 77),
    "belt": (77, 153, 77),
    "external": (77, 77, 204),
    "conveyor": (51, 51, 51),
}
_PLAN_COLOR, _PREDICTED_COLOR, _OLD_COLOR = (30, 120, 220), (240, 140, 20), (150, 150, 150, 110)


def import_rerun() -> Any:
    """The ``rerun`` module, or an ImportError that names the extra to install."""
    try:
        import rerun
    except ImportError as error:
        raise ImportError(
            "seqspa's 3D replay needs the Rerun SDK: pip install 'seqspa[viz]' (or `make setup`, which "
            f"installs it); {error}"
        ) from error
    return rerun


def write_recording(
    trace: EpisodeTrace,
    scene: TraceScene,
    path: str | Path,
    robot: Any = None,
) -> Path:
    """Write the trace as a Rerun recording (see the module docstring); return the path.

    Args:
        trace: the episode's samples and plans (at least one sample).
        scene: its shapes (:func:`seqspa.framework.trace_scene.scene_of`, or a trace file's).
        path: the ``.rrd`` file to write (parents created).
        robot: the :class:`seqspa.Robot` the episode ran (default: ``seqspa.Robot()``).

    Raises:
        ImportError: rerun-sdk is not installed (the ``viz`` extra).
        ValueError: a trace without samples.
    """
    rr = import_rerun()
    if not trace.samples:
        raise ValueError("write_recording: the trace has no samples")
    if robot is None:
        from seqspa.robot import Robot

        robot = Robot()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    rec = rr.RecordingStream(APPLICATION_ID, send_properties=False)
    rec.set_log_time_enabled(False)  # one timeline only: simulated time
    rec.save(path, default_blueprint=_blueprint())
    rec.send_recording_name(
        f"{scene.method}: condition {scene.condition}, {scene.object_name}, seed {scene.seed}"
    )
    rec.log("world", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
    times = trace.times()
    index = [rr.TimeColumn(TIMELINE, duration=times)]
    _log_robot(rr, rec, trace, robot, index)
    _log_target(rr, rec, trace, scene, index)
    _log_obstacles(rr, rec, trace, scene, index)
    _log_plans(rr, rec, trace, robot)
    _log_timeline(rr, rec, trace, index)
    rec.flush()
    rec.disconnect()
    return path


def _blueprint() -> Any:
    """The default layout: the 3D world, the stage scalars and the stage log."""
    import rerun.blueprint as rrb

    return rrb.Blueprint(
        rrb.Horizontal(
            rrb.Spatial3DView(origin="world", name="world"),
            rrb.Vertical(
                rrb.TimeSeriesView(origin="timeline", name="stage and gripper"),
                rrb.TextLogView(origin="stage", name="stages and plans"),
            ),
            column_shares=[3, 1],
        ),
        collapse_panels=True,
    )


def _xyzw(rotations: NDArray[np.float64]) -> NDArray[np.float64]:
    """Quaternions (n, 4), (x, y, z, w), of rotation matrices (n, 3, 3)."""
    from scipy.spatial.transform import Rotation

    return np.asarray(Rotation.from_matrix(rotations).as_quat(), dtype=np.float64).reshape(-1, 4)


def _send_poses(rr: Any, rec: Any, entity: str, index: list[Any], poses: NDArray[np.float64]) -> None:
    """A pose (4, 4) per sample of ``index`` as the entity's transform over time."""
    rec.send_columns(
        entity,
        indexes=index,
        columns=rr.Transform3D.columns(translation=poses[:, :3, 3], quaternion=_xyzw(poses[:, :3, :3])),
    )


def _log_robot(rr: Any, rec: Any, trace: EpisodeTrace, robot: Any, index: list[Any]) -> None:
    import trimesh

    from seqspa.viz.robot_visuals import link_poses, robot_visuals

    visuals = robot_visuals(robot.urdf_path)
    counts: dict[str, int] = {}
    for visual in visuals:
        k = counts[visual.link] = counts.get(visual.link, -1) + 1
        entity = f"world/robot/{visual.link}/visual_{k}"
        rgba = np.round(255 * np.asarray(visual.rgba)).astype(np.uint8)
        origin = visual.origin
        rec.log(
            entity,
            rr.Transform3D(translation=origin[:3, 3], mat3x3=origin[:3, :3]),
            static=True,
        )
        if visual.half_extents is not None:
            rec.log(
                entity,
                rr.Boxes3D(half_sizes=[visual.half_extents], colors=[rgba], fill_mode="solid"),
                static=True,
            )
        elif visual.vertices is not None and visual.faces is not None:
            normals = trimesh.Trimesh(visual.vertices, visual.faces, process=False).vertex_normals
            rec.log(
                entity,
                rr.Mesh3D(
                    vertex_positions=visual.vertices,
                    triangle_indices=visual.faces,
                    vertex_normals=np.asarray(normals),
                    albedo_factor=rgba,
                ),
                static=True,
            )
    links = list(counts)
    for link, poses in link_poses(trace, robot, links).items():
        _send_poses(rr, rec, f"world/robot/{link}", index, poses)


def _sample_poses(
    positions: list[NDArray[np.float64]], quaternions: list[NDArray[np.float64] | None], fallback: tuple
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Positions (n, 3) and quaternions (n, 4) xyzw; a missing orientation takes ``fallback``."""
    xyzw = np.array([fallback if q is None else q for q in quaternions], dtype=np.float64).reshape(-1, 4)
    return np.asarray(positions, dtype=np.float64).reshape(-1, 3), xyzw


def _log_target(rr: Any, rec: Any, trace: EpisodeTrace, scene: TraceScene, index: list[Any]) -> None:
    import trimesh

    mesh = trimesh.Trimesh(scene.object_vertices, scene.object_faces, process=False)
    rec.log(
        "world/target/mesh",
        rr.Mesh3D(
            vertex_positions=scene.object_vertices,
            triangle_indices=scene.object_faces,
            vertex_normals=np.asarray(mesh.vertex_normals),
            albedo_factor=(235, 190, 40),
        ),
        static=True,
    )
    positions, xyzw = _sample_poses(
        [s.target for s in trace.samples], [s.target_xyzw for s in trace.samples], (0.0, 0.0, 0.0, 1.0)
    )
    rec.send_columns(
        "world/target", indexes=index, columns=rr.Transform3D.columns(translation=positions, quaternion=xyzw)
    )
    predicted = [(s.t, s.target_predicted) for s in trace.samples if s.target_predicted is not None]
    if predicted:
        rec.send_columns(
            "world/target_predicted",
            indexes=[rr.TimeColumn(TIMELINE, duration=[t for t, _ in predicted])],
            columns=rr.Points3D.columns(
                positions=np.array([p for _, p in predicted]),
                radii=[0.012] * len(predicted),
                colors=[_PREDICTED_COLOR] * len(predicted),
            ),
        )
    tcp = np.array([s.tcp for s in trace.samples]).reshape(-1, 3)
    rec.send_columns(
        "world/tcp",
        indexes=index,
        columns=rr.Points3D.columns(positions=tcp, radii=[0.01] * len(tcp), colors=[_PLAN_COLOR] * len(tcp)),
    )


def _log_box(rr: Any, rec: Any, entity: str, box: SceneBox) -> None:
    rec.log(
        entity,
        rr.Boxes3D(
            half_sizes=[box.half_extents],
            colors=[_BOX_COLORS.get(box.kind, (128, 128, 128))],
            fill_mode="solid",
        ),
        static=True,
    )


def _log_obstacles(rr: Any, rec: Any, trace: EpisodeTrace, scene: TraceScene, index: list[Any]) -> None:
    for box in scene.obstacles:
        _log_box(rr, rec, f"world/obstacles/{box.name}/box", box)
        rows = [s for s in trace.samples if box.name in s.obstacles]
        if not rows:  # never seen: where it started
            rec.log(
                f"world/obstacles/{box.name}",
                rr.Transform3D(translation=box.center, quaternion=box.xyzw),
                static=True,
            )
            continue
        positions, xyzw = _sample_poses(
            [s.obstacles[box.name] for s in rows], [s.obstacles_xyzw.get(box.name) for s in rows], box.xyzw
        )
        rec.send_columns(
            f"world/obstacles/{box.name}",
            indexes=[rr.TimeColumn(TIMELINE, duration=[s.t for s in rows])],
            columns=rr.Transform3D.columns(translation=positions, quaternion=xyzw),
        )
    conveyor = scene.conveyor
    if conveyor:
        rec.log(
            "world/conveyor",
            rr.Boxes3D(
                half_sizes=[b.half_extents for b in conveyor],
                centers=[b.center for b in conveyor],
                quaternions=[b.xyzw for b in conveyor],
                colors=[_BOX_COLORS["conveyor"]] * len(conveyor),
                fill_mode="solid",
            ),
            static=True,
        )


def _log_plans(rr: Any, rec: Any, trace: EpisodeTrace, robot: Any) -> None:
    for k, plan in enumerate(trace.plans):
        entity = f"world/plans/{k}"
        tcp = np.array([robot.fk(q)[:3, 3] for q in plan.q]).reshape(-1, 3)
        target = np.asarray(plan.predicted_target, dtype=np.float64).reshape(-1, 3)
        rec.set_time(TIMELINE, duration=plan.delivered_s)
        label = f"plan {k}: pregrasp {plan.pregrasp_index}, delivered {plan.delivered_s:.2f} s"
        rec.log(
            f"{entity}/tcp_path", rr.LineStrips3D([tcp], radii=0.004, colors=[_PLAN_COLOR], labels=[label])
        )
        rec.log(
            f"{entity}/predicted_target", rr.LineStrips3D([target], radii=0.004, colors=[_PREDICTED_COLOR])
        )
        rec.log("stage", rr.TextLog(label, level="INFO"))
        if k + 1 < len(trace.plans):  # superseded: dimmed from the next plan's delivery
            rec.set_time(TIMELINE, duration=trace.plans[k + 1].delivered_s)
            rec.log(f"{entity}/tcp_path", rr.LineStrips3D([tcp], radii=0.002, colors=[_OLD_COLOR]))
            rec.log(f"{entity}/predicted_target", rr.LineStrips3D([target], radii=0.002, colors=[_OLD_COLOR]))


def _log_timeline(rr: Any, rec: Any, trace: EpisodeTrace, index: list[Any]) -> None:
    stage_index = np.array(
        [STAGES.index(s.stage) if s.stage in STAGES else -1 for s in trace.samples], dtype=np.float64
    )
    rec.send_columns("timeline/stage_index", indexes=index, columns=rr.Scalars.columns(scalars=stage_index))
    openings = [(s.t, s.gripper_opening_m) for s in trace.samples if s.gripper_opening_m is not None]
    if openings:
        rec.send_columns(
            "timeline/gripper_opening_m",
            indexes=[rr.TimeColumn(TIMELINE, duration=[t for t, _ in openings])],
            columns=rr.Scalars.columns(scalars=[o for _, o in openings]),
        )
    previous = None
    for sample in trace.samples:
        if sample.stage != previous:
            rec.set_time(TIMELINE, duration=sample.t)
            rec.log("stage", rr.TextLog(f"stage: {sample.stage}", level="INFO"))
            previous = sample.stage
