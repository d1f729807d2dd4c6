"""K-Means of grasps under the grasp distance (METHOD.md section 3).

d(x_i, x_j) = sqrt(|g_i - g_j|^2 + rho^2 theta_s(R_i, R_j)^2), rho = 0.05 m/rad: position plus
orientation, the gripper symmetry S taken out, width and opening ignored (seed).

This is our own K-Means, run in that metric directly rather than a library K-Means on an embedding:
no Euclidean embedding reproduces a geodesic angle on SO(3)/S exactly. Assignment uses d itself and
records which symmetry variant (R_i or R_i S) is nearer the centre; the centre update is the mean
position and the chordal L2 mean of the rotations, R = Proj_SO3(sum R_i S^sigma_i). Initial centres are
k distinct grasps drawn with a seeded generator, ``n_init`` restarts keep the smallest sum of d^2, an
empty cluster is reseeded with the grasp farthest from its own centre. Each cluster's representative is
a real database grasp: its member nearest the centre (a medoid; ties go to the higher success rate).
Clusters are numbered by their representative's database rank (the best-ranked representative first).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from seqspa.se3 import SYMMETRY, project_to_so3, symmetric_traces

DEFAULT_RHO_M_PER_RAD = 0.05
DEFAULT_CLUSTERS = 10
"""k: the pregrasp clusters of an object (METHOD.md section 3), so the fewest grasps a database needs."""


def grasp_distance(
    Ta: ArrayLike, Tb: ArrayLike, rho: float = DEFAULT_RHO_M_PER_RAD
) -> NDArray[np.float64] | float:
    """d(T_a, T_b) of METHOD.md section 3.1 between grasp poses (..., 4, 4), m; broadcasts."""
    a = np.asarray(Ta, dtype=np.float64)
    b = np.asarray(Tb, dtype=np.float64)
    dp2 = np.sum((a[..., :3, 3] - b[..., :3, 3]) ** 2, axis=-1)
    plain, flipped = symmetric_traces(a[..., :3, :3], b[..., :3, :3])
    theta = np.arccos(np.clip(0.5 * (np.maximum(plain, flipped) - 1.0), -1.0, 1.0))
    out = np.sqrt(dp2 + (rho * theta) ** 2)
    return float(out) if np.ndim(out) == 0 else out


@dataclass(frozen=True)
class GraspClusters:
    """k clusters of K grasps.

    Attributes:
        labels: (K,) cluster of each grasp.
        flipped: (K,) whether R_i S (not R_i) is the variant nearest its centre.
        center_g: (k, 3) cluster centre positions, m.
        center_R: (k, 3, 3) cluster centre rotations.
        representative: (k,) database index of each cluster's representative grasp.
        size: (k,) members per cluster.
        mean_success: (k,) members' mean success rate (nan without success rates).
        sum_sq: sum over grasps of d(grasp, its centre)^2, m^2.
        seed: the seed used.
        rho: the metric's rho, m/rad.
    """

    labels: NDArray[np.int64]
    flipped: NDArray[np.bool_]
    center_g: NDArray[np.float64]
    center_R: NDArray[np.float64]
    representative: NDArray[np.int64]
    size: NDArray[np.int64]
    mean_success: NDArray[np.float64]
    sum_sq: float
    seed: int
    rho: float

    @property
    def k(self) -> int:
        """Number of clusters."""
        return len(self.size)

    def center_poses(self) -> NDArray[np.float64]:
        """(k, 4, 4) centre poses (averaged, so not necessarily a database grasp)."""
        out = np.zeros((self.k, 4, 4))
        out[:, :3, :3] = self.center_R
        out[:, :3, 3] = self.center_g
        out[:, 3, 3] = 1.0
        return out


def _distances(
    g: NDArray[np.float64],
    R: NDArray[np.float64],
    cg: NDArray[np.float64],
    cR: NDArray[np.float64],
    rho: float,
) -> tuple[NDArray[np.float64], NDArray[np.bool_]]:
    """Squared distances (K, k) and whether the flipped variant is nearer, grasps x centres."""
    dp2 = np.sum((g[:, None, :] - cg[None, :, :]) ** 2, axis=2)
    plain, flipped = symmetric_traces(R[:, None], cR[None, :])
    theta = np.arccos(np.clip(0.5 * (np.maximum(plain, flipped) - 1.0), -1.0, 1.0))
    return dp2 + (rho * theta) ** 2, flipped > plain


def _update(
    g: NDArray[np.float64],
    R: NDArray[np.float64],
    labels: NDArray[np.int64],
    flips: NDArray[np.bool_],
    k: int,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    variants = np.where(flips[:, None, None], R @ SYMMETRY, R)
    cg = np.zeros((k, 3))
    cR = np.zeros((k, 3, 3))
    for j in range(k):
        members = labels == j
        cg[j] = g[members].mean(axis=0)
        cR[j] = project_to_so3(variants[members].sum(axis=0))
    return cg, cR


def _kmeans_once(
    g: NDArray[np.float64],
    R: NDArray[np.float64],
    k: int,
    rho: float,
    max_iter: int,
    rng: np.random.Generator,
):
    n = len(g)
    start = rng.choice(n, size=k, replace=False)
    cg, cR = g[start].copy(), R[start].copy()
    previous = None
    for _ in range(max_iter):
        d2, flip_all = _distances(g, R, cg, cR, rho)
        labels = np.argmin(d2, axis=1)
        own = d2[np.arange(n), labels]
        for j in range(k):  # reseed empty clusters with the grasp farthest from its centre
            if not np.any(labels == j):
                counts = np.bincount(labels, minlength=k)
                movable = counts[labels] > 1
                far = int(np.argmax(np.where(movable, own, -1.0)))
                labels[far] = j
                own[far] = 0.0
                cg[j], cR[j] = g[far], R[far]
                d2[far, j] = 0.0
                flip_all[far, j] = False
        flips = flip_all[np.arange(n), labels]
        if previous is not None and np.array_equal(labels, previous):
            break
        cg, cR = _update(g, R, labels, flips, k)
        previous = labels
    d2, flip_all = _distances(g, R, cg, cR, rho)
    own = d2[np.arange(n), labels]
    flips = flip_all[np.arange(n), labels]
    return labels, flips, cg, cR, float(own.sum()), own


def cluster_grasps(
    T_OG: ArrayLike,
    k: int = DEFAULT_CLUSTERS,
    seed: int = 0,
    success_rate: ArrayLike | None = None,
    rho: float = DEFAULT_RHO_M_PER_RAD,
    n_init: int = 10,
    max_iter: int = 100,
) -> GraspClusters:
    """K-Means of grasp poses (K, 4, 4) into k clusters under :func:`grasp_distance`.

    Args:
        T_OG: (K, 4, 4) grasp poses (a :class:`GraspDatabase`'s ``T_OG``), best first.
        k: clusters (fewer grasps than k: one cluster per grasp).
        seed: seeds the initial centres; the same seed gives the same clusters.
        success_rate: (K,) for representative ties and ``mean_success``.
        rho: metric weight of the angle, m/rad.
        n_init: restarts; the smallest sum of squared distances wins.
        max_iter: iterations per restart.

    Raises:
        ValueError: no grasps, k < 1, bad shapes.
    """
    poses = np.asarray(T_OG, dtype=np.float64)
    if poses.ndim != 3 or poses.shape[1:] != (4, 4):
        raise ValueError(f"T_OG must have shape (K, 4, 4), got {poses.shape}")
    n = len(poses)
    if n == 0:
        raise ValueError("cluster_grasps: no grasps to cluster")
    if k < 1:
        raise ValueError(f"cluster_grasps: k must be >= 1, got {k}")
    rates = np.full(n, np.nan) if success_rate is None else np.asarray(success_rate, dtype=np.float64)
    if rates.shape != (n,):
        raise ValueError(f"success_rate must have shape ({n},), got {rates.shape}")
    g, R = poses[:, :3, 3], poses[:, :3, :3]
    k = min(k, n)
    rng = np.random.default_rng(seed)
    best = None
    for _ in range(max(1, n_init) if k < n else 1):
        if k == n:
            labels = np.arange(n)
            result = (labels, np.zeros(n, bool), g.copy(), R.copy(), 0.0, np.zeros(n))
        else:
            result = _kmeans_once(g, R, k, rho, max_iter, rng)
        if best is None or result[4] < best[4]:
            best = result
    assert best is not None  # at least one initialisation ran
    labels, flips, cg, cR, sum_sq, own = best
    tie_rates = np.nan_to_num(rates, nan=0.0)
    representative = np.empty(k, dtype=np.int64)
    for j in range(k):
        members = np.flatnonzero(labels == j)
        order = np.lexsort((members, -tie_rates[members], np.round(own[members], 15)))
        representative[j] = members[order[0]]
    # Number clusters by their representative's database rank (best-ranked representative first).
    order = np.argsort(representative, kind="stable")
    relabel = np.empty(k, dtype=np.int64)
    relabel[order] = np.arange(k)
    labels = relabel[labels]
    size = np.bincount(labels, minlength=k).astype(np.int64)
    mean_success = np.array([rates[labels == j].mean() for j in range(k)])
    return GraspClusters(
        labels=labels.astype(np.int64),
        flipped=flips.astype(bool),
        center_g=cg[order],
        center_R=cR[order],
        representative=representative[order],
        size=size,
        mean_success=mean_success,
        sum_sq=sum_sq,
        seed=int(seed),
        rho=float(rho),
    )
