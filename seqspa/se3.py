"""Rigid-body (SE(3)) helpers: the one place for poses, rotations and quaternions (METHOD.md section 0).

Poses are 4x4 homogeneous matrices; rotations 3x3 with the frame's axes as columns; angles in rad;
quaternions (x, y, z, w). Used by the grasping, simulation, perception and benchmark modules.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

SYMMETRY = np.diag([-1.0, -1.0, 1.0])
"""S: the parallel-jaw gripper's symmetry, a rotation of pi about z_G. T and T S are the same grasp."""

SYMMETRY_POSE = np.diag([-1.0, -1.0, 1.0, 1.0])
"""S as a 4x4 pose (no translation)."""


def pose(rotation: ArrayLike, position: ArrayLike) -> NDArray[np.float64]:
    """The 4x4 pose with a (3, 3) rotation and a (3,) position (m)."""
    out = np.eye(4)
    out[:3, :3] = rotation
    out[:3, 3] = position
    return out


def translation(x: float, y: float, z: float) -> NDArray[np.float64]:
    """Trans(x, y, z) as a 4x4 pose (m)."""
    out = np.eye(4)
    out[:3, 3] = (x, y, z)
    return out


def invert(transform: NDArray[np.float64]) -> NDArray[np.float64]:
    """The inverse of a 4x4 rigid pose (or a stack (..., 4, 4) of them)."""
    out = np.zeros_like(transform)
    rt = np.swapaxes(transform[..., :3, :3], -1, -2)
    out[..., :3, :3] = rt
    out[..., :3, 3] = -np.einsum("...ij,...j->...i", rt, transform[..., :3, 3])
    out[..., 3, 3] = 1.0
    return out


def cross3(a: NDArray[np.float64], b: NDArray[np.float64]) -> NDArray[np.float64]:
    """a x b of two (3,) vectors: ``np.cross``'s products and differences, without its general
    machinery (~1 us instead of ~15)."""
    a0, a1, a2 = float(a[0]), float(a[1]), float(a[2])
    b0, b1, b2 = float(b[0]), float(b[1]), float(b[2])
    return np.array([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0])


def rot_z(angle: float) -> NDArray[np.float64]:
    """The rotation (3, 3) of ``angle`` rad about z."""
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def rot_y(angle: float) -> NDArray[np.float64]:
    """The rotation (3, 3) of ``angle`` rad about y."""
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def yaw_of(rotation: NDArray[np.float64]) -> float:
    """The yaw (rad, about z) of a rotation (3, 3): the angle of its x axis in the xy plane."""
    return math.atan2(rotation[1, 0], rotation[0, 0])


def rotation_about(axis: ArrayLike, angle: float) -> NDArray[np.float64]:
    """Rodrigues: the rotation (3, 3) of ``angle`` rad about the unit ``axis`` (3,)."""
    k = np.asarray(axis, dtype=np.float64)
    k = k / np.linalg.norm(k)
    kx = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
    return np.eye(3) + np.sin(angle) * kx + (1.0 - np.cos(angle)) * (kx @ kx)


def rotvec_to_matrix(rotvec: ArrayLike) -> NDArray[np.float64]:
    """The rotation (3, 3) of an axis-angle vector (3,), rad."""
    v = np.asarray(rotvec, dtype=np.float64)
    angle = float(np.linalg.norm(v))
    if angle < 1e-12:
        return np.eye(3)
    return rotation_about(v / angle, angle)


def _clip_cos(trace: NDArray[np.float64]) -> NDArray[np.float64]:
    return np.clip(0.5 * (trace - 1.0), -1.0, 1.0)


def angle_between(ra: ArrayLike, rb: ArrayLike) -> NDArray[np.float64] | float:
    """theta(R_a, R_b): the geodesic angle (rad, in [0, pi]); broadcasts over leading axes (..., 3, 3)."""
    a = np.asarray(ra, dtype=np.float64)
    b = np.asarray(rb, dtype=np.float64)
    trace = np.sum(a * b, axis=(-2, -1))
    out = np.arccos(_clip_cos(trace))
    return float(out) if np.ndim(out) == 0 else out


def symmetric_traces(ra: ArrayLike, rb: ArrayLike) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """tr(R_a^T R_b) and tr((R_a S)^T R_b), broadcast over leading axes (..., 3, 3)."""
    a = np.asarray(ra, dtype=np.float64)
    b = np.asarray(rb, dtype=np.float64)
    columns = np.sum(a * b, axis=-2)  # (..., 3): column-wise dot products
    plain = columns.sum(axis=-1)
    flipped = -columns[..., 0] - columns[..., 1] + columns[..., 2]
    return plain, flipped


def symmetric_angle(ra: ArrayLike, rb: ArrayLike) -> NDArray[np.float64] | float:
    """theta_s(R_a, R_b) = min(theta(R_a, R_b), theta(R_a S, R_b)), rad; broadcasts (..., 3, 3)."""
    plain, flipped = symmetric_traces(ra, rb)
    out = np.arccos(_clip_cos(np.maximum(plain, flipped)))
    return float(out) if np.ndim(out) == 0 else out


def project_to_so3(matrix: ArrayLike) -> NDArray[np.float64]:
    """Proj_SO3(M) = U diag(1, 1, det(U V^T)) V^T, the rotation nearest M (3, 3) in Frobenius norm."""
    u, _, vt = np.linalg.svd(np.asarray(matrix, dtype=np.float64))
    d = np.sign(np.linalg.det(u @ vt)) or 1.0
    return u @ np.diag([1.0, 1.0, d]) @ vt


def quaternion_xyzw(rotation: ArrayLike) -> tuple[float, float, float, float]:
    """The unit quaternion (x, y, z, w) of a rotation (3, 3)."""
    from scipy.spatial.transform import Rotation

    x, y, z, w = Rotation.from_matrix(np.asarray(rotation, dtype=np.float64)).as_quat()
    return float(x), float(y), float(z), float(w)


def matrix_from_xyzw(quaternion: ArrayLike) -> NDArray[np.float64]:
    """The rotation (3, 3) of a quaternion (x, y, z, w)."""
    from scipy.spatial.transform import Rotation

    return Rotation.from_quat(np.asarray(quaternion, dtype=np.float64)).as_matrix()
