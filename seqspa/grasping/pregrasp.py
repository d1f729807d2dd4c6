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
from seqspa.robot_description import assets_dir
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


GRASPS_RELPATH = "grasps"


def shipped_database_path(name: str) -> Path:
    """``assets/grasps/<name>.grasps.npz``, the prebuilt grasp database of a shipped object."""
    return assets_dir() / GRASPS_RELPATH / f"{name}.grasps.npz"


def load_pregrasps(
    name_or_path: str | Path,
    k: int = DEFAULT_CLUSTERS,
    seed: int = 0,
    settings: PregraspSettings | None = None,
    gripper: GripperModel | None = None,
) -> tuple[Pregrasp, ...]:
    """The k pregrasps of a shipped object (by name) or of a database file: load, cluster, back off.

    Raises:
        FileNotFoundError: no such database. DatabaseError: an unusable file (see
            :func:`load_database`), or one with fewer than k grasps (its build's lost step named).
    """
    gripper = gripper or load_gripper()
    text = str(name_or_path)
    path = shipped_database_path(text) if ("/" not in text and not text.endswith(".npz")) else Path(text)
    db = load_database(path, gripper=gripper)
    if len(db) < k:
        raise DatabaseError(f"{path}: {shortfall(db.object_name, db.metadata.get('counts', {}), len(db), k)}")
    clusters = cluster_grasps(db.T_OG, k=k, seed=seed, success_rate=db.success_rate)
    return make_pregrasps(db, clusters, settings, gripper)
