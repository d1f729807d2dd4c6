"""The parallel-jaw gripper as the grasping modules see it: its boxes, opening and identity.

Everything is read from the project's gripper URDF (``assets/grippers/parallel_2f85.urdf``), so the
sampler's collision check, the physics test and the online filter use one geometry. Boxes are given in
the TCP frame G (METHOD.md section 0: z_G approach, y_G closing axis, origin between the pads).

The fingers are prismatic (not the 2F-85's four-bar linkage), so the pad centres do not move along z_G
when the jaw opens: the shift delta(l) of METHOD.md section 4 is exactly 0 for every opening l.
"""

from __future__ import annotations

import hashlib
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from seqspa.robot_description import GRIPPER_URDF_RELPATH, assets_dir

WRIST_BOX_SIZE_M = (0.09, 0.09, 0.20)
"""The box behind the flange standing in for wrist_1..3 (METHOD.md section 5), x, y, z in m."""


@dataclass(frozen=True)
class GripperModel:
    """Geometry of the floating parallel-jaw gripper, in its TCP frame G.

    Attributes:
        name: the URDF robot name (stored in grasp databases and checked on load).
        urdf_path: the gripper URDF.
        digest: sha256 (first 16 hex digits) of the name and every number below (not of the file
            text, so comments may change); a database built for another gripper is refused.
        tcp_in_palm: (3,) position of G in the palm (flange) frame, m; the axes coincide.
        palm_center: (3,) palm box centre in G, m.
        palm_half: (3,) palm box half extents, m.
        finger_center_closed: (3,) left finger box centre in G at joint value s = 0, m (the right
            finger mirrors it in y).
        finger_half: (3,) finger box half extents, m.
        finger_joints: (left, right) prismatic joint names; left moves along +y_G, right along -y_G.
        max_stroke_m: joint upper limit s_max, m (opening = 2 s).
        finger_force_n: joint effort limit, N.
        finger_speed_m_s: joint velocity limit, m/s.
        pad_width_m: w, the pad width along x_G, m (the fixed "width" of the 4-number grasp).
    """

    name: str
    urdf_path: Path
    digest: str
    tcp_in_palm: NDArray[np.float64]
    palm_center: NDArray[np.float64]
    palm_half: NDArray[np.float64]
    finger_center_closed: NDArray[np.float64]
    finger_half: NDArray[np.float64]
    finger_joints: tuple[str, str]
    max_stroke_m: float
    finger_force_n: float
    finger_speed_m_s: float
    pad_width_m: float

    @property
    def max_opening_m(self) -> float:
        """Largest opening between the pads, m (2 s_max)."""
        return 2.0 * self.max_stroke_m

    def opening_shift(self, opening_m: float | NDArray[np.float64]) -> float | NDArray[np.float64]:
        """delta(l) of METHOD.md section 4: shift of the pad centres along z_G when opening from l, m.

        Prismatic fingers: always 0.
        """
        return np.zeros_like(opening_m) if isinstance(opening_m, np.ndarray) else 0.0

    def boxes(self, stroke_m: float, wrist: bool = False) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Collision boxes in G at finger joint value ``stroke_m`` (m): palm, left finger, right finger.

        Args:
            stroke_m: joint value s of each finger, m (s_max = fully open).
            wrist: also return the wrist stand-in box (METHOD.md section 5) behind the flange.

        Returns:
            (centers (n, 3) m, half extents (n, 3) m), axes aligned with G; n = 3, or 4 with the wrist.
        """
        left = self.finger_center_closed + np.array([0.0, stroke_m, 0.0])
        right = left * np.array([1.0, -1.0, 1.0])
        centers = [self.palm_center, left, right]
        halves = [self.palm_half, self.finger_half, self.finger_half]
        if wrist:
            half = 0.5 * np.asarray(WRIST_BOX_SIZE_M)
            centers.append(np.array([0.0, 0.0, -self.tcp_in_palm[2] - half[2]]))
            halves.append(half)
        return np.array(centers), np.array(halves)


def _floats(text: str | None, count: int = 3) -> NDArray[np.float64]:
    values = np.array([float(v) for v in (text or "").split()]) if text else np.zeros(count)
    if values.shape != (count,):
        raise ValueError(f"expected {count} numbers, got {text!r}")
    return values


def _child(element: ET.Element, path: str) -> ET.Element:
    """The sub-element at ``path``; ValueError naming it when the URDF lacks it."""
    found = element.find(path)
    if found is None:
        raise ValueError(f"gripper URDF: <{element.tag} name={element.get('name')!r}> has no <{path}>")
    return found


def _attribute(element: ET.Element, name: str) -> str:
    """The attribute ``name``; ValueError naming it when the URDF lacks it."""
    value = element.get(name)
    if value is None:
        raise ValueError(f"gripper URDF: <{element.tag} name={element.get('name')!r}> has no {name}=")
    return value


def _collision_box(link: ET.Element) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    collision = link.find("collision")
    box = None if collision is None else collision.find("geometry/box")
    if collision is None or box is None:
        raise ValueError(f"gripper link {link.get('name')!r} needs one <collision> box")
    origin = collision.find("origin")
    rpy = _floats(origin.get("rpy") if origin is not None else None)
    if np.any(np.abs(rpy) > 1e-12):
        raise ValueError(f"gripper link {link.get('name')!r}: rotated collision boxes are not supported")
    center = _floats(origin.get("xyz") if origin is not None else None)
    return center, 0.5 * _floats(box.get("size"))


def load_gripper(urdf_path: str | Path | None = None) -> GripperModel:
    """Read a parallel-jaw gripper URDF laid out like ``assets/grippers/parallel_2f85.urdf``.

    Expected: one root (palm) link with a box collision, two prismatic finger joints along +y and -y
    with box collisions, and a fixed ``gripper_tcp`` frame.

    Raises:
        ValueError: when the file does not have that layout.
    """
    path = Path(urdf_path) if urdf_path is not None else assets_dir() / GRIPPER_URDF_RELPATH
    return _load_gripper_cached(str(path.resolve()))


@lru_cache(maxsize=8)
def _load_gripper_cached(path_text: str) -> GripperModel:
    path = Path(path_text)
    text = path.read_text()
    root = ET.fromstring(text)
    links = {link.get("name"): link for link in root.findall("link")}
    joints = {joint.get("name"): joint for joint in root.findall("joint")}
    children = {_attribute(_child(joint, "child"), "link") for joint in joints.values()}
    roots = [name for name in links if name not in children]
    if len(roots) != 1:
        raise ValueError(f"gripper URDF {path}: expected one root link, found {roots}")
    palm_center, palm_half = _collision_box(links[roots[0]])

    tcp = [j for j in joints.values() if _attribute(_child(j, "child"), "link").endswith("tcp")]
    if len(tcp) != 1 or tcp[0].get("type") != "fixed":
        raise ValueError(f"gripper URDF {path}: expected one fixed joint to a '*tcp' link")
    tcp_origin = tcp[0].find("origin")
    tcp_in_palm = _floats(tcp_origin.get("xyz") if tcp_origin is not None else None)

    prismatic = [j for j in joints.values() if j.get("type") == "prismatic"]
    by_axis: dict[float, ET.Element] = {}
    for joint in prismatic:
        axis = _floats(_attribute(_child(joint, "axis"), "xyz"))
        if not np.allclose(np.abs(axis), (0.0, 1.0, 0.0)):
            raise ValueError(f"gripper URDF {path}: finger joint {joint.get('name')!r} must move along y")
        by_axis[float(axis[1])] = joint
    if set(by_axis) != {1.0, -1.0}:
        raise ValueError(f"gripper URDF {path}: expected two prismatic fingers, along +y and -y")
    left, right = by_axis[1.0], by_axis[-1.0]
    limit = _child(left, "limit")
    finger_center, finger_half = _collision_box(links[_attribute(_child(left, "child"), "link")])
    finger_origin = left.find("origin")
    finger_center = finger_center + _floats(finger_origin.get("xyz") if finger_origin is not None else None)
    name = str(root.get("name"))
    numbers = np.concatenate(
        [tcp_in_palm, palm_center, palm_half, finger_center, finger_half, [float(_attribute(limit, "upper"))]]
    )
    fingerprint = name + ":" + ",".join(f"{v:.6f}" for v in numbers)
    return GripperModel(
        name=name,
        urdf_path=path,
        digest=hashlib.sha256(fingerprint.encode()).hexdigest()[:16],
        tcp_in_palm=tcp_in_palm,
        palm_center=palm_center - tcp_in_palm,
        palm_half=palm_half,
        finger_center_closed=finger_center - tcp_in_palm,
        finger_half=finger_half,
        finger_joints=(str(left.get("name")), str(right.get("name"))),
        max_stroke_m=float(_attribute(limit, "upper")),
        finger_force_n=float(_attribute(limit, "effort")),
        finger_speed_m_s=float(_attribute(limit, "velocity")),
        pad_width_m=2.0 * float(finger_half[0]),
    )
