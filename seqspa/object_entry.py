"""One object as episodes need it: an :class:`ObjectEntry` (plain data: its files, units, mass,
friction and digests), how its model loads, and the URDF the world loads for it.

The registry (:mod:`seqspa.object_registry`) maps names to entries; a campaign carries entries in its
tasks, so that worker processes load the same files (and refuse them when they changed: every entry
holds the sha256 of its mesh, database and URDF, taken when it was made).
"""

from __future__ import annotations

import dataclasses
import functools
import hashlib
import json
import math
import re
import shutil
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from seqspa.decomposition import DECOMPOSITION_MODES, DecompositionSettings
from seqspa.known_objects import KNOWN_MASSES_KG, known_object_id
from seqspa.mesh_units import UNITS
from seqspa.objects import (
    SHIPPED_NAMES,
    ObjectModel,
    collision_summary,
    load_mesh,
    mesh_object_name,
    objects_dir,
    write_object,
)
from seqspa.robot_description import assets_dir, seqspa_cache_dir

__all__ = [
    "CONTENT_FIELDS",
    "GRASPS_SUFFIX",
    "ObjectEntry",
    "ObjectRegistryError",
    "build_hint",
    "changed_fields",
    "checked_entry",
    "entry_urdf",
    "is_object_name",
    "load_entry_model",
    "shipped_entry",
    "shipped_grasps_path",
]

GRASPS_SUFFIX = ".grasps.npz"
GRASPS_RELPATH = "grasps"
SHIPPED = "shipped"
CONTENT_FIELDS = (
    "units",
    "mass_kg",
    "friction",
    "check_size",
    "decompose",
    "mesh_sha256",
    "grasps_sha256",
    "urdf_sha256",
)
"""The fields of an entry that decide what an episode simulates (not where the files are)."""
_NAME = re.compile(r"^[A-Za-z0-9_][A-Za-z0-9_-]*$")


class ObjectRegistryError(ValueError):
    """An unknown object, a conflicting registration, or an object's files missing, unreadable or
    changed; the message says what to do."""


@dataclass(frozen=True)
class ObjectEntry:
    """What an episode needs of one object (plain data; paths absolute).

    Attributes:
        name: the object's name (episodes, rows and files use it).
        mesh: the mesh file (upright, z up).
        grasps: its grasp database (``.grasps.npz``).
        units: the mesh's length unit (a key of :data:`~seqspa.mesh_units.UNITS`).
        mass_kg: mass, kg; None: a known object's, else the default density x volume.
        friction: the target's lateral friction in episodes; None: ``WorldSettings.object_friction``.
        urdf: the physics model; None: generated from the mesh (:func:`entry_urdf`).
        check_size: refuse a mesh outside 1 cm..1 m across (see :mod:`seqspa.mesh_units`).
        decompose: convex parts for physics (:mod:`seqspa.decomposition`): ``"auto"`` (concave
            objects), ``"always"`` or ``"never"``.
        source: where it was registered (``"shipped"``, ``"folder DIR"``, ``"register_object"``, ...).
        mesh_sha256, grasps_sha256, urdf_sha256: the files' digests (16 hex digits) when it was made.
    """

    name: str
    mesh: str
    grasps: str
    units: str = "m"
    mass_kg: float | None = None
    friction: float | None = None
    urdf: str | None = None
    check_size: bool = True
    decompose: str = "auto"
    source: str = "register_object"
    mesh_sha256: str = ""
    grasps_sha256: str = ""
    urdf_sha256: str = ""

    @property
    def shipped(self) -> bool:
        """One of the five shipped objects (not overridden)."""
        return self.source == SHIPPED

    def to_dict(self) -> dict[str, Any]:
        """The entry as plain JSON values (what campaign tasks and ``campaign.json`` carry)."""
        return dataclasses.asdict(self)

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> ObjectEntry:
        """The entry of :meth:`to_dict`."""
        unknown = sorted(set(data) - {f.name for f in dataclasses.fields(cls)})
        if unknown:
            raise ObjectRegistryError(f"object entry {data.get('name')!r}: unknown fields {unknown}")
        return cls(**data)


def is_object_name(text: str) -> bool:
    """Whether ``text`` can be an object name: letters, digits, ``_`` and ``-`` (no path, no dot)."""
    return bool(_NAME.match(text))


def changed_fields(old: dict[str, Any], new: dict[str, Any]) -> list[str]:
    """The :data:`CONTENT_FIELDS` in which two entries (as dicts) differ."""
    return [key for key in CONTENT_FIELDS if old.get(key) != new.get(key)]


def _digest(path: str | Path) -> str:
    """sha256 (16 hex digits) of a file's bytes."""
    sha = hashlib.sha256()
    with open(path, "rb") as stream:
        for block in iter(lambda: stream.read(1 << 20), b""):
            sha.update(block)
    return sha.hexdigest()[:16]


def build_hint(mesh: str | Path, grasps: str | Path, units: str = "m") -> str:
    """The ``seqspa grasps build`` command that writes ``grasps`` for ``mesh`` (in ``units``)."""
    grasps = Path(grasps)
    default = grasps.name == f"{mesh_object_name(mesh)}{GRASPS_SUFFIX}"
    flag = f" --units {units}" if units != "m" else ""
    return f"`seqspa grasps build {mesh} --out {grasps.parent if default else grasps}{flag}`"


def _positive(name: str, field: str, value: Any) -> float | None:
    if value is None:
        return None
    number = isinstance(value, int | float) and not isinstance(value, bool)
    if not (number and math.isfinite(value) and value > 0):
        raise ObjectRegistryError(f"object {name!r}: {field} must be a positive number, got {value!r}")
    return float(value)


def checked_entry(entry: ObjectEntry) -> ObjectEntry:
    """``entry`` checked, with absolute paths and its files' digests: taken now, or (where it has
    them, e.g. a campaign task's) compared with the files'.

    Raises:
        ObjectRegistryError: a bad name, unit, mass or friction; a missing file (for the database,
            naming the build command); a file whose digest differs from the entry's.
    """
    name = entry.name
    if not isinstance(name, str) or not is_object_name(name):
        raise ObjectRegistryError(
            f"object name {name!r}: use letters, digits, '_' and '-' (it names rows and files; a "
            "folder's objects are named by their file stems)"
        )
    if entry.units not in UNITS:
        raise ObjectRegistryError(
            f"object {name!r}: units must be one of {sorted(UNITS)}, got {entry.units!r}"
        )
    if entry.decompose not in DECOMPOSITION_MODES:
        raise ObjectRegistryError(
            f"object {name!r}: decompose must be one of {DECOMPOSITION_MODES}, got {entry.decompose!r}"
        )
    fields: dict[str, Any] = {
        "mass_kg": _positive(name, "mass_kg", entry.mass_kg),
        "friction": _positive(name, "friction", entry.friction),
        "check_size": bool(entry.check_size),
    }
    for kind in ("mesh", "grasps", "urdf"):
        given = getattr(entry, kind)
        if given is None:
            continue
        path = Path(given).expanduser().resolve()
        if not path.is_file() and kind == "grasps":
            raise ObjectRegistryError(
                f"object {name!r} ({entry.source}): no grasp database {path}; build it first: "
                f"{build_hint(entry.mesh, path, entry.units)}"
            )
        if not path.is_file():
            raise ObjectRegistryError(f"object {name!r} ({entry.source}): {kind} file {path} does not exist")
        digest, stored = _digest(path), getattr(entry, f"{kind}_sha256")
        if stored and digest != stored:
            raise ObjectRegistryError(
                f"object {name!r} ({entry.source}): {kind} file {path} changed since it was "
                f"registered (sha256 {stored}, now {digest}); register it again"
            )
        fields[kind], fields[f"{kind}_sha256"] = str(path), digest
    return dataclasses.replace(entry, **fields)


def shipped_grasps_path(name: str) -> Path:
    """``assets/grasps/<name>.grasps.npz``, the prebuilt grasp database of a shipped object."""
    return assets_dir() / GRASPS_RELPATH / f"{name}{GRASPS_SUFFIX}"


@functools.cache
def shipped_entry(name: str) -> ObjectEntry:
    """The entry of a shipped object (``assets/objects/<name>.{obj,json,urdf}``, ``assets/grasps``)."""
    if name not in SHIPPED_NAMES:
        raise ObjectRegistryError(f"{name!r} is not a shipped object ({', '.join(SHIPPED_NAMES)})")
    info = json.loads((objects_dir() / f"{name}.json").read_text())
    entry = ObjectEntry(
        name=name,
        mesh=str(objects_dir() / info["mesh"]),
        grasps=str(shipped_grasps_path(name)),
        units=info.get("units", "m"),
        mass_kg=float(info["mass_kg"]),
        urdf=str(objects_dir() / f"{name}.urdf"),
        source=SHIPPED,
    )
    return checked_entry(entry)


def load_entry_model(entry: ObjectEntry) -> ObjectModel:
    """The object model of an entry, loaded now (:func:`seqspa.object_registry.object_model` caches).

    Raises:
        ObjectRegistryError: the mesh changed since the entry was made, cannot be read, or has an
            implausible size (the message names the unit that fits).
    """
    if entry.mesh_sha256 and Path(entry.mesh).is_file() and _digest(entry.mesh) != entry.mesh_sha256:
        checked_entry(entry)  # raises, naming the file
    try:
        obj = load_mesh(
            entry.mesh,
            entry.units,
            entry.mass_kg,
            entry.name,
            check_size=entry.check_size,
            decomposition=DecompositionSettings(mode=entry.decompose),
        )
    except (ValueError, FileNotFoundError) as error:
        raise ObjectRegistryError(f"object {entry.name!r} ({entry.source}): {error}") from error
    known = known_object_id(obj.name)
    if entry.shipped and known is not None and entry.mass_kg == KNOWN_MASSES_KG[known]:
        obj = dataclasses.replace(obj, mass_source="known_objects")  # the shipped JSON holds the YCB mass
    return obj


def entry_urdf(entry: ObjectEntry, model: ObjectModel) -> Path:
    """The URDF an episode loads for the object: the entry's, else one generated from ``model`` (its
    model: :func:`~seqspa.objects.write_object`, mesh in metres, mass, inertia; collided as its convex
    hull or its convex parts) in ``$XDG_CACHE_HOME/seqspa/objects/<name>-<digest>`` (a temp folder
    when not writable).

    Raises:
        ObjectRegistryError: no cache folder is writable.
    """
    if entry.urdf is not None:
        return Path(entry.urdf)
    shape = json.dumps(collision_summary(model), sort_keys=True)
    key = hashlib.sha256(f"{model.digest} {model.mass_kg!r} {shape}".encode()).hexdigest()[:16]
    for base in (seqspa_cache_dir("objects"), Path(tempfile.gettempdir()) / "seqspa-objects"):
        folder = base / f"{entry.name}-{key}"
        urdf = folder / f"{entry.name}.urdf"
        if urdf.is_file():
            return urdf
        try:
            base.mkdir(parents=True, exist_ok=True)
            staging = Path(tempfile.mkdtemp(prefix=f".{entry.name}-", dir=base))
            write_object(model, staging, f"registered object ({entry.source})")
            try:
                staging.rename(folder)  # atomic: a worker never loads a half-written model
            except OSError:  # another process was first
                shutil.rmtree(staging, ignore_errors=True)
            if urdf.is_file():
                return urdf
        except OSError:
            continue
    raise ObjectRegistryError(f"object {entry.name!r}: could not write its URDF to any cache folder")
