"""The robot's shapes for a viewer: one :class:`LinkVisual` per ``<visual>`` of the URDF.

Meshes are read with trimesh (a core dependency). The UR5's visual meshes are COLLADA (``.dae``),
which trimesh reads only with the optional ``pycollada``; without it the link's collision mesh (STL,
the same outline) stands in. Boxes (the gripper) stay boxes. Link poses come from
:meth:`seqspa.Robot.link_poses` (the model's locked finger opening); :func:`finger_offsets` moves
the fingers to a recorded opening.
"""

from __future__ import annotations

import logging
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from seqspa.framework.trace import EpisodeTrace

__all__ = ["LinkVisual", "finger_offsets", "link_poses", "robot_visuals"]

log = logging.getLogger("seqspa")

_GREY = (0.72, 0.74, 0.78, 1.0)


@dataclass(frozen=True)
class LinkVisual:
    """One visual shape fixed to a link.

    Attributes:
        link: the link's name.
        origin: (4, 4) the shape's pose in the link frame.
        vertices: (n, 3) mesh vertices in the shape frame, m; None for a box.
        faces: (m, 3) mesh triangles; None for a box.
        half_extents: (3,) a box's half sizes, m; None for a mesh.
        rgba: colour, 0..1.
        source: the mesh file read ("" for a box).
    """

    link: str
    origin: NDArray[np.float64]
    vertices: NDArray[np.float64] | None
    faces: NDArray[np.int64] | None
    half_extents: NDArray[np.float64] | None
    rgba: tuple[float, float, float, float]
    source: str = ""


def _origin(element: ET.Element | None) -> NDArray[np.float64]:
    """The (4, 4) pose of a URDF ``<origin xyz rpy>`` (R = Rz(yaw) Ry(pitch) Rx(roll))."""
    pose = np.eye(4)
    if element is None:
        return pose
    from scipy.spatial.transform import Rotation

    rpy = [float(v) for v in element.get("rpy", "0 0 0").split()]
    pose[:3, :3] = Rotation.from_euler("xyz", rpy).as_matrix()  # extrinsic x, y, z
    pose[:3, 3] = [float(v) for v in element.get("xyz", "0 0 0").split()]
    return pose


def _load_mesh(filename: str, scale: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
    import trimesh

    mesh: Any = trimesh.load(filename, force="mesh")  # a Trimesh (merges duplicate vertices: smooth normals)
    return np.asarray(mesh.vertices, dtype=np.float64) * scale, np.asarray(mesh.faces, dtype=np.int64)


def _mesh_of(link: ET.Element, visual: ET.Element) -> tuple[str, NDArray[np.float64], NDArray[np.int64]]:
    """(file, vertices, faces) of a mesh visual; its collision mesh when the visual one cannot be read."""
    mesh = visual.find("geometry/mesh")
    assert mesh is not None
    scale = np.array([float(v) for v in mesh.get("scale", "1 1 1").split()])
    candidates = [mesh.get("filename", "")]
    candidates += [m.get("filename", "") for m in link.findall("collision/geometry/mesh")]
    errors = []
    for filename in candidates:
        if Path(filename).suffix.lower() == ".dae":
            try:
                import collada  # noqa: F401  (pycollada: trimesh's COLLADA reader)
            except ImportError:
                errors.append(f"{filename}: needs pycollada")
                continue
        try:
            vertices, faces = _load_mesh(filename, scale)
        except (ValueError, OSError, ImportError) as error:
            errors.append(f"{filename}: {error}")
            continue
        if filename != candidates[0]:
            log.debug("seqspa.viz: link %s drawn with its collision mesh %s", link.get("name"), filename)
        return filename, vertices, faces
    raise ValueError(f"seqspa.viz: no readable mesh for link {link.get('name')!r}: {'; '.join(errors)}")


def robot_visuals(urdf_path: str | Path) -> list[LinkVisual]:
    """The visual shapes (meshes and boxes) of every link of a URDF, in file order.

    Raises:
        ValueError: a mesh that cannot be read (neither the visual one nor a collision stand-in).
    """
    root = ET.parse(urdf_path).getroot()
    materials = {
        m.get("name"): m.find("color") for m in root.findall("material") if m.find("color") is not None
    }
    visuals = []
    for link in root.findall("link"):
        for visual in link.findall("visual"):
            rgba = _GREY
            material = visual.find("material")
            if material is not None:
                color = material.find("color")
                if color is None:
                    color = materials.get(material.get("name"))
                if color is not None:
                    r, g, b, a = (float(v) for v in color.get("rgba", "0.7 0.7 0.7 1").split())
                    rgba = (r, g, b, a)
            name, origin = str(link.get("name")), _origin(visual.find("origin"))
            box = visual.find("geometry/box")
            if box is not None:
                half = 0.5 * np.array([float(v) for v in box.get("size", "0 0 0").split()])
                visuals.append(LinkVisual(name, origin, None, None, half, rgba))
            elif visual.find("geometry/mesh") is not None:
                source, vertices, faces = _mesh_of(link, visual)
                visuals.append(LinkVisual(name, origin, vertices, faces, None, rgba, source))
    return visuals


def finger_offsets(urdf_path: str | Path, finger_joints: tuple[str, ...]) -> dict[str, NDArray[np.float64]]:
    """Each prismatic finger's child link -> its joint axis (3,) in the link frame: a recorded joint
    value s moves the link by (s - s_model) * axis from the model's pose (m)."""
    root = ET.parse(urdf_path).getroot()
    axes = {}
    for joint in root.findall("joint"):
        if joint.get("name") in finger_joints and joint.get("type") == "prismatic":
            child, axis = joint.find("child"), joint.find("axis")
            if child is not None:
                xyz = axis.get("xyz", "1 0 0") if axis is not None else "1 0 0"
                axes[str(child.get("link"))] = np.array([float(v) for v in xyz.split()])
    return axes


def link_poses(trace: EpisodeTrace, robot: Any, links: list[str]) -> dict[str, NDArray[np.float64]]:
    """Each link's world pose (n, 4, 4) at the trace's n samples: :meth:`seqspa.Robot.link_poses` of the
    measured joints, the fingers moved from the model's locked opening to the recorded one."""
    axes = finger_offsets(robot.urdf_path, tuple(robot.spec.finger_joints))
    locked = robot.spec.finger_opening_m / 2  # the model's finger joint value, m
    poses = {link: np.empty((len(trace.samples), 4, 4)) for link in links}
    for i, sample in enumerate(trace.samples):
        frames = robot.link_poses(sample.q)
        for link in links:
            pose = frames[link]
            if link in axes and sample.gripper_opening_m is not None:
                shift = np.eye(4)
                shift[:3, 3] = (sample.gripper_opening_m / 2 - locked) * axes[link]
                pose = pose @ shift
            poses[link][i] = pose
    return poses
