"""A body's surface as seen by registration: seeded samples with outward normals, a KD-tree, and the
yaw symmetry of the shape (a cylinder's yaw cannot be measured, a box's only modulo 180 deg).

Everything in the body's own frame (the object frame O, or a box's centre frame), m.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["SurfaceModel", "yaw_error"]

_SYMMETRY_ORDERS = (4, 2)  # discrete yaw symmetries checked (after the continuous one), k-fold
_CONTINUOUS_PROBES_RAD = (0.37, 1.11, 2.03)  # yaws at which a continuously symmetric shape is unchanged


def _box_mesh(half_extents: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
    """A box's 8 vertices (m) and 12 outward (counter-clockwise) triangles."""
    signs = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)], dtype=np.float64)
    faces = np.array(
        [
            [0, 1, 3], [0, 3, 2], [4, 6, 7], [4, 7, 5],  # -x, +x
            [0, 4, 5], [0, 5, 1], [2, 3, 7], [2, 7, 6],  # -y, +y
            [0, 2, 6], [0, 6, 4], [1, 5, 7], [1, 7, 3],  # -z, +z
        ],
        dtype=np.int64,
    )  # fmt: skip
    return signs * half_extents, faces


def _sample(
    vertices: NDArray[np.float64], faces: NDArray[np.int64], n: int, rng: np.random.Generator
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """n area-uniform surface points (n, 3) m and their faces' unit normals (n, 3)."""
    a, b, c = vertices[faces[:, 0]], vertices[faces[:, 1]], vertices[faces[:, 2]]
    cross = np.cross(b - a, c - a)
    area = 0.5 * np.linalg.norm(cross, axis=1)
    keep = area > 1e-12
    a, b, c, cross, area = a[keep], b[keep], c[keep], cross[keep], area[keep]
    chosen = rng.choice(len(area), size=n, p=area / area.sum())
    u, v = rng.random(n), rng.random(n)
    flip = u + v > 1.0
    u[flip], v[flip] = 1.0 - u[flip], 1.0 - v[flip]
    points = a[chosen] + u[:, None] * (b - a)[chosen] + v[:, None] * (c - a)[chosen]
    normals = cross[chosen] / np.linalg.norm(cross[chosen], axis=1, keepdims=True)
    return points, normals


def _rot_z(angle: float) -> NDArray[np.float64]:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


@dataclass(frozen=True)
class SurfaceModel:
    """Surface samples of a rigid body in its own frame.

    Attributes:
        points: (n, 3) surface samples, m.  normals: (n, 3) their outward unit normals.
        symmetry: yaw symmetry about the frame's z axis: 0 continuous (a cylinder), k >= 1 k-fold
            (1: none, 2: a box's 180 deg).
        radius_m: the largest distance of a sample from the origin, m.
    """

    points: NDArray[np.float64]
    normals: NDArray[np.float64]
    symmetry: int
    radius_m: float
    tree: object = field(repr=False, compare=False)

    @classmethod
    def from_mesh(
        cls, vertices: ArrayLike, faces: ArrayLike, n_samples: int = 3000, seed: int = 0
    ) -> SurfaceModel:
        """Samples of a closed triangle mesh (vertices (v, 3) m, counter-clockwise faces (f, 3)).

        Raises:
            ValueError: fewer than 100 samples, or a mesh without area.
        """
        from scipy.spatial import cKDTree

        if int(n_samples) < 100:
            raise ValueError(f"SurfaceModel n_samples must be >= 100, got {n_samples}")
        v = np.asarray(vertices, dtype=np.float64).reshape(-1, 3)
        f = np.asarray(faces, dtype=np.int64).reshape(-1, 3)
        if len(f) == 0 or not np.all(np.isfinite(v)):
            raise ValueError("SurfaceModel needs a mesh with finite vertices and at least one face")
        rng = np.random.default_rng([2101, int(seed)])
        points, normals = _sample(v, f, int(n_samples), rng)
        check, _ = _sample(v, f, 4 * int(n_samples), rng)  # an independent, denser set for the symmetry
        tree = cKDTree(points)
        symmetry = _yaw_symmetry(tree, check)
        return cls(points, normals, symmetry, float(np.linalg.norm(points, axis=1).max()), tree)

    @classmethod
    def box(cls, half_extents: ArrayLike, n_samples: int = 1500, seed: int = 0) -> SurfaceModel:
        """Samples of a box of half sizes (3,) m about its centre.

        Raises:
            ValueError: a non-positive or non-finite half size.
        """
        half = np.asarray(half_extents, dtype=np.float64).reshape(3)
        if not np.all(np.isfinite(half)) or np.any(half <= 0.0):
            raise ValueError(f"SurfaceModel.box half_extents must be finite and > 0, got {half}")
        vertices, faces = _box_mesh(half)
        return cls.from_mesh(vertices, faces, n_samples, seed)


def _yaw_symmetry(tree, check: NDArray[np.float64]) -> int:
    """0 (continuous), 4, 2 or 1: the yaw rotations under which the sampled surface is unchanged.

    The shape is unchanged by a yaw when the rotated independent samples lie as near the model's
    samples as unrotated ones do (mean nearest distance within 30 % + 0.3 mm)."""
    baseline = float(np.mean(tree.query(check)[0]))
    limit = 1.3 * baseline + 3e-4

    def unchanged(angle: float) -> bool:
        return float(np.mean(tree.query(check @ _rot_z(angle).T)[0])) <= limit

    if all(unchanged(a) for a in _CONTINUOUS_PROBES_RAD):
        return 0
    for order in _SYMMETRY_ORDERS:
        if all(unchanged(2.0 * math.pi * k / order) for k in range(1, order)):
            return order
    return 1


def yaw_error(estimated_yaw: float, true_yaw: float, symmetry: int) -> float | None:
    """|estimated - true| yaw wrapped to [0, pi / k] for a k-fold symmetric shape, rad; None when
    the shape is continuously symmetric (its yaw is not observable)."""
    if symmetry == 0:
        return None
    period = 2.0 * math.pi / max(1, symmetry)
    difference = (estimated_yaw - true_yaw) % period
    return float(min(difference, period - difference))
