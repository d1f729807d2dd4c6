"""Object models: the project's five generated YCB stand-ins, and any user mesh (OBJ/STL/PLY).

An :class:`ObjectModel` is a triangle mesh in its object frame O (METHOD.md section 0: origin at the
centre of the axis-aligned bounds, z up when the object stands upright), with its mass, centre of mass,
inertia, convex hull and minimum-volume box (OBB, the collision box of METHOD.md section 2.4).

Volume and inertia. Loading first merges coincident vertices (a repair: scanned OBJ files duplicate
vertices along texture seams, which alone makes them "not watertight"; the five real YCB meshes are
all closed after it). A mesh that is watertight then uses its own volume; any other mesh uses its
**convex hull**, which is always closed. The mass is spread uniformly over that solid;
``inertia_source`` and ``repair`` say what was done.

Collision shape. Physics and the open-gripper checks collide a convex object as its convex hull. A
concave one (a closed mesh filling under 75 % of its hull: a mug, a bowl) gets convex parts from
:mod:`seqspa.decomposition` (CoACD, cached by the mesh digest), so its inside, rim and handle exist;
``collision_parts`` holds them and ``decomposition`` the settings that made them.

Size and mass. A mesh whose largest extent is outside 1 cm..1 m is refused, naming the length unit
that would make it plausible (:mod:`seqspa.mesh_units`; ``check_size=False`` loads it anyway). An
object loaded without a mass gets a known object's (:mod:`seqspa.known_objects`, the YCB masses),
else the default density times its volume; ``mass_source`` (``"given"``, ``"known_objects"`` or
``"density"``) says which, and grasp databases record it.

The shipped models are generated (:mod:`seqspa.generated_objects`): the five YCB stand-ins of METHOD.md
section 2.4 and two concave objects, a mug and a bowl.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import logging
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike, NDArray

from seqspa.decomposition import (
    ConvexPart,
    DecompositionSettings,
    convex_parts,
    wants_parts,
    write_parts,
)
from seqspa.known_objects import KNOWN_MASSES_KG, default_mass
from seqspa.mesh_units import UNITS, check_object_size
from seqspa.robot_description import assets_dir

log = logging.getLogger("seqspa")

OBJECTS_RELPATH = "objects"
YCB_MASSES_KG = {
    name: KNOWN_MASSES_KG[ycb_id]
    for name, ycb_id in (
        ("mustard_bottle", "006_mustard_bottle"),
        ("bleach_cleanser", "021_bleach_cleanser"),
        ("potted_meat_can", "010_potted_meat_can"),
        ("sugar_box", "004_sugar_box"),
        ("tomato_soup_can", "005_tomato_soup_can"),
    )
}
"""YCB masses (Calli et al. 2015), kg, of the five objects Akinola et al. (and so seqspa) use."""
OBJECT_NAMES = tuple(YCB_MASSES_KG)
"""The five objects of the paper's tables (the default of every campaign)."""
CONCAVE_NAMES = ("mug", "bowl")
"""Two generated concave objects with the YCB mug's and bowl's sizes and masses (convex parts)."""
SHIPPED_NAMES = OBJECT_NAMES + CONCAVE_NAMES
"""Every object in ``assets/objects`` and ``assets/grasps``."""
GENERATOR_VERSION = 2
TIGHTER_BOX = 0.05
"""A minimum-volume box this much (of the volume) smaller than the axis-aligned one replaces it as the
target's planning box (:attr:`ObjectModel.planning_box`)."""


@dataclass(frozen=True)
class ObjectModel:
    """A rigid object: mesh, mass properties and collision proxies, all in the object frame O.

    Attributes:
        name: object name (file stem for user meshes).
        vertices: (n, 3) mesh vertices, m.
        faces: (m, 3) triangle vertex indices, counter-clockwise seen from outside.
        mass_kg: mass, kg.
        center_of_mass: (3,) centre of mass, m.
        inertia: (3, 3) inertia tensor about the centre of mass, object axes, kg m^2.
        inertia_source: ``"mesh"`` (watertight mesh) or ``"convex_hull"`` (anything else).
        watertight: whether the mesh is closed (after merging coincident vertices).
        repair: what loading changed: ``""`` or ``"merged coincident vertices"``.
        hull_vertices: (h, 3) convex hull vertices, m (the physics collision shape).
        hull_faces: (f, 3) convex hull triangles.
        obb_center: (3,) minimum-volume box centre, m.
        obb_rotation: (3, 3) its axes as columns.
        obb_half_extents: (3,) its half sizes, m.
        source: ``"generated"`` or the mesh file it was loaded from.
        mass_source: where ``mass_kg`` came from: ``"given"``, ``"known_objects"`` (a YCB mass) or
            ``"density"`` (the default density x the solid's volume).
        collision_parts: convex parts (vertices m, triangles) of a concave object; empty: the hull
            is the collision shape.
        decomposition: the settings the parts were made with (None: no parts).
    """

    name: str
    vertices: NDArray[np.float64]
    faces: NDArray[np.int64]
    mass_kg: float
    center_of_mass: NDArray[np.float64]
    inertia: NDArray[np.float64]
    inertia_source: str
    watertight: bool
    repair: str
    hull_vertices: NDArray[np.float64]
    hull_faces: NDArray[np.int64]
    obb_center: NDArray[np.float64]
    obb_rotation: NDArray[np.float64]
    obb_half_extents: NDArray[np.float64]
    source: str
    mass_source: str = "given"
    collision_parts: tuple[ConvexPart, ...] = ()
    decomposition: DecompositionSettings | None = None

    @property
    def fill(self) -> float | None:
        """The fraction of its convex hull the closed mesh fills (1: convex); None for an open mesh."""
        if not self.watertight:
            return None
        return float(abs(self.mesh().volume) / self.hull().volume)

    @property
    def planning_box(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """The box the planner and the loop's checks avoid as the target: (half sizes (3,) m, axes
        (3, 3) as columns, in O), about O's origin. The minimum-volume box when it is at least
        :data:`TIGHTER_BOX` smaller than the axis-aligned one (a scan turned in its own frame: the
        real YCB mustard bottle's is 15 % smaller), grown by its centre's offset; else the
        axis-aligned box (every shipped object)."""
        aligned = 0.5 * self.extents
        offset = np.abs(self.obb_rotation.T @ self.obb_center)
        half = self.obb_half_extents + offset
        if np.prod(half) < (1.0 - TIGHTER_BOX) * np.prod(aligned):
            return half, self.obb_rotation.copy()
        return aligned, np.eye(3)

    @property
    def extents(self) -> NDArray[np.float64]:
        """(3,) axis-aligned size, m."""
        return self.vertices.max(axis=0) - self.vertices.min(axis=0)

    @property
    def bottom_z(self) -> float:
        """Lowest mesh z in O, m: standing upright on a plane at height h, O is at z = h - bottom_z."""
        return float(self.vertices[:, 2].min())

    @property
    def digest(self) -> str:
        """sha256 (16 hex digits) of the mesh at 0.1 um resolution: identifies the geometry in databases."""
        data = (
            np.round(self.vertices * 1e7).astype(np.int64).tobytes() + self.faces.astype(np.int64).tobytes()
        )
        return hashlib.sha256(data).hexdigest()[:16]

    def mesh(self):
        """The mesh as a ``trimesh.Trimesh`` (not processed; shares no memory with this model)."""
        trimesh = import_trimesh()
        return trimesh.Trimesh(self.vertices.copy(), self.faces.copy(), process=False)

    def hull(self):
        """The convex hull as a ``trimesh.Trimesh``."""
        trimesh = import_trimesh()
        return trimesh.Trimesh(self.hull_vertices.copy(), self.hull_faces.copy(), process=False)


def import_trimesh():
    try:
        import trimesh
    except ImportError as error:  # pragma: no cover - a runtime dependency
        raise ImportError("seqspa.grasping needs trimesh: pip install trimesh") from error
    return trimesh


def object_from_mesh(
    vertices: ArrayLike,
    faces: ArrayLike,
    name: str,
    mass_kg: float | None = None,
    center: bool = True,
    source: str = "generated",
    check_size: bool = True,
    decomposition: DecompositionSettings | None = None,
) -> ObjectModel:
    """Build an :class:`ObjectModel` from raw triangles.

    Args:
        vertices: (n, 3) vertices, m.
        faces: (m, 3) vertex indices.
        name: object name.
        mass_kg: mass, kg (> 0); None: a known object's (by name), else the default density x volume.
        center: move the origin to the centre of the axis-aligned bounds (the object frame O).
        source: where the mesh came from (for metadata).
        check_size: refuse a largest extent outside 1 cm..1 m (see :mod:`seqspa.mesh_units`).
        decomposition: when and how a concave mesh is split into convex parts (default
            :class:`~seqspa.decomposition.DecompositionSettings`: below 75 % hull fill).

    Raises:
        ValueError: empty, non-finite or degenerate (flat, zero area or zero volume) meshes, an
            implausible size, bad mass.
    """
    trimesh = import_trimesh()
    v = np.asarray(vertices, dtype=np.float64).reshape(-1, 3) if np.size(vertices) else np.zeros((0, 3))
    f = np.asarray(faces, dtype=np.int64).reshape(-1, 3) if np.size(faces) else np.zeros((0, 3), np.int64)
    if len(v) == 0 or len(f) == 0:
        raise ValueError(f"object {name!r}: the mesh is empty ({len(v)} vertices, {len(f)} triangles)")
    if not np.all(np.isfinite(v)):
        raise ValueError(f"object {name!r}: the mesh has non-finite vertices")
    if f.min() < 0 or f.max() >= len(v):
        raise ValueError(f"object {name!r}: face indices out of range 0..{len(v) - 1}")
    if mass_kg is not None and not (math.isfinite(mass_kg) and mass_kg > 0.0):
        raise ValueError(f"object {name!r}: mass_kg must be a positive number, got {mass_kg}")
    watertight_as_given = bool(trimesh.Trimesh(v, f, process=False).is_watertight)
    mesh = trimesh.Trimesh(v, f, process=True)
    mesh.update_faces(mesh.nondegenerate_faces(height=1e-9))
    mesh.remove_unreferenced_vertices()
    extents = mesh.extents if len(mesh.faces) else np.zeros(3)
    if len(mesh.faces) == 0 or mesh.area <= 1e-10 or float(np.min(extents)) < 1e-3:
        raise ValueError(
            f"object {name!r}: degenerate mesh (area {mesh.area:.3g} m^2, extents "
            f"{np.round(extents, 5).tolist()} m; every side must be >= 1 mm)"
        )
    if check_size:
        check_object_size(name, float(np.max(extents)))
    if center:
        mesh.apply_translation(-0.5 * (mesh.bounds[0] + mesh.bounds[1]))
    watertight = bool(mesh.is_watertight)
    if mesh.volume < 0:  # inward winding (for an open mesh: mostly inward) -> flip to outward normals
        mesh.invert()
    hull = mesh.convex_hull
    if not hull.is_volume or hull.volume <= 1e-9:
        raise ValueError(f"object {name!r}: degenerate mesh (convex hull volume {hull.volume:.3g} m^3)")
    solid = mesh if (watertight and mesh.is_volume and mesh.volume > 1e-9) else hull
    mass_source = "given"
    if mass_kg is None:
        mass_kg, mass_source = default_mass(name, float(solid.volume))
        log.info("object %r: mass %.4g kg (%s)", name, mass_kg, mass_source)
    density = mass_kg / solid.volume
    com = np.asarray(solid.center_mass, dtype=np.float64)
    inertia = np.asarray(solid.moment_inertia, dtype=np.float64) * density  # about the centre of mass
    to_obb, obb_extents = trimesh.bounds.oriented_bounds(hull)
    obb_pose = np.linalg.inv(to_obb)
    model = ObjectModel(
        name=name,
        vertices=np.asarray(mesh.vertices, dtype=np.float64),
        faces=np.asarray(mesh.faces, dtype=np.int64),
        mass_kg=float(mass_kg),
        center_of_mass=com,
        inertia=0.5 * (inertia + inertia.T),
        inertia_source="mesh" if solid is mesh else "convex_hull",
        watertight=watertight,
        repair="merged coincident vertices" if watertight and not watertight_as_given else "",
        hull_vertices=np.asarray(hull.vertices, dtype=np.float64),
        hull_faces=np.asarray(hull.faces, dtype=np.int64),
        obb_center=obb_pose[:3, 3].copy(),
        obb_rotation=obb_pose[:3, :3].copy(),
        obb_half_extents=0.5 * np.asarray(obb_extents, dtype=np.float64),
        source=source,
        mass_source=mass_source,
    )
    decomposition = decomposition or DecompositionSettings()
    if not wants_parts(model.fill, decomposition):
        return model
    parts = convex_parts(model.vertices, model.faces, model.digest, decomposition)
    log.info("object %r: %d convex parts (fill %s)", name, len(parts), model.fill)
    return dataclasses.replace(model, collision_parts=parts, decomposition=decomposition)


def mesh_object_name(path: str | Path) -> str:
    """The object name of a mesh file: its stem, or its folder's name for the generic stems of
    downloaded scans (``textured``, ``nontextured``, ``model``, ``mesh``; ``google_16k``'s parent)."""
    path = Path(path)
    name = path.stem
    if name in ("textured", "nontextured", "model", "mesh") and path.parent.name:
        name = path.parent.name if path.parent.name != "google_16k" else path.parent.parent.name
    return name


def load_mesh(
    path: str | Path,
    units: str = "m",
    mass_kg: float | None = None,
    name: str | None = None,
    center: bool = True,
    check_size: bool = True,
    decomposition: DecompositionSettings | None = None,
) -> ObjectModel:
    """Load a user mesh file (OBJ, STL, PLY, ... anything trimesh reads) as an :class:`ObjectModel`.

    Args:
        path: the mesh file; it must stand upright with z up.
        units: the file's length unit, a key of :data:`~seqspa.mesh_units.UNITS` (``"m"``, ``"cm"``,
            ``"mm"``, ``"in"``).
        mass_kg: mass, kg; default a known object's (:mod:`seqspa.known_objects`: the YCB masses, by
            name), else the default density x volume (``mass_source`` says which).
        name: object name; default the file stem (``textured``/``nontextured``: the parent folder).
        center: put the origin at the centre of the bounds.
        check_size: refuse a largest extent outside 1 cm..1 m, naming the likely unit.
        decomposition: convex parts of a concave mesh (see :func:`object_from_mesh`).

    Raises:
        FileNotFoundError: no such file. ValueError: bad units, an implausible size, empty/degenerate
            mesh, bad mass.
    """
    trimesh = import_trimesh()
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"mesh file {path} does not exist")
    if units not in UNITS:
        raise ValueError(f"units must be one of {sorted(UNITS)}, got {units!r}")
    if name is None:
        name = mesh_object_name(path)
    try:
        loaded = trimesh.load(str(path), force="mesh", process=False)
    except Exception as error:  # trimesh raises many types on unreadable files
        raise ValueError(f"mesh file {path} could not be read: {error}") from error
    vertices = np.asarray(getattr(loaded, "vertices", np.zeros((0, 3))), dtype=np.float64)
    faces = np.asarray(getattr(loaded, "faces", np.zeros((0, 3))), dtype=np.int64)
    used = np.unique(faces) if faces.size and faces.min() >= 0 and faces.max() < len(vertices) else None
    if check_size and used is not None and len(used):
        span = vertices[used].max(axis=0) - vertices[used].min(axis=0)
        if np.all(np.isfinite(span)):
            check_object_size(name, float(span.max()) * UNITS[units], units)
    return object_from_mesh(
        vertices * UNITS[units], faces, name, mass_kg, center, str(path), False, decomposition
    )


def write_object(obj: ObjectModel, folder: str | Path, description: str = "") -> dict[str, Path]:
    """Write ``<name>.obj`` (m), ``<name>.json`` (mass, properties) and ``<name>.urdf`` into ``folder``,
    and for a concave object ``<name>.collision.obj``, its convex parts (the URDF's collision mesh).

    Returns:
        the written paths by kind (``obj``, ``json``, ``urdf``, and ``collision``).
    """
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    paths = {kind: folder / f"{obj.name}.{kind}" for kind in ("obj", "json", "urdf")}
    lines = [
        f"# seqspa object {obj.name}: {description or obj.source}; metres, z up, origin at bounds centre"
    ]
    lines += [f"v {x:.6f} {y:.6f} {z:.6f}" for x, y, z in obj.vertices]
    lines += [f"f {a + 1} {b + 1} {c + 1}" for a, b, c in obj.faces]
    paths["obj"].write_text("\n".join(lines) + "\n")
    collision = paths["obj"]
    if obj.collision_parts:
        collision = paths["collision"] = folder / f"{obj.name}.collision.obj"
        write_parts(obj.collision_parts, collision, f"seqspa object {obj.name}: convex parts, metres")
    info = {
        "name": obj.name,
        "mesh": paths["obj"].name,
        "units": "m",
        "mass_kg": obj.mass_kg,
        "center_of_mass_m": np.round(obj.center_of_mass, 6).tolist(),
        "inertia_kg_m2": np.round(obj.inertia, 9).tolist(),
        "inertia_source": obj.inertia_source,
        "extents_m": np.round(obj.extents, 6).tolist(),
        "collision": collision_summary(obj),
        "description": description,
        "generator": f"seqspa.grasping.objects v{GENERATOR_VERSION}",
    }
    paths["json"].write_text(json.dumps(info, indent=2) + "\n")
    i = obj.inertia
    com = obj.center_of_mass
    shape = f"its {len(obj.collision_parts)} convex parts" if obj.collision_parts else "its convex hull"
    paths["urdf"].write_text(
        f"""<?xml version="1.0"?>
<!-- seqspa object {obj.name} (generated by seqspa.grasping.objects); pybullet collides {shape} -->
<robot name="{obj.name}">
  <link name="{obj.name}">
    <inertial>
      <origin xyz="{com[0]:.6f} {com[1]:.6f} {com[2]:.6f}" rpy="0 0 0"/>
      <mass value="{obj.mass_kg:.6f}"/>
      <inertia ixx="{i[0, 0]:.9g}" ixy="{i[0, 1]:.9g}" ixz="{i[0, 2]:.9g}"
               iyy="{i[1, 1]:.9g}" iyz="{i[1, 2]:.9g}" izz="{i[2, 2]:.9g}"/>
    </inertial>
    <visual><geometry><mesh filename="{paths["obj"].name}"/></geometry></visual>
    <collision><geometry><mesh filename="{collision.name}"/></geometry></collision>
  </link>
</robot>
"""
    )
    return paths


def collision_summary(obj: ObjectModel) -> dict[str, object]:
    """What an object is collided as (for metadata): ``{"shape": "convex_hull"}`` or its parts' count,
    the decomposition settings and the hull fill."""
    if not obj.collision_parts:
        return {"shape": "convex_hull"}
    fill = obj.fill
    return {
        "shape": "convex_parts",
        "parts": len(obj.collision_parts),
        "fill": None if fill is None else round(fill, 4),
        "decomposition": obj.decomposition.to_json() if obj.decomposition else None,
    }


def objects_dir() -> Path:
    """The shipped ``assets/objects`` folder."""
    return assets_dir() / OBJECTS_RELPATH


def load_object(
    name_or_path: str | Path,
    units: str = "m",
    mass_kg: float | None = None,
    check_size: bool = True,
    decompose: str | None = None,
) -> ObjectModel:
    """An object by name (a shipped one or any registered through :mod:`seqspa.object_registry`), else
    a mesh file path.

    Args: as :func:`load_mesh` (``units`` and ``check_size`` apply to mesh files; a registered object
        has its own); ``mass_kg`` replaces the object's mass; ``decompose`` (``"auto"``,
        ``"always"``, ``"never"``; None: the entry's, else ``"auto"``) its convex-parts mode.

    Raises:
        ValueError / FileNotFoundError: unknown name, missing file, or a bad mesh.
    """
    from seqspa.object_entry import is_object_name, load_entry_model
    from seqspa.object_registry import object_entry

    text = str(name_or_path)
    if is_object_name(text) and not Path(text).is_file():
        entry = object_entry(text)
        if mass_kg is not None:  # a given mass (mass_source "given", also for a shipped object)
            entry = dataclasses.replace(entry, mass_kg=mass_kg, source=f"{entry.source}, mass given")
        if decompose is not None:
            entry = dataclasses.replace(entry, decompose=decompose)
        return load_entry_model(entry)
    path = Path(text)
    if not path.is_file():
        raise FileNotFoundError(f"{text!r} is neither an object name nor a mesh file")
    settings = DecompositionSettings(mode=decompose or "auto")
    return load_mesh(path, units=units, mass_kg=mass_kg, check_size=check_size, decomposition=settings)
