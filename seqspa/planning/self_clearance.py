"""The exact self-collision check of a sampled trajectory: the robot's checked geometry pairs
(:func:`seqspa.self_collision.self_collision_pairs`) at every sample, on coal's meshes.

A lower bound of each pair's distance is carried from its last coal query: the distance at the query,
minus ``sum_k R_k |q_k - q_k(query)|`` with the pair's Lipschitz constants ``R`` (m/rad; only the joints
between the two bodies count, so a pair that moves as one costs nothing), or the bounding-sphere gap
of the two geometries where that is larger. A query is made at the first sample where the bound falls
below :data:`SELF_CLEARANCE_CAP_M`: the distance of the two geometries' convex hulls (a lower bound
of the meshes', about 10 us), then only where that is below the cap coal's collision test of the
meshes with that margin (about 0.1 ms), and coal's exact mesh distance only when it hits (about
1 ms). So every sample is checked, and the smallest distance is exact wherever it is below the cap.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from seqspa.self_collision import SelfCollisionPairs

__all__ = ["SELF_CLEARANCE_CAP_M", "min_self_clearance"]

SELF_CLEARANCE_CAP_M = 0.01  # self clearances above this are reported as this value, m


def min_self_clearance(
    checker, pairs: SelfCollisionPairs, q: NDArray[np.float64], positions: NDArray[np.float64]
) -> tuple[float, int]:
    """The smallest distance between the checked pairs over the samples, m (capped at
    :data:`SELF_CLEARANCE_CAP_M`; the first distance <= 0 found when the robot touches itself), and
    the number of coal queries made.

    Args:
        checker: the :class:`~seqspa.collision_check.ExactCollisionChecker` the pairs index.
        pairs: the checked pairs.
        q: (K, 6) joint samples, rad.
        positions: (K, n_geometry, 3) world positions of every geometry frame at the samples, m
            (:meth:`ExactCollisionChecker.placements_along`).
    """
    cap = SELF_CLEARANCE_CAP_M
    n_samples = len(q)
    if not pairs.pairs or n_samples == 0:
        return cap, 0
    first = np.array([i for i, _ in pairs.pairs])
    second = np.array([j for _, j in pairs.pairs])
    spheres = (
        np.linalg.norm(positions[:, first] - positions[:, second], axis=2)
        - pairs.reach_m[first]
        - pairs.reach_m[second]
    )  # (K, n_pairs): a lower bound of each pair's distance at each sample
    best, queries, placed_at = cap, 0, -1
    for p, (i, j) in enumerate(pairs.pairs):
        rates = pairs.lipschitz[p]
        k = int(np.argmax(spheres[:, p] < cap)) if np.any(spheres[:, p] < cap) else n_samples
        while k < n_samples:
            if placed_at != k:
                checker.update(q[k])
                placed_at = k
            bound = checker.hull_distance(i, j)
            queries += 1
            if bound < cap:  # the hulls are near: ask the meshes
                hit, _ = checker.pair_collides(i, j, cap)
                bound = cap  # no hit: the pair is at least cap apart
                queries += 1
                if hit:
                    bound = checker.pair_distance(i, j)
                    queries += 1
                    best = min(best, bound)
                    if best <= 0.0:
                        return best, queries
            carried = bound - np.abs(q[k + 1 :] - q[k]) @ rates
            low = np.maximum(carried, spheres[k + 1 :, p]) < cap
            k = k + 1 + int(np.argmax(low)) if np.any(low) else n_samples
    return best, queries
