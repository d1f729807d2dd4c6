"""Point-to-plane ICP of measured points to a :class:`~seqspa.perception.surface_model.SurfaceModel`,
in four degrees of freedom: position and the yaw about the body's own z axis (an upright body on a
belt; the tilt of the initial pose is kept).

Each iteration takes the points into the body frame under the current pose, pairs each with the
nearest of its k nearest model samples whose normal faces the camera (the back of the body is never
seen), drops pairs farther than the iteration's gate, and solves the linearised point-to-plane least
squares with Huber weights and a small damping. A shape symmetric under every yaw (a cylinder:
``SurfaceModel.symmetry == 0``) keeps the initial yaw: it is not observable, and letting the facets
of its mesh pull it around would make the loop's yaw prediction turn the grasp with it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from seqspa.perception.surface_model import SurfaceModel

__all__ = ["IcpFit", "IcpSettings", "register"]


@dataclass(frozen=True)
class IcpSettings:
    """Point-to-plane ICP (units on every field)."""

    max_iterations: int = 30  # iterations at most
    coarse_iterations: int = 8  # iterations with the wide gate before the narrow one
    coarse_gate_m: float = 0.03  # pairs farther apart than this are dropped at first, m
    fine_gate_m: float = 0.01  # ... and then, m
    huber_m: float = 0.004  # point-to-plane residuals beyond this get Huber's smaller weight, m
    neighbours: int = 6  # model samples looked at per point (the nearest one facing the camera wins)
    damping: float = 1e-6  # Levenberg damping of the normal equations, relative to their trace
    tolerance_m: float = 1e-5  # stop when a step moves the points less than this, m
    inlier_m: float = 0.008  # a point nearer the model than this counts as an inlier (quality), m

    def __post_init__(self) -> None:
        if not (self.max_iterations >= 1 and self.neighbours >= 1 and self.coarse_iterations >= 0):
            raise ValueError("IcpSettings.max_iterations and neighbours must be >= 1, coarse_iterations >= 0")
        for name in ("coarse_gate_m", "fine_gate_m", "huber_m", "tolerance_m", "inlier_m"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0.0):
                raise ValueError(f"IcpSettings.{name} must be finite and > 0, got {value}")
        if not (math.isfinite(self.damping) and self.damping >= 0.0):
            raise ValueError(f"IcpSettings.damping must be finite and >= 0, got {self.damping}")


@dataclass(frozen=True)
class IcpFit:
    """The result of one registration.

    Attributes:
        pose: (4, 4) world_T_body.
        rms_m: root mean square point-to-plane residual of the inliers, m (inf: none).
        inlier_fraction: share of the points within ``inlier_m`` of the model (0..1).
        n_points: points given.  iterations: iterations run.
        cost_m2: truncated mean square residual over all points: an inlier's point-to-plane residual
            squared, ``inlier_m`` squared for any other point, m^2 (lower is better; it ranks fits of
            the same points from different starts).
    """

    pose: NDArray[np.float64]
    rms_m: float
    inlier_fraction: float
    n_points: int
    iterations: int
    cost_m2: float = math.inf


def _pairs(
    local: NDArray[np.float64],
    model: SurfaceModel,
    view_local: NDArray[np.float64],
    k: int,
) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
    """For each body-frame point (n, 3): the distance to and index of its nearest model sample among
    the k nearest whose normal faces the viewpoint (inf / -1: none does)."""
    k = min(k, len(model.points))
    distance, index = model.tree.query(local, k=k)  # type: ignore[attr-defined]
    distance, index = np.asarray(distance).reshape(len(local), k), np.asarray(index).reshape(len(local), k)
    to_view = view_local - model.points[index]  # (n, k, 3)
    facing = np.einsum("nkj,nkj->nk", model.normals[index], to_view) > 0.0
    first = np.argmax(facing, axis=1)
    rows = np.arange(len(local))
    found = facing[rows, first]
    return np.where(found, distance[rows, first], np.inf), np.where(found, index[rows, first], -1)


def register(
    points: ArrayLike,
    model: SurfaceModel,
    initial_pose: ArrayLike,
    view_point: ArrayLike,
    settings: IcpSettings | None = None,
) -> IcpFit:
    """Register world points (n, 3) m of one body to its surface model from ``initial_pose`` (4, 4)
    world_T_body; ``view_point`` (3,) m is the camera centre in the world.

    Raises:
        ValueError: points not (n, 3) with n >= 4, a non-finite point or pose.
    """
    s = settings or IcpSettings()
    p = np.asarray(points, dtype=np.float64)
    pose = np.array(initial_pose, dtype=np.float64)
    if p.ndim != 2 or p.shape[1] != 3 or len(p) < 4:
        raise ValueError(f"register: points must be (n, 3) with n >= 4, got shape {p.shape}")
    if pose.shape != (4, 4) or not np.all(np.isfinite(pose)) or not np.all(np.isfinite(p)):
        raise ValueError("register: points and initial_pose (4, 4) must be finite")
    eye = np.asarray(view_point, dtype=np.float64).reshape(3)
    rotation, position = pose[:3, :3].copy(), pose[:3, 3].copy()
    iterations = 0
    for iteration in range(s.max_iterations):
        iterations = iteration + 1
        local = (p - position) @ rotation  # body frame
        view_local = (eye - position) @ rotation
        distance, index = _pairs(local, model, view_local, s.neighbours)
        gate = s.coarse_gate_m if iteration < s.coarse_iterations else s.fine_gate_m
        keep = distance <= gate
        if np.count_nonzero(keep) < 4:
            break
        src, dst, normal = local[keep], model.points[index[keep]], model.normals[index[keep]]
        # d(residual) / d(yaw about z, dx, dy, dz) of residual = n . (Rz(w) src + delta - dst)
        jacobian = np.column_stack([normal[:, 1] * src[:, 0] - normal[:, 0] * src[:, 1], normal])
        residual = np.einsum("ij,ij->i", normal, src - dst)
        weight = np.minimum(1.0, s.huber_m / np.maximum(np.abs(residual), 1e-12))
        if model.symmetry == 0:  # a yaw-symmetric shape: its yaw is not observable, it is kept
            jacobian[:, 0] = 0.0
        normal_matrix = jacobian.T @ (weight[:, None] * jacobian)
        normal_matrix += s.damping * max(float(np.trace(normal_matrix)), 1e-12) * np.eye(4)
        if model.symmetry == 0:
            normal_matrix[0, 0] = 1.0
        step = -np.linalg.solve(normal_matrix, jacobian.T @ (weight * residual))
        c, sn = math.cos(step[0]), math.sin(step[0])
        delta_rotation = np.array([[c, -sn, 0.0], [sn, c, 0.0], [0.0, 0.0, 1.0]])
        # body coordinates move by x -> Rz x + delta: world_T_body becomes world_T_body (Rz, delta)^-1
        rotation = rotation @ delta_rotation.T
        position = position - rotation @ step[1:]
        moved = abs(step[0]) * model.radius_m + float(np.linalg.norm(step[1:]))
        if moved < s.tolerance_m:
            break
    return _quality(p, model, rotation, position, eye, s, iterations)


def _quality(
    p: NDArray[np.float64],
    model: SurfaceModel,
    rotation: NDArray[np.float64],
    position: NDArray[np.float64],
    eye: NDArray[np.float64],
    s: IcpSettings,
    iterations: int,
) -> IcpFit:
    """The fit's residual and inlier share at the final pose."""
    local = (p - position) @ rotation
    distance, index = _pairs(local, model, (eye - position) @ rotation, s.neighbours)
    inlier = distance <= s.inlier_m
    pose = np.eye(4)
    pose[:3, :3], pose[:3, 3] = rotation, position
    if not np.any(inlier):
        return IcpFit(pose, math.inf, 0.0, len(p), iterations, s.inlier_m**2)
    plane = np.einsum("ij,ij->i", model.normals[index[inlier]], local[inlier] - model.points[index[inlier]])
    squares = np.minimum(plane**2, s.inlier_m**2)
    cost = float((np.sum(squares) + s.inlier_m**2 * (len(p) - len(plane))) / len(p))
    rms = float(np.sqrt(np.mean(plane**2)))
    return IcpFit(pose, rms, float(np.mean(inlier)), len(p), iterations, cost)
