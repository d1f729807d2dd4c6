"""Grasp -> pregrasp (METHOD.md section 4), and the shipped per-object pregrasp sets.

T_OP = T_OG Trans(0, 0, -(delta(l) + d_pre)), the gripper fully open, R_OP = R_OG. Our fingers are
prismatic, so the pad centres do not shift along z_G when the jaw opens: delta(l) = 0 for every l and
the pregrasp is the grasp backed off by d_pre (0.05 m by default) along the approach axis.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from seqspa.grasping.clustering import DEFAULT_CLUSTERS, GraspClusters, cluster_grasps
from seqspa.grasping.database import DatabaseError, GraspDatabase, load_database
from seqspa.grasping.diagnosis import shortfall
from seqspa.grasping.gripper import GripperModel, load_gripper
from seqspa.object_entry import ObjectEntry, build_hint, is_object_name, shipped_grasps_path
from seqspa.object_registry import object_entry, object_model
from seqspa.se3 import translation


@dataclass(frozen=True)
class PregraspSettings:
    """Grasp -> pregrasp."""

    backoff_m: float = 0.05  # d_pre: back-off along -z_G from the grasp, m (Akinola et al.'s 0.05)

    def __post_init__(self) -> None:
        if not self.backoff_m >= 0.0:
            raise ValueError(f"PregraspSettings.backoff_m must be >= 0, got {self.backoff_m}")


@dataclass(frozen=True)
class Pregrasp:
    """One pregrasp of an object (its cluster's representative grasp, backed off), object frame O.

    Attributes:
        index: the cluster number (0 = the cluster with the best-ranked representative).
        grasp_index: the representative's row in the database.
        T_OG: (4, 4) the grasp (TCP) pose.
        T_OP: (4, 4) the pregrasp pose, gripper open.
        success_rate: the representative's success rate s_k.
        contact_opening_m: l, the distance between the contacts, m.
        gripper_opening_m: the opening at the pregrasp (fully open), m.
        backoff_m: delta(l) + d_pre, m.
        cluster_size: members of the cluster.
        cluster_success: the members' mean success rate.
    """

    index: int
    grasp_index: int
    T_OG: NDArray[np.float64]
    T_OP: NDArray[np.float64]
    success_rate: float
    contact_opening_m: float
    gripper_opening_m: float
    backoff_m: float
    cluster_size: int
    cluster_success: float


def pregrasp_pose(
    T_OG: NDArray[np.float64], opening_m: float, settings: PregraspSettings, gripper: GripperModel
) -> NDArray[np.float64]:
    """T_OP = T_OG Trans(0, 0, -(delta(l) + d_pre)) for one grasp (4, 4)."""
    back = float(gripper.opening_shift(opening_m)) + settings.backoff_m
    return np.asarray(T_OG, dtype=np.float64) @ translation(0.0, 0.0, -back)


def make_pregrasps(
    db: GraspDatabase,
    clusters: GraspClusters,
    settings: PregraspSettings | None = None,
    gripper: GripperModel | None = None,
) -> tuple[Pregrasp, ...]:
    """One pregrasp per cluster, from its representative grasp, in cluster order."""
    settings = settings or PregraspSettings()
    gripper = gripper or load_gripper()
    out = []
    for j, row in enumerate(clusters.representative):
        row = int(row)
        T_OG = np.array(db.T_OG[row], dtype=np.float64)
        opening = float(db.l[row])
        out.append(
            Pregrasp(
                index=j,
                grasp_index=row,
                T_OG=T_OG,
                T_OP=pregrasp_pose(T_OG, opening, settings, gripper),
                success_rate=float(db.success_rate[row]),
                contact_opening_m=opening,
                gripper_opening_m=gripper.max_opening_m,
                backoff_m=float(gripper.opening_shift(opening)) + settings.backoff_m,
                cluster_size=int(clusters.size[j]),
                cluster_success=float(clusters.mean_success[j]),
            )
        )
    return tuple(out)


def shipped_database_path(name: str) -> Path:
    """``assets/grasps/<name>.grasps.npz``, the prebuilt grasp database of a shipped object."""
    return shipped_grasps_path(name)


def object_database(name_or_entry: str | ObjectEntry, gripper: GripperModel | None = None) -> GraspDatabase:
    """The grasp database of a registered object (:mod:`seqspa.object_registry`), checked: this
    gripper's, at least k = 10 grasps, and built from the object's mesh as registered (units too).

    Raises:
        ObjectRegistryError: an unknown name, a bad mesh. FileNotFoundError / DatabaseError: a missing
            or unusable database, too few grasps, or one built from another mesh (naming the rebuild).
    """
    entry = name_or_entry if isinstance(name_or_entry, ObjectEntry) else object_entry(name_or_entry)
    db = load_database(entry.grasps, gripper=gripper or load_gripper())
    model = object_model(entry)
    built = db.metadata.get("object", {})
    if built.get("digest", model.digest) != model.digest:
        raise DatabaseError(
            f"{entry.grasps}: built from another mesh than object {entry.name!r}'s {entry.mesh} (digest "
            f"{built.get('digest')}, extents {built.get('extents_m')} m; the mesh loads as {model.digest}, "
            f"extents {np.round(model.extents, 6).tolist()} m, in {entry.units!r}): another file, other "
            f"units or an edited mesh; rebuild it: {build_hint(entry.mesh, entry.grasps, entry.units)}"
        )
    if len(db) < DEFAULT_CLUSTERS:
        counts = db.metadata.get("counts", {})
        raise DatabaseError(f"{entry.grasps}: {shortfall(db.object_name, counts, len(db), DEFAULT_CLUSTERS)}")
    return db


def load_pregrasps(
    name_or_path: str | Path | ObjectEntry,
    k: int = DEFAULT_CLUSTERS,
    seed: int = 0,
    settings: PregraspSettings | None = None,
    gripper: GripperModel | None = None,
) -> tuple[Pregrasp, ...]:
    """The k pregrasps of a registered object (a name or an entry: :func:`object_database`'s checks)
    or of a database file: load, cluster, back off.

    Raises:
        FileNotFoundError: no such database. DatabaseError: an unusable file (see
            :func:`load_database`), or one with fewer than k grasps (its build's lost step named).
        ObjectRegistryError: an unknown name.
    """
    gripper = gripper or load_gripper()
    text = str(name_or_path)
    if isinstance(name_or_path, ObjectEntry) or (is_object_name(text) and not Path(text).is_file()):
        db = object_database(name_or_path if isinstance(name_or_path, ObjectEntry) else text, gripper)
    else:
        db = load_database(text, gripper=gripper)
    if len(db) < k:
        raise DatabaseError(f"{text}: {shortfall(db.object_name, db.metadata.get('counts', {}), len(db), k)}")
    clusters = cluster_grasps(db.T_OG, k=k, seed=seed, success_rate=db.success_rate)
    return make_pregrasps(db, clusters, settings, gripper)
