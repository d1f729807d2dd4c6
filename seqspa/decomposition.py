"""Convex decomposition of concave objects, for physics and for the open-gripper collision checks.

pybullet collides a dynamic body as the convex hull of each mesh part it is given, and the grasp
checks use coal convex shapes. Collided as its single convex hull, a mug has no inside, no rim and
no handle: the open gripper "hits" the air in it, and a grasp on the rim cannot hold in the lift
test. An object whose closed mesh fills less than ``convex_fill`` of its hull (mode ``"auto"``) is
therefore split into convex parts by CoACD (Wei, Liu, Kong, Chen, Luo, "Approximate convex
decomposition for 3D meshes with collision-aware concavity and tree search", SIGGRAPH 2022). The
parts become the collision shape of the grasp build's lift test, of the open-gripper checks of the
sampler and the pregrasp filter, and of the episode's URDF. Convex objects keep their hull.

Why 0.75 [R]: the real YCB scans of ``../shared/ycb`` (bottles, cans, boxes) fill 84-94 % of their
hull and the shipped stand-ins 97-100 %, so none of them changes; the generated mug fills 33 %, the
bowl 21 %. Open meshes (no volume) are not decomposed in ``"auto"`` mode.

Cache. Parts depend only on the mesh (:attr:`~seqspa.objects.ObjectModel.digest`) and the settings,
so they are stored as one OBJ file, one ``o part_<k>`` per part (the file pybullet loads as a
compound of hulls), named ``<digest>-<settings key>.obj``: first looked up in the shipped
``assets/decompositions`` (the shipped mug and bowl need no CoACD run), then in
``$XDG_CACHE_HOME/seqspa/decompositions``, where a new result is written.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import logging
import math
import os
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from seqspa.robot_description import assets_dir, seqspa_cache_dir

log = logging.getLogger("seqspa")

ConvexPart = tuple[NDArray[np.float64], NDArray[np.int64]]
"""One convex part: (vertices (n, 3) m, outward triangles (m, 3))."""

DECOMPOSITION_MODES = ("auto", "always", "never")
SHIPPED_RELPATH = "decompositions"


@dataclass(frozen=True)
class DecompositionSettings:
    """When and how an object is split into convex parts (CoACD's parameters keep their names)."""

    mode: str = "auto"  # "auto": when the closed mesh fills < convex_fill of its hull; "always"; "never"
    convex_fill: float = 0.75  # fill (mesh volume / hull volume) below which "auto" decomposes
    threshold: float = 0.04  # CoACD concavity threshold (of the mesh normalised to a unit box)
    max_convex_hull: int = 32  # at most this many parts (CoACD merges the closest above it)
    resolution: int = 2000  # CoACD surface samples per cut evaluation
    seed: int = 0  # CoACD's random seed

    def __post_init__(self) -> None:
        if self.mode not in DECOMPOSITION_MODES:
            raise ValueError(
                f"DecompositionSettings.mode must be one of {DECOMPOSITION_MODES}, got {self.mode!r}"
            )
        if not 0.0 < self.convex_fill <= 1.0:
            raise ValueError(f"DecompositionSettings.convex_fill must be in (0, 1], got {self.convex_fill}")
        if not (math.isfinite(self.threshold) and 0.01 <= self.threshold <= 1.0):
            raise ValueError(f"DecompositionSettings.threshold must be in [0.01, 1], got {self.threshold}")
        if self.max_convex_hull < 1 or self.resolution < 100:
            raise ValueError(
                "DecompositionSettings: need max_convex_hull >= 1 and resolution >= 100, got "
                f"{self.max_convex_hull}, {self.resolution}"
            )

    def to_json(self) -> dict[str, Any]:
        """The settings as plain JSON values."""
        return dataclasses.asdict(self)

    @property
    def key(self) -> str:
        """8 hex digits naming the CoACD parameters (not ``mode`` / ``convex_fill``: they only decide
        whether to decompose)."""
        fields = {k: v for k, v in self.to_json().items() if k not in ("mode", "convex_fill")}
        return hashlib.sha256(json.dumps(fields, sort_keys=True).encode()).hexdigest()[:8]


def wants_parts(fill: float | None, settings: DecompositionSettings) -> bool:
    """Whether an object that fills ``fill`` of its hull (None: an open mesh) is decomposed."""
    if settings.mode != "auto":
        return settings.mode == "always"
    return fill is not None and fill < settings.convex_fill


def write_parts(parts: list[ConvexPart] | tuple[ConvexPart, ...], path: str | Path, header: str = "") -> Path:
    """Write parts as one OBJ file, one ``o part_<k>`` each (atomically: a reader never sees half)."""
    path = Path(path)
    lines = [f"# {header}"] if header else []
    offset = 1
    for k, (vertices, faces) in enumerate(parts):
        lines.append(f"o part_{k}")
        lines += [f"v {x:.7f} {y:.7f} {z:.7f}" for x, y, z in vertices]
        lines += [f"f {a + offset} {b + offset} {c + offset}" for a, b, c in faces]
        offset += len(vertices)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", dir=path.parent)
    with os.fdopen(fd, "w") as stream:
        stream.write("\n".join(lines) + "\n")
    os.chmod(tmp, 0o644)  # mkstemp's 0600 would hide a shared cache from other users
    os.replace(tmp, path)
    return path


def read_parts(path: str | Path) -> tuple[ConvexPart, ...]:
    """The parts of a :func:`write_parts` file (each re-hulled, so faces wind outwards)."""
    groups: list[list[list[float]]] = []
    for line in Path(path).read_text().splitlines():
        if line.startswith("o "):
            groups.append([])
        elif line.startswith("v ") and groups:
            groups[-1].append([float(x) for x in line.split()[1:4]])
    if not groups or any(len(g) < 4 for g in groups):
        raise ValueError(f"{path}: not a seqspa convex-parts file (groups of >= 4 vertices after 'o')")
    return tuple(_hull_part(np.asarray(g, dtype=np.float64)) for g in groups)


def _hull_part(points: NDArray[np.float64]) -> ConvexPart:
    import trimesh

    hull = trimesh.convex.convex_hull(points)
    return np.asarray(hull.vertices, dtype=np.float64), np.asarray(hull.faces, dtype=np.int64)


def parts_file_name(digest: str, settings: DecompositionSettings) -> str:
    """``<mesh digest>-<settings key>.obj``: the cache file of one object's parts."""
    return f"{digest}-{settings.key}.obj"


def _cache_folders() -> tuple[Path, Path]:
    """Where new parts files go: the user cache, else a temp folder."""
    return seqspa_cache_dir("decompositions"), Path(tempfile.gettempdir()) / "seqspa-decompositions"


def cached_parts_path(digest: str, settings: DecompositionSettings) -> Path | None:
    """The existing parts file of this mesh and settings (shipped first, then the caches), or None."""
    name = parts_file_name(digest, settings)
    for folder in (assets_dir() / SHIPPED_RELPATH, *_cache_folders()):
        if (folder / name).is_file():
            return folder / name
    return None


def run_coacd(
    vertices: NDArray[np.float64], faces: NDArray[np.int64], settings: DecompositionSettings
) -> tuple[ConvexPart, ...]:
    """CoACD's convex parts of a closed mesh (seconds to a minute; use :func:`convex_parts`)."""
    try:
        import coacd
    except ImportError as error:  # pragma: no cover - a runtime dependency
        raise ImportError("concave objects need CoACD: pip install coacd") from error
    coacd.set_log_level("error")
    result = coacd.run_coacd(
        coacd.Mesh(np.asarray(vertices, dtype=np.float64), np.asarray(faces, dtype=np.int64)),
        threshold=settings.threshold,
        max_convex_hull=settings.max_convex_hull,
        resolution=settings.resolution,
        seed=settings.seed,
    )
    return tuple(_hull_part(np.asarray(v, dtype=np.float64)) for v, _ in result)


def convex_parts(
    vertices: NDArray[np.float64], faces: NDArray[np.int64], digest: str, settings: DecompositionSettings
) -> tuple[ConvexPart, ...]:
    """The convex parts of a mesh: from the cache (shipped or user), else CoACD, then cached.

    Args:
        vertices, faces: the closed mesh, m (the object frame).
        digest: the mesh's digest (:attr:`~seqspa.objects.ObjectModel.digest`), the cache key.
        settings: CoACD's parameters.
    """
    cached = cached_parts_path(digest, settings)
    if cached is not None:
        return read_parts(cached)
    log.info("convex decomposition of mesh %s (CoACD, threshold %g)", digest, settings.threshold)
    parts = run_coacd(vertices, faces, settings)
    header = f"seqspa convex parts of mesh {digest}, CoACD {json.dumps(settings.to_json())}"
    for folder in _cache_folders():
        try:
            write_parts(parts, folder / parts_file_name(digest, settings), header)
            break
        except OSError:
            continue
    return parts
