"""A still picture of a trace's 3D scene at one instant (matplotlib, headless), from the same data the
Rerun recording holds: the robot's link shapes posed by forward kinematics, the target's mesh, the
obstacle and conveyor boxes, every plan's tool-centre and predicted target paths, the true target
path. For reports and the README on machines where the Rerun viewer cannot render (no GPU).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from seqspa.framework.trace import EpisodeTrace
from seqspa.framework.trace_scene import SceneBox, TraceScene

__all__ = ["plot_scene"]

_BOX_COLORS = {"static": "#994d4d", "belt": "#4d994d", "external": "#4d4dcc", "conveyor": "#6b6b6b"}
# the 12 triangles of a unit box's surface, corners indexed by their (x, y, z) sign bits
_BOX_FACES = np.array(
    [[0, 1, 3], [0, 3, 2], [4, 6, 7], [4, 7, 5], [0, 4, 5], [0, 5, 1]]
    + [[2, 3, 7], [2, 7, 6], [0, 2, 6], [0, 6, 4], [1, 5, 7], [1, 7, 3]]
)
_CORNERS = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)], dtype=np.float64)


def _transform(pose: NDArray[np.float64], points: NDArray[np.float64]) -> NDArray[np.float64]:
    return points @ pose[:3, :3].T + pose[:3, 3]


def _pose(position: Any, xyzw: Any) -> NDArray[np.float64]:
    from seqspa.se3 import matrix_from_xyzw

    pose = np.eye(4)
    pose[:3, :3] = matrix_from_xyzw(np.asarray(xyzw, dtype=np.float64))
    pose[:3, 3] = np.asarray(position, dtype=np.float64)
    return pose


def _box_triangles(pose: NDArray[np.float64], half: Any) -> NDArray[np.float64]:
    """(12, 3, 3) the world triangles of a box with half sizes ``half`` (m) at ``pose``."""
    corners = _transform(pose, _CORNERS * np.asarray(half, dtype=np.float64))
    return corners[_BOX_FACES]


def _scene_triangles(trace: EpisodeTrace, scene: TraceScene, i: int, robot: Any) -> list[tuple[Any, str]]:
    """(triangles (k, 3, 3), colour) of everything in the scene at sample i."""
    from seqspa.viz.robot_visuals import link_poses, robot_visuals

    sample = trace.samples[i]
    parts: list[tuple[Any, str]] = []
    for box in scene.conveyor:
        parts.append((_box_triangles(_pose(box.center, box.xyzw), box.half_extents), _BOX_COLORS["conveyor"]))
    for box in scene.obstacles:
        parts.append((_box_triangles(_obstacle_pose(sample, box), box.half_extents), _BOX_COLORS[box.kind]))
    target = _pose(sample.target, sample.target_xyzw if sample.target_xyzw is not None else (0, 0, 0, 1))
    parts.append((_transform(target, scene.object_vertices)[scene.object_faces], "#ebbe28"))
    visuals = robot_visuals(robot.urdf_path)
    poses = link_poses(EpisodeTrace(samples=[sample]), robot, sorted({v.link for v in visuals}))
    for visual in visuals:
        pose = poses[visual.link][0] @ visual.origin
        if visual.half_extents is not None:
            parts.append((_box_triangles(pose, visual.half_extents), "#333333"))
        elif visual.vertices is not None and visual.faces is not None:
            parts.append((_transform(pose, visual.vertices)[visual.faces], "#b8bdc7"))
    return parts


def _obstacle_pose(sample: Any, box: SceneBox) -> NDArray[np.float64]:
    position = sample.obstacles.get(box.name, box.center)
    return _pose(position, sample.obstacles_xyzw.get(box.name, box.xyzw))


def plot_scene(
    trace: EpisodeTrace,
    scene: TraceScene,
    path: str | Path,
    t: float | None = None,
    robot: Any = None,
    title: str = "",
) -> Path:
    """Draw the scene at the sample nearest ``t`` (s; default: the middle of the last plan) and the
    plans' paths; write a PNG and return its path.

    Raises:
        ValueError: a trace without samples.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.colors import LightSource, to_rgb
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    if not trace.samples:
        raise ValueError("plot_scene: the trace has no samples")
    if robot is None:
        from seqspa.robot import Robot

        robot = Robot()
    times = trace.times()
    if t is None:
        t = float(np.mean(trace.plans[-1].times_s[[0, -1]])) if trace.plans else float(times[-1])
    i = int(np.argmin(np.abs(times - t)))
    figure = plt.figure(figsize=(9, 7))
    axes: Any = figure.add_subplot(projection="3d")
    light = LightSource(azdeg=225, altdeg=45)
    parts = _scene_triangles(trace, scene, i, robot)
    triangles = np.concatenate([tri for tri, _ in parts])  # one collection: depth-sorted together
    colors = np.concatenate([np.tile(to_rgb(color), (len(tri), 1)) for tri, color in parts])
    normals = np.cross(triangles[:, 1] - triangles[:, 0], triangles[:, 2] - triangles[:, 0])
    normals /= np.maximum(np.linalg.norm(normals, axis=1, keepdims=True), 1e-12)
    shade = 0.45 + 0.55 * np.abs(normals @ light.direction)
    facecolors = np.clip(colors * shade[:, None], 0.0, 1.0)
    axes.add_collection3d(Poly3DCollection(triangles, facecolors=facecolors, linewidths=0))
    for k, plan in enumerate(trace.plans):
        tcp = np.array([robot.fk(q)[:3, 3] for q in plan.q])
        current = k == len(trace.plans) - 1
        style = {"lw": 2.0 if current else 1.0, "alpha": 1.0 if current else 0.5}
        axes.plot(*tcp.T, color="#1e78dc", label="plan: TCP path" if current else None, **style)
        axes.plot(
            *plan.predicted_target.T,
            "--",
            color="#f08c14",
            label="plan: predicted target" if current else None,
            **style,
        )
    true_path = np.array([s.target for s in trace.samples])
    axes.plot(*true_path.T, color="#2ca02c", lw=1, label="target (true)")
    axes.set(
        xlim=(-0.75, 0.45),
        ylim=(-0.25, 0.95),
        zlim=(-0.05, 0.75),
        xlabel="x [m]",
        ylabel="y [m]",
        zlabel="z [m]",
    )
    axes.set_box_aspect((1.2, 1.2, 0.8))
    axes.view_init(elev=24, azim=-115)
    axes.legend(loc="upper left", fontsize=8)
    figure.suptitle(title or f"t = {trace.samples[i].t:.2f} s, stage {trace.samples[i].stage}", fontsize=10)
    figure.tight_layout()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(path, dpi=100)
    plt.close(figure)
    return path
