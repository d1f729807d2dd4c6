"""The object registry: the one place that maps an object name to its model and its grasp database.

A name maps to an :class:`~seqspa.object_entry.ObjectEntry` (plain data: the mesh with its units,
mass and friction, an optional URDF, the grasp database, the files' sha256). The five shipped
objects (:data:`~seqspa.objects.SHIPPED_NAMES`: ``assets/objects`` and ``assets/grasps``) are always
there; a user adds objects with

- :func:`register_object` (also ``seqspa.register_object`` and ``seqspa.grasping.register_object``):
  one object from its files, checked at once (the mesh loads, the database was built from it);
- :func:`register_folder`: every object of a folder (CLI ``--object-dir DIR``; the layout is
  :mod:`seqspa.object_folders`'), and the folders of the environment variable
  ``SEQSPA_OBJECT_PATH`` (``os.pathsep``-separated), read at first use;
- :func:`register_path` / :func:`resolve_objects`: a folder, mesh or database file given where an
  object name is expected (``seqspa bench run --objects mustard_bottle,PATH``).

A name that a shipped object or an earlier registration has is refused unless ``override=True``; the
same files registered twice are no conflict. Everything resolves names here:
:func:`~seqspa.sim.conditions.make_episode` checks the name, the world loads :func:`object_model`
and :func:`object_urdf`, the pregrasps come from :func:`seqspa.grasping.load_pregrasps` (which checks
that the database was built from this very mesh), ``load_object(name)`` too, and a campaign puts each
object's entry into its tasks, so that spawned processes and Ray workers run the same object
(:func:`register_entry`; the files must be readable at the same paths there).
"""

from __future__ import annotations

import dataclasses
import functools
import logging
import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from seqspa.object_entry import (
    ObjectEntry,
    ObjectRegistryError,
    checked_entry,
    entry_urdf,
    is_object_name,
    load_entry_model,
    shipped_entry,
)
from seqspa.object_folders import folder_entry, folder_meshes, folder_names, path_entry, scan_folder
from seqspa.objects import SHIPPED_NAMES, ObjectModel

log = logging.getLogger("seqspa")

__all__ = [
    "OBJECT_PATH_ENV",
    "ObjectEntry",
    "ObjectRegistryError",
    "object_entry",
    "object_model",
    "object_names",
    "object_urdf",
    "register_entry",
    "register_folder",
    "register_object",
    "register_path",
    "resolve_objects",
    "unregister_object",
    "validate_object",
]

OBJECT_PATH_ENV = "SEQSPA_OBJECT_PATH"
"""Environment variable: folders of user objects, ``os.pathsep``-separated."""

_registered: dict[str, ObjectEntry] = {}
_environment: dict[str, Any] = {"value": None, "entries": {}, "broken": {}}


def _environment_entries() -> dict[str, ObjectEntry]:
    """The objects of the folders in ``SEQSPA_OBJECT_PATH`` (rescanned when the variable changes).

    An object there that cannot be registered (a missing file, a shipped object's name) is left out
    with a warning; looking it up raises its error (so that one bad file does not stop the others)."""
    value = os.environ.get(OBJECT_PATH_ENV, "")
    if value == _environment["value"]:
        return _environment["entries"]
    entries: dict[str, ObjectEntry] = {}
    broken: dict[str, str] = {}
    for folder in (Path(f).expanduser().resolve() for f in value.split(os.pathsep) if f):
        if not folder.is_dir():
            log.warning("%s: %s is not a folder; skipped", OBJECT_PATH_ENV, folder)
            continue
        for name in folder_names(folder):
            try:
                entry = folder_entry(folder, name, f"{OBJECT_PATH_ENV} {folder}")
                other = entries.get(name) or (shipped_entry(name) if name in SHIPPED_NAMES else None)
                if other is not None and not _same(other, entry):
                    raise ObjectRegistryError(f"{_conflict(other, entry)} (set in {OBJECT_PATH_ENV})")
            except ObjectRegistryError as error:
                broken[name] = str(error)
                log.warning("%s: object %r left out: %s", OBJECT_PATH_ENV, name, error)
                continue
            entries[name] = entry
    _environment.update(value=value, entries=entries, broken=broken)
    return entries


def _user_entries() -> dict[str, ObjectEntry]:
    return {**_environment_entries(), **_registered}


def _same(a: ObjectEntry, b: ObjectEntry) -> bool:
    return dataclasses.replace(a, source="") == dataclasses.replace(b, source="")


def _conflict(existing: ObjectEntry, entry: ObjectEntry) -> str:
    return (
        f"object {entry.name!r} ({entry.source}: {entry.mesh}) would replace the {existing.source} "
        f"object of that name ({existing.mesh}): rename its files (a folder's objects are named by "
        "their file stems), or, from Python, register it with override=True"
    )


def object_names() -> tuple[str, ...]:
    """Every known object name: the shipped ones, then the user's (sorted)."""
    return SHIPPED_NAMES + tuple(sorted(set(_user_entries()) - set(SHIPPED_NAMES)))


def object_entry(name: str) -> ObjectEntry:
    """The entry of an object name (a user registration before a shipped object of the same name).

    Raises:
        ObjectRegistryError: an unknown name (the message lists the known ones and how to register).
    """
    user = _user_entries()
    if name in user:
        return user[name]
    if name in _environment["broken"]:
        raise ObjectRegistryError(_environment["broken"][name])
    if name in SHIPPED_NAMES:
        return shipped_entry(name)
    raise ObjectRegistryError(
        f"object {name!r} is not one of the registered objects ({', '.join(object_names())}); register "
        f"yours with seqspa.register_object(name, mesh, grasps), --object-dir DIR or "
        f"{OBJECT_PATH_ENV}=DIR, or pass its folder or mesh path: a folder holds <name>.grasps.npz "
        "next to the mesh <name>.obj (`seqspa grasps build DIR/<name>.obj --out DIR` writes it)"
    )


def register_entry(entry: ObjectEntry, override: bool = False) -> ObjectEntry:
    """Register an entry (a campaign worker: its task's), after checking that its files are there and
    (when it has digests) unchanged. Returns the entry with its digests.

    Raises:
        ObjectRegistryError: missing or changed files, or the name taken by another object (unless
            ``override``).
    """
    entry = checked_entry(entry)
    existing = _user_entries().get(entry.name)
    if existing is None and entry.name in SHIPPED_NAMES:
        existing = shipped_entry(entry.name)
        if _same(existing, entry):
            return existing
    if existing is not None and not override and not _same(existing, entry):
        raise ObjectRegistryError(_conflict(existing, entry))
    _registered[entry.name] = entry
    return entry


def register_object(
    name: str,
    mesh: str | Path,
    grasps: str | Path,
    units: str = "m",
    mass_kg: float | None = None,
    friction: float | None = None,
    urdf: str | Path | None = None,
    check_size: bool = True,
    override: bool = False,
    validate: bool = True,
    decompose: str = "auto",
) -> ObjectEntry:
    """Register a user object, so that episodes, the demo and campaigns take its name.

    Args:
        name: the object's name (letters, digits, ``_``, ``-``).
        mesh: its mesh file (upright, z up); grasps: its database (``seqspa grasps build MESH``).
        units, mass_kg, check_size: as :func:`seqspa.objects.load_mesh` (use the build's).
        friction: the target's lateral friction in episodes (None: the world's default, 0.9).
        urdf: a physics model to load instead of the generated one.
        decompose: convex parts for physics: ``"auto"`` (a concave mesh), ``"always"``, ``"never"``.
        override: replace a shipped or registered object of the same name.
        validate: load the mesh and the database now (:func:`validate_object`).

    Returns:
        The registered entry.

    Raises:
        ObjectRegistryError / DatabaseError (ValueErrors): bad arguments, missing files (naming the
            build command), an unreadable mesh, a database of another mesh, a name already taken.
    """
    paths = (str(mesh), str(grasps), None if urdf is None else str(urdf))
    entry = ObjectEntry(name, *paths[:2], units, mass_kg, friction, paths[2], check_size, decompose)
    entry = checked_entry(entry)
    if validate:
        _validate(entry)
    return register_entry(entry, override)


def unregister_object(name: str) -> None:
    """Forget a registration (a shipped object of that name comes back; ``SEQSPA_OBJECT_PATH``'s stay)."""
    if _registered.pop(name, None) is None:
        raise ObjectRegistryError(f"object {name!r} was not registered by register_object or a folder")


def register_folder(folder: str | Path, override: bool = False) -> list[ObjectEntry]:
    """Register every object of a folder (layout: :mod:`seqspa.object_folders`).

    Raises:
        ObjectRegistryError: no such folder, a folder without objects (naming its meshes that lack a
            database, and the build command), or an object's files or name.
    """
    folder = Path(folder).expanduser().resolve()
    if not folder.is_dir():
        raise ObjectRegistryError(f"object folder {folder} does not exist")
    entries = scan_folder(folder, f"folder {folder}")
    if not entries:
        meshes = folder_meshes(folder)
        build = f"`seqspa grasps build {folder / meshes[0]} --out {folder}`" if meshes else ""
        hint = f"; for its meshes ({', '.join(meshes)}): {build}" if meshes else ""
        raise ObjectRegistryError(
            f"object folder {folder} holds no objects (an object is a grasp database "
            f"<name>.grasps.npz next to its mesh <name>.obj){hint}"
        )
    return [register_entry(entry, override) for entry in entries]


def register_path(path: str | Path, override: bool = False) -> list[ObjectEntry]:
    """Register the object(s) of a path: a folder (all of its objects), or one object's mesh,
    ``.grasps.npz`` or ``.json`` file (its database and mesh in one folder).

    Raises:
        ObjectRegistryError: no such path, no database next to a mesh (naming the build command).
    """
    path = Path(path).expanduser().resolve()
    if path.is_dir():
        return register_folder(path, override)
    if not path.is_file():
        raise ObjectRegistryError(f"{path}: no such object folder or file")
    return [register_entry(path_entry(path), override)]


def resolve_objects(items: Sequence[str | Path]) -> list[str]:
    """Object names for names and paths (folders and files are registered: :func:`register_path`).

    Raises:
        ObjectRegistryError: an unknown name or a bad path.
    """
    names: list[str] = []
    for item in items:
        text = str(item)
        if text in object_names():
            names.append(text)
        elif Path(text).expanduser().exists() or not is_object_name(text):
            names += [entry.name for entry in register_path(text)]
        else:
            object_entry(text)  # raises the unknown-name error
    return names


@functools.lru_cache(maxsize=32)
def _cached_model(entry: ObjectEntry) -> ObjectModel:
    return load_entry_model(entry)


def object_model(name_or_entry: str | ObjectEntry) -> ObjectModel:
    """The object model of a name or entry, loaded once per process and entry (shared: do not modify).

    Raises:
        ObjectRegistryError: an unknown name, or a mesh that cannot be read or has changed.
    """
    entry = name_or_entry if isinstance(name_or_entry, ObjectEntry) else object_entry(name_or_entry)
    return _cached_model(entry)


@functools.lru_cache(maxsize=32)
def object_urdf(entry: ObjectEntry) -> Path:
    """The URDF an episode loads for an entry (:func:`~seqspa.object_entry.entry_urdf`), once per process."""
    return entry_urdf(entry, _cached_model(entry))


def _validate(entry: ObjectEntry) -> None:
    from seqspa.grasping.pregrasp import object_database

    object_database(entry)


def validate_object(name: str) -> ObjectEntry:
    """Check that an object can run an episode: its mesh loads, and its database (this gripper's, at
    least k = 10 grasps) was built from that mesh. Returns its entry.

    Raises:
        ObjectRegistryError / DatabaseError (both ValueErrors): what is wrong and what to do.
    """
    entry = object_entry(name)
    _validate(entry)
    return entry
