"""What a saved trace needs to redraw its world without the simulator: the "scene" block.

An :class:`~seqspa.framework.trace.EpisodeTrace` holds positions over time; a viewer also needs the
shapes: the target's mesh (in its object frame O), every obstacle box's half sizes and the
conveyor's boxes (the linear belt's slab, the turntable ring's segments or the wander table, as the
world builds them, :func:`seqspa.sim.conveyor.build_conveyor`). :func:`scene_of` takes them from an
:class:`~seqspa.sim.conditions.EpisodeSpec`; the mesh is embedded, so a trace file replays on a
machine where the object is not registered. Plain numbers only (JSON, no pickle). World frame =
UR5 ``base_link``, SI units, quaternions (x, y, z, w).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from seqspa.se3 import quaternion_xyzw, rot_y, rot_z
from seqspa.sim.conditions import EpisodeSpec

__all__ = ["SCENE_VERSION", "SceneBox", "TraceScene", "conveyor_boxes", "scene_of"]

SCENE_VERSION = 1  # the "scene" block's layout; a reader refuses other versions

_IDENTITY_XYZW = (0.0, 0.0, 0.0, 1.0)


@dataclass(frozen=True)
class SceneBox:
    """One box of the scene.

    Attributes:
        name: unique within its list (``static_0``, ``belt_0``, ``external_0``; ``conveyor_3``).
        kind: ``"static"``, ``"belt"``, ``"external"`` or ``"conveyor"``.
        half_extents: (3,) half sizes along the box axes, m.
        center: (3,) centre at t = 0, m (obstacles move: the trace has their positions over time).
        xyzw: (4,) orientation at t = 0, quaternion (x, y, z, w).
    """

    name: str
    kind: str
    half_extents: tuple[float, float, float]
    center: tuple[float, float, float]
    xyzw: tuple[float, float, float, float] = _IDENTITY_XYZW

    def to_dict(self) -> dict[str, Any]:
        """A JSON-ready dict."""
        return {
            "name": self.name,
            "kind": self.kind,
            "half_extents": list(self.half_extents),
            "center": list(self.center),
            "xyzw": list(self.xyzw),
        }

    @classmethod
    def from_dict(cls, data: Any, where: str) -> SceneBox:
        """The box of :meth:`to_dict`; ValueError naming ``where`` and the field when malformed."""
        return cls(
            name=str(_get(data, "name", where)),
            kind=str(_get(data, "kind", where)),
            half_extents=_floats(_get(data, "half_extents", where), 3, f"{where}.half_extents"),
            center=_floats(_get(data, "center", where), 3, f"{where}.center"),
            xyzw=_floats(_get(data, "xyzw", where), 4, f"{where}.xyzw"),
        )


@dataclass(frozen=True)
class TraceScene:
    """The episode and the shapes of its world (see the module docstring).

    Attributes:
        condition, object_name, seed: the episode (:func:`seqspa.sim.conditions.make_episode`).
        method: the method's name.
        path: ``"linear"``, ``"circular"`` or ``"wander"``.
        object_vertices: (n, 3) the target's mesh vertices in its object frame O, m.
        object_faces: (m, 3) its triangles (vertex indices).
        obstacles: the obstacle boxes (static, belt, external).
        conveyor: the conveyor's boxes (fixed in the world).
    """

    condition: int
    object_name: str
    seed: int
    method: str
    path: str
    object_vertices: NDArray[np.float64]
    object_faces: NDArray[np.int64]
    obstacles: tuple[SceneBox, ...]
    conveyor: tuple[SceneBox, ...]

    def to_dict(self) -> dict[str, Any]:
        """A JSON-ready dict (vertices rounded to 1 um)."""
        return {
            "version": SCENE_VERSION,
            "condition": self.condition,
            "object_name": self.object_name,
            "seed": self.seed,
            "method": self.method,
            "path": self.path,
            "object_mesh": {
                "vertices": np.round(self.object_vertices, 6).tolist(),
                "faces": self.object_faces.tolist(),
            },
            "obstacles": [box.to_dict() for box in self.obstacles],
            "conveyor": [box.to_dict() for box in self.conveyor],
        }

    @classmethod
    def from_dict(cls, data: Any) -> TraceScene:
        """The scene of :meth:`to_dict`.

        Raises:
            ValueError: another ``version``, or a missing or malformed field (named).
        """
        version = _get(data, "version", "scene")
        if version != SCENE_VERSION:
            raise ValueError(f"scene.version is {version!r}; this seqspa reads version {SCENE_VERSION}")
        mesh = _get(data, "object_mesh", "scene")
        vertices = np.asarray(_get(mesh, "vertices", "scene.object_mesh"), dtype=np.float64)
        faces = np.asarray(_get(mesh, "faces", "scene.object_mesh"), dtype=np.int64)
        if vertices.ndim != 2 or vertices.shape[1] != 3 or faces.ndim != 2 or faces.shape[1] != 3:
            raise ValueError(
                f"scene.object_mesh: vertices {vertices.shape} and faces {faces.shape} must be (n, 3)"
            )
        if faces.size and (faces.min() < 0 or faces.max() >= len(vertices)):
            raise ValueError(f"scene.object_mesh.faces index outside the {len(vertices)} vertices")
        return cls(
            condition=int(_get(data, "condition", "scene")),
            object_name=str(_get(data, "object_name", "scene")),
            seed=int(_get(data, "seed", "scene")),
            method=str(_get(data, "method", "scene")),
            path=str(_get(data, "path", "scene")),
            object_vertices=vertices,
            object_faces=faces,
            obstacles=tuple(
                SceneBox.from_dict(b, f"scene.obstacles[{i}]")
                for i, b in enumerate(_get(data, "obstacles", "scene"))
            ),
            conveyor=tuple(
                SceneBox.from_dict(b, f"scene.conveyor[{i}]")
                for i, b in enumerate(_get(data, "conveyor", "scene"))
            ),
        )


def scene_of(spec: EpisodeSpec, method: str) -> TraceScene:
    """The scene of an episode: its object's mesh (the registry's model), obstacles and conveyor."""
    from seqspa.object_registry import object_model

    model = object_model(spec.object_name)
    obstacles = []
    for o in spec.obstacles:
        rotation = rot_z(o.yaw) @ rot_y(o.pitch_rad)  # as the world builds it: R = Rz(yaw) Ry(pitch)
        obstacles.append(
            SceneBox(o.name, o.kind, _triple(o.half_extents), _triple(o.start), quaternion_xyzw(rotation))
        )
    return TraceScene(
        condition=spec.condition,
        object_name=spec.object_name,
        seed=spec.seed,
        method=method,
        path=spec.path,
        object_vertices=np.asarray(model.vertices, dtype=np.float64),
        object_faces=np.asarray(model.faces, dtype=np.int64),
        obstacles=tuple(obstacles),
        conveyor=conveyor_boxes(spec),
    )


def conveyor_boxes(spec: EpisodeSpec) -> tuple[SceneBox, ...]:
    """The conveyor's boxes as :func:`seqspa.sim.conveyor.build_conveyor` places them (top at the
    belt's surface): one slab (linear belt, wander table) or the turntable ring's segments."""
    from seqspa.sim.conveyor import BELT_THICKNESS_M, RING_SEGMENTS

    half_t = BELT_THICKNESS_M / 2
    half_width = spec.belt_width_m / 2
    if spec.path in ("linear", "wander"):
        centre_xy = (0.0, spec.belt_radius_m)
        if spec.wander is not None:
            centre_xy, _ = spec.wander.table()
        half = (spec.belt_length_m / 2, half_width, half_t)
        center: tuple[float, float, float] = (centre_xy[0], centre_xy[1], -half_t)
        xyzw = _IDENTITY_XYZW
        if spec.wander is None and not spec.belt_canonical:  # a user's belt: its pose
            pose = spec.belt
            center = _triple(pose.origin - half_t * pose.normal)
            xyzw = quaternion_xyzw(pose.rotation)
        return (SceneBox("conveyor_0", "conveyor", _triple(half), center, xyzw),)
    r = spec.belt_radius_m
    half_len = (r + half_width) * math.tan(math.pi / RING_SEGMENTS) * 1.02
    boxes = []
    for k in range(RING_SEGMENTS):
        angle = 2 * math.pi * k / RING_SEGMENTS
        boxes.append(
            SceneBox(
                f"conveyor_{k}",
                "conveyor",
                (half_len, half_width, half_t),
                (r * math.cos(angle), r * math.sin(angle), -half_t),
                quaternion_xyzw(rot_z(angle + math.pi / 2)),
            )
        )
    return tuple(boxes)


def _triple(values: Any) -> tuple[float, float, float]:
    x, y, z = (float(v) for v in np.asarray(values, dtype=np.float64).reshape(3))
    return x, y, z


def _get(data: Any, key: str, where: str) -> Any:
    if not isinstance(data, dict) or key not in data:
        raise ValueError(f"{where}.{key} is missing")
    return data[key]


def _floats(value: Any, n: int, where: str) -> Any:
    try:
        array = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise ValueError(f"{where} is not a list of numbers") from None
    if array.shape != (n,) or not np.all(np.isfinite(array)):
        raise ValueError(f"{where} must be {n} finite numbers, got {value!r}")
    return tuple(float(v) for v in array)
