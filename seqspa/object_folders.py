"""The layout of a folder of user objects, read into :class:`~seqspa.object_entry.ObjectEntry`\\ s.

``seqspa grasps build DIR/<name>.obj --out DIR`` makes such a folder (the database and the JSON)::

    DIR/<name>.grasps.npz  the grasp database: this file makes <name> an object
    DIR/<name>.obj         the mesh (or .stl .ply .off .glb .gltf), unless <name>.json names another
    DIR/<name>.json        optional: "mesh" (a path, relative to DIR), "units" ("m", "cm", "mm",
                           "in"), "mass_kg", "friction" (the target's lateral friction in episodes),
                           "urdf" (a path), "any_size" (true: no 1 cm..1 m size check),
                           "decompose" ("auto", "always", "never": convex parts for physics)
    DIR/<name>.urdf        optional: the physics model; without it one is generated from the
                           mesh (its hull, or a concave mesh's convex parts)

The build writes ``<name>.json`` with the mesh, units and mass it used (the estimated mass too), so the
episodes simulate the object the grasps were tested on; keys it does not write (friction, urdf) are
kept when it rebuilds. Unknown keys are errors (a typo must not pass silently).
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from seqspa.object_entry import GRASPS_SUFFIX, ObjectEntry, ObjectRegistryError, build_hint, checked_entry
from seqspa.objects import ObjectModel, mesh_object_name

__all__ = [
    "DESCRIPTION_KEYS",
    "MESH_SUFFIXES",
    "folder_entry",
    "folder_meshes",
    "folder_names",
    "path_entry",
    "scan_folder",
    "write_description",
]

MESH_SUFFIXES = (".obj", ".stl", ".ply", ".off", ".glb", ".gltf")
"""Mesh files a folder scan recognises (``<name>.json`` may name any file trimesh reads)."""
DESCRIPTION_KEYS = ("name", "mesh", "units", "mass_kg", "friction", "urdf", "any_size", "decompose")
"""Keys of ``<name>.json`` the registry reads."""
INFORMATIONAL_KEYS = (
    "mass_source",
    "center_of_mass_m",
    "inertia_kg_m2",
    "inertia_source",
    "extents_m",
    "collision",
    "description",
    "generator",
)
"""Keys of ``<name>.json`` it accepts and ignores (written by the build and by ``write_object``)."""


def _read_description(path: Path, name: str) -> dict[str, Any]:
    """The keys of ``<name>.json`` (empty when there is none), checked."""
    if not path.is_file():
        return {}
    try:
        info = json.loads(path.read_text())
    except (UnicodeDecodeError, json.JSONDecodeError) as error:
        raise ObjectRegistryError(f"{path}: not JSON ({error})") from None
    if not isinstance(info, dict):
        raise ObjectRegistryError(f"{path}: expected a JSON object")
    unknown = sorted(set(info) - set(DESCRIPTION_KEYS) - set(INFORMATIONAL_KEYS))
    if unknown:
        raise ObjectRegistryError(f"{path}: unknown keys {unknown} (known: {', '.join(DESCRIPTION_KEYS)})")
    if info.get("name", name) != name:
        raise ObjectRegistryError(f"{path}: names object {info['name']!r}, but its file names {name!r}")
    for key in ("mesh", "urdf", "units", "decompose"):
        if key in info and not isinstance(info[key], str):
            raise ObjectRegistryError(f"{path}: {key!r} must be a string, got {info[key]!r}")
    if not isinstance(info.get("any_size", False), bool):
        raise ObjectRegistryError(f"{path}: 'any_size' must be true or false, got {info['any_size']!r}")
    return info


def folder_entry(folder: Path, name: str, source: str, mesh: Path | None = None) -> ObjectEntry:
    """The object ``name`` of ``folder`` (``mesh``: its mesh when ``<name>.json`` names none).

    Raises:
        ObjectRegistryError: a bad ``<name>.json``, no (or several) meshes, a missing file.
    """
    info = _read_description(folder / f"{name}.json", name)
    if "mesh" in info:
        mesh = folder / info["mesh"]
    elif mesh is None:
        found = [folder / f"{name}{s}" for s in MESH_SUFFIXES if (folder / f"{name}{s}").is_file()]
        if len(found) != 1:
            what = "no mesh" if not found else f"several meshes ({', '.join(p.name for p in found)})"
            raise ObjectRegistryError(
                f"object {name!r} in {folder}: {what} next to {name}{GRASPS_SUFFIX}; put the mesh the "
                f"database was built from there as {name}.obj (or {', '.join(MESH_SUFFIXES[1:])}), or "
                f'name it in {name}.json ({{"mesh": "path/to/mesh.obj"}})'
            )
        mesh = found[0]
    urdf = folder / info["urdf"] if "urdf" in info else folder / f"{name}.urdf"
    entry = ObjectEntry(
        name=name,
        mesh=str(mesh),
        grasps=str(folder / f"{name}{GRASPS_SUFFIX}"),
        units=info.get("units", "m"),
        mass_kg=info.get("mass_kg"),
        friction=info.get("friction"),
        urdf=str(urdf) if ("urdf" in info or urdf.is_file()) else None,
        check_size=not info.get("any_size", False),
        decompose=info.get("decompose", "auto"),
        source=source,
    )
    return checked_entry(entry)


def folder_names(folder: Path) -> list[str]:
    """The names of a folder's objects (one per ``<name>.grasps.npz``), sorted."""
    return sorted(p.name[: -len(GRASPS_SUFFIX)] for p in folder.glob(f"*{GRASPS_SUFFIX}"))


def scan_folder(folder: Path, source: str) -> list[ObjectEntry]:
    """Every object of a folder, by name."""
    return [folder_entry(folder, name, source) for name in folder_names(folder)]


def folder_meshes(folder: Path) -> list[str]:
    """The mesh files of a folder (names), for the hint of a folder without objects."""
    return sorted(p.name for p in folder.iterdir() if p.suffix.lower() in MESH_SUFFIXES)


def path_entry(path: Path) -> ObjectEntry:
    """The object of one file: its mesh, ``.grasps.npz`` or ``.json`` (database and mesh in one folder).

    Raises:
        ObjectRegistryError: no database next to a mesh (naming the build command), or see
            :func:`folder_entry`.
    """
    folder, mesh = path.parent, None
    if path.name.endswith(GRASPS_SUFFIX):
        name = path.name[: -len(GRASPS_SUFFIX)]
    elif path.suffix == ".json":
        name = path.stem
    else:
        name, mesh = mesh_object_name(path), path
        grasps = folder / f"{name}{GRASPS_SUFFIX}"
        if not grasps.is_file():
            raise ObjectRegistryError(
                f"no grasp database {grasps} for mesh {path}: build it first: {build_hint(path, grasps)} "
                "(or into another folder with --out DIR, then pass DIR)"
            )
    return folder_entry(folder, name, f"path {path}", mesh)


def write_description(
    folder: str | Path,
    model: ObjectModel,
    mesh: str | Path,
    units: str,
    check_size: bool,
    decompose: str = "auto",
) -> Path:
    """Write ``folder/<name>.json`` for a model built from ``mesh``: the mesh (relative when it is in
    the folder), units, mass and decomposition mode; keys already there and not written here
    (friction, urdf) stay."""
    folder = Path(folder).resolve()
    mesh = Path(mesh).resolve()
    path = folder / f"{model.name}.json"
    info = json.loads(path.read_text()) if path.is_file() else {}
    info.update(
        name=model.name,
        mesh=str(mesh.relative_to(folder)) if mesh.is_relative_to(folder) else str(mesh),
        units=units,
        mass_kg=model.mass_kg,
        mass_source=model.mass_source,
    )
    info.pop("any_size", None)
    info.pop("decompose", None)
    if not check_size:
        info["any_size"] = True
    if decompose != "auto":
        info["decompose"] = decompose
    path.write_text(json.dumps(info, indent=2) + "\n")
    return path
