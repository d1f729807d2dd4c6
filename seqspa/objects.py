"""Object models: the project's five generated YCB stand-ins, and any user mesh (OBJ/STL/PLY).

An :class:`ObjectModel` is a triangle mesh in its object frame O (METHOD.md section 0: origin at the
centre of the axis-aligned bounds, z up when the object stands upright), with its mass, centre of mass,
inertia, convex hull and minimum-volume box (OBB, the collision box of METHOD.md section 2.4).

Volume and inertia. Loading first merges coincident vertices (a repair: scanned OBJ files duplicate
vertices along texture seams, which alone makes them "not watertight"; the five real YCB meshes are
all closed after it). A mesh that is watertight then uses its own volume; any other mesh uses its
**convex hull**, which is always closed. The mass is spread uniformly over that solid;
``inertia_source`` and ``repair`` say what was done. Physics uses
the convex hull as the collision shape in every case (pybullet's dynamic meshes are convex).

Size and mass. A mesh whose largest extent is outside 1 cm..1 m is refused, naming the length unit
that would make it plausible (:mod:`seqspa.mesh_units`; ``check_size=False`` loads it anyway). An
object loaded without a mass gets a known object's (:mod:`seqspa.known_objects`, the YCB masses),
else the default density times its volume; ``mass_source`` (``"given"``, ``"known_objects"`` or
``"density"``) says which, and grasp databases record it.

The generated models (:func:`generate_object`) are lofted rounded cross-sections with the YCB
dimensions of METHOD.md section 2.4 and the YCB masses. ``python -m seqspa.objects --write
assets/objects`` writes them (OBJ + JSON with the mass + URDF), which is how ``assets/objects/`` was made.
"""

from __future__ import annotations

import argparse
import dataclasses
import hashlib
import json
import logging
import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike, NDArray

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
GENERATOR_VERSION = 1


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
        trimesh = _import_trimesh()
        return trimesh.Trimesh(self.vertices.copy(), self.faces.copy(), process=False)

    def hull(self):
        """The convex hull as a ``trimesh.Trimesh``."""
        trimesh = _import_trimesh()
        return trimesh.Trimesh(self.hull_vertices.copy(), self.hull_faces.copy(), process=False)


def _import_trimesh():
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

    Raises:
        ValueError: empty, non-finite or degenerate (flat, zero area or zero volume) meshes, an
            implausible size, bad mass.
    """
    trimesh = _import_trimesh()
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
    return ObjectModel(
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

    Raises:
        FileNotFoundError: no such file. ValueError: bad units, an implausible size, empty/degenerate
            mesh, bad mass.
    """
    trimesh = _import_trimesh()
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
        vertices * UNITS[units], faces, name, mass_kg, center, str(path), check_size=False
    )


# ------------------------------------------------------------------------------------------------
# Generated models


def _superellipse_ring(a: float, b: float, exponent: float, segments: int) -> NDArray[np.float64]:
    t = np.linspace(0.0, 2.0 * np.pi, segments, endpoint=False)
    c, s = np.cos(t), np.sin(t)
    power = 2.0 / exponent
    return np.stack([a * np.sign(c) * np.abs(c) ** power, b * np.sign(s) * np.abs(s) ** power], axis=1)


def loft(
    rings: Sequence[tuple[float, float, float]], exponent: float, segments: int = 48
) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
    """A closed, watertight solid of stacked superellipse cross-sections.

    Args:
        rings: (z m, half width a along x m, half depth b along y m), bottom to top, z increasing.
        exponent: superellipse exponent (2: ellipse; larger: squarer, rounded corners).
        segments: vertices per ring.

    Returns:
        (vertices (n, 3) m, faces (m, 3)), outward winding.
    """
    if len(rings) < 2:
        raise ValueError("loft needs at least two rings")
    zs = [r[0] for r in rings]
    if any(z1 <= z0 for z0, z1 in zip(zs, zs[1:], strict=False)):
        raise ValueError("loft rings must have increasing z")
    vertices = []
    for z, a, b in rings:
        ring = _superellipse_ring(a, b, exponent, segments)
        vertices.append(np.column_stack([ring, np.full(segments, z)]))
    vertices.append(np.array([[0.0, 0.0, zs[0]], [0.0, 0.0, zs[-1]]]))
    v = np.vstack(vertices)
    faces = []
    n = segments
    for i in range(len(rings) - 1):
        for j in range(n):
            a0, a1 = i * n + j, i * n + (j + 1) % n
            b0, b1 = a0 + n, a1 + n
            faces += [(a0, a1, b1), (a0, b1, b0)]
    bottom, top = len(rings) * n, len(rings) * n + 1
    last = (len(rings) - 1) * n
    for j in range(n):
        faces.append((bottom, (j + 1) % n, j))
        faces.append((top, last + j, last + (j + 1) % n))
    return v, np.asarray(faces, dtype=np.int64)


def _bevelled(z0: float, z1: float, a: float, b: float, bevel: float) -> list[tuple[float, float, float]]:
    """Rings of a straight prism from z0 to z1 with a chamfer of ``bevel`` m at both ends."""
    k = 1.0 - bevel / min(a, b)
    return [(z0, a * k, b * k), (z0 + bevel, a, b), (z1 - bevel, a, b), (z1, a * k, b * k)]


def _generated_shape(name: str) -> tuple[NDArray[np.float64], NDArray[np.int64], str]:
    """(vertices, faces, description) of a generated object, bottom at z = 0 (recentred later)."""
    trimesh = _import_trimesh()
    if name == "sugar_box":  # 0.038 x 0.089 x 0.175 m box
        box = trimesh.creation.box(extents=(0.038, 0.089, 0.175))
        box.apply_translation((0.0, 0.0, 0.0875))
        return np.asarray(box.vertices), np.asarray(box.faces), "box 0.038 x 0.089 x 0.175 m"
    if name == "tomato_soup_can":  # cylinder 0.066 x 0.101 m, 2 mm chamfered rims
        v, f = loft(_bevelled(0.0, 0.101, 0.033, 0.033, 0.002), exponent=2.0, segments=64)
        return v, f, "cylinder diameter 0.066 x 0.101 m, chamfered rims"
    if name == "potted_meat_can":  # rounded rectangle 0.050 x 0.097, height 0.082 m
        v, f = loft(_bevelled(0.0, 0.082, 0.025, 0.0485, 0.002), exponent=6.0, segments=64)
        return v, f, "rounded box 0.050 x 0.097 x 0.082 m"
    if name == "mustard_bottle":  # oval body 0.050 x 0.085, shoulder, cap; 0.175 m tall
        rings = _bevelled(0.0, 0.128, 0.025, 0.0425, 0.003)[:-1] + [
            (0.140, 0.022, 0.036),
            (0.150, 0.016, 0.024),
            (0.155, 0.012, 0.013),
            (0.172, 0.012, 0.012),
            (0.175, 0.009, 0.009),
        ]
        v, f = loft(rings, exponent=3.0, segments=64)
        return v, f, "oval bottle 0.050 x 0.085 x 0.175 m with shoulder and cap"
    if name == "bleach_cleanser":  # rounded body 0.065 x 0.098, shoulder, cap; 0.250 m tall
        rings = _bevelled(0.0, 0.190, 0.0325, 0.049, 0.003)[:-1] + [
            (0.205, 0.028, 0.038),
            (0.218, 0.020, 0.024),
            (0.224, 0.017, 0.017),
            (0.247, 0.017, 0.017),
            (0.250, 0.014, 0.014),
        ]
        v, f = loft(rings, exponent=4.0, segments=64)
        return v, f, "rounded bottle 0.065 x 0.098 x 0.250 m with shoulder and cap"
    raise ValueError(f"no generated model named {name!r}; known: {OBJECT_NAMES}")


def generate_object(name: str) -> ObjectModel:
    """The project's generated stand-in for a YCB object (METHOD.md section 2.4 sizes, YCB mass)."""
    v, f, _ = _generated_shape(name)
    return object_from_mesh(v, f, name, None, center=True, source="generated")


def write_object(obj: ObjectModel, folder: str | Path, description: str = "") -> dict[str, Path]:
    """Write ``<name>.obj`` (m), ``<name>.json`` (mass, properties) and ``<name>.urdf`` into ``folder``.

    Returns:
        the written paths by kind (``obj``, ``json``, ``urdf``).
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
    info = {
        "name": obj.name,
        "mesh": paths["obj"].name,
        "units": "m",
        "mass_kg": obj.mass_kg,
        "center_of_mass_m": np.round(obj.center_of_mass, 6).tolist(),
        "inertia_kg_m2": np.round(obj.inertia, 9).tolist(),
        "inertia_source": obj.inertia_source,
        "extents_m": np.round(obj.extents, 6).tolist(),
        "description": description,
        "generator": f"seqspa.grasping.objects v{GENERATOR_VERSION}",
    }
    paths["json"].write_text(json.dumps(info, indent=2) + "\n")
    i = obj.inertia
    com = obj.center_of_mass
    paths["urdf"].write_text(
        f"""<?xml version="1.0"?>
<!-- seqspa object {obj.name} (generated by seqspa.grasping.objects); pybullet collides its convex hull -->
<robot name="{obj.name}">
  <link name="{obj.name}">
    <inertial>
      <origin xyz="{com[0]:.6f} {com[1]:.6f} {com[2]:.6f}" rpy="0 0 0"/>
      <mass value="{obj.mass_kg:.6f}"/>
      <inertia ixx="{i[0, 0]:.9g}" ixy="{i[0, 1]:.9g}" ixz="{i[0, 2]:.9g}"
               iyy="{i[1, 1]:.9g}" iyz="{i[1, 2]:.9g}" izz="{i[2, 2]:.9g}"/>
    </inertial>
    <visual><geometry><mesh filename="{paths["obj"].name}"/></geometry></visual>
    <collision><geometry><mesh filename="{paths["obj"].name}"/></geometry></collision>
  </link>
</robot>
"""
    )
    return paths


def objects_dir() -> Path:
    """The shipped ``assets/objects`` folder."""
    return assets_dir() / OBJECTS_RELPATH


def load_object(
    name_or_path: str | Path, units: str = "m", mass_kg: float | None = None, check_size: bool = True
) -> ObjectModel:
    """An object by name (a shipped one or any registered through :mod:`seqspa.object_registry`), else
    a mesh file path.

    Args: as :func:`load_mesh` (``units`` and ``check_size`` apply to mesh files; a registered object
        has its own); ``mass_kg`` replaces the object's mass.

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
        return load_entry_model(entry)
    path = Path(text)
    if not path.is_file():
        raise FileNotFoundError(f"{text!r} is neither an object name nor a mesh file")
    return load_mesh(path, units=units, mass_kg=mass_kg, check_size=check_size)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description="Write the project's generated object models.")
    parser.add_argument("--write", type=Path, required=True, help="output folder (e.g. assets/objects)")
    parser.add_argument("names", nargs="*", default=list(OBJECT_NAMES), help="objects (default: all five)")
    args = parser.parse_args(argv)
    for name in args.names:
        _, _, description = _generated_shape(name)
        paths = write_object(generate_object(name), args.write, description)
        print(paths["obj"])
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
