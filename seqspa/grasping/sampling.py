"""Antipodal grasp candidates on an object's surface (METHOD.md section 2.2).

Surface points p1 are drawn uniformly by area; a ray from just inside p1 along the inward normal -n1
finds "the other side" p2 (its first hit, which is right on concave parts too; a ray that misses, as
on open scanned meshes, drops the sample). The pair is kept if its length l fits the gripper and the
contact axis a = (p2 - p1)/l lies inside the friction cone of contact 2 (contact 1 is on its axis by
construction): angle(a, n2) <= atan(mu). Each pair gives one grasp per rotation u about a, anchored at
the top-down approach, and a grasp survives only if the *open* gripper touches neither the object
(its convex hull, or a concave object's convex parts, so rims and handles are candidates) nor the
support plane.

Grasps use the 4-number representation of METHOD.md section 2.1: the fixed jaw (pad) width w, the
opening l, the centre g = (p1 + p2)/2 and the rotation u in [-pi/3, pi/3] about the contact axis.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from seqspa.grasping.diagnosis import explain
from seqspa.grasping.gripper import GripperModel, load_gripper
from seqspa.grasping.object_collider import ObjectCollider
from seqspa.objects import ObjectModel

log = logging.getLogger("seqspa")

BOX_CORNERS = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)], dtype=np.float64)


@dataclass(frozen=True)
class SamplingSettings:
    """Antipodal sampling (METHOD.md section 2.2); defaults are the spec's."""

    n_surface_points: int = 10_000  # N_raw surface samples p1, uniform by area
    ray_offset_m: float = 1e-4  # epsilon: rays start at p1 - epsilon n1, m
    min_opening_m: float = 0.005  # l_min, m
    max_opening_m: float = 0.075  # l_max = 0.085 m stroke - 1 cm free opening, m
    friction_coefficient: float = 0.5  # mu of the antipodal cone check (half angle atan mu = 26.6 deg)
    rotations_rad: tuple[float, ...] = field(
        default_factory=lambda: tuple(math.radians(d) for d in (-60, -40, -20, 0, 20, 40, 60))
    )  # the u grid about the contact axis, rad (the seed's range [-pi/3, pi/3])
    vertical_axis_cos: float = math.cos(math.radians(15.0))  # |a . e_z| above this: reference e_x, not -e_z
    plane_clearance_m: float = 0.002  # the open gripper must stay this far above the support plane, m
    seed: int = 0  # seed of the surface sampling

    def __post_init__(self) -> None:
        if self.n_surface_points < 1:
            raise ValueError(f"SamplingSettings.n_surface_points must be >= 1, got {self.n_surface_points}")
        if not 0.0 < self.min_opening_m < self.max_opening_m:
            raise ValueError(
                f"SamplingSettings: need 0 < min_opening_m < max_opening_m, got "
                f"{self.min_opening_m}, {self.max_opening_m}"
            )
        if self.friction_coefficient <= 0.0:
            raise ValueError(
                f"SamplingSettings.friction_coefficient must be > 0, got {self.friction_coefficient}"
            )


@dataclass(frozen=True)
class GraspCandidates:
    """n grasp candidates in the object frame O.

    Attributes:
        T_OG: (n, 4, 4) TCP poses (z_G approach, y_G = contact axis a).
        g: (n, 3) grasp centres, m.
        axis: (n, 3) unit contact axes a (from contact 1 to contact 2).
        u: (n,) rotation about the axis, rad.
        l: (n,) opening = contact distance, m.
        contacts: (n, 2, 3) p1, p2, m.
        cone_angle: (n,) angle(a, n2), rad (<= atan mu).
        counts: how many samples survived each stage (for logs and metadata).
    """

    T_OG: NDArray[np.float64]
    g: NDArray[np.float64]
    axis: NDArray[np.float64]
    u: NDArray[np.float64]
    l: NDArray[np.float64]  # noqa: E741 - the spec's name
    contacts: NDArray[np.float64]
    cone_angle: NDArray[np.float64]
    counts: dict[str, int]

    def __len__(self) -> int:
        return len(self.u)

    def subset(self, index: NDArray[np.int64]) -> GraspCandidates:
        """The candidates at ``index`` (same counts)."""
        return GraspCandidates(
            self.T_OG[index],
            self.g[index],
            self.axis[index],
            self.u[index],
            self.l[index],
            self.contacts[index],
            self.cone_angle[index],
            dict(self.counts),
        )


def grasp_frames(
    axis: NDArray[np.float64], u: NDArray[np.float64], vertical_axis_cos: float
) -> NDArray[np.float64]:
    """Gripper rotations R_OG (n, 3, 3) for contact axes (n, 3) and rotations u (n,), rad.

    y_G = a; z_0 = the top-down reference -e_z projected off a (e_x when a is within acos(
    ``vertical_axis_cos``) of vertical); z_G = cos u z_0 + sin u (a x z_0); x_G = y_G x z_G.
    """
    a = axis / np.linalg.norm(axis, axis=1, keepdims=True)
    ref = np.tile([0.0, 0.0, -1.0], (len(a), 1))
    ref[np.abs(a[:, 2]) > vertical_axis_cos] = (1.0, 0.0, 0.0)
    z0 = ref - np.sum(ref * a, axis=1, keepdims=True) * a
    z0 /= np.linalg.norm(z0, axis=1, keepdims=True)
    side = np.cross(a, z0)
    z = np.cos(u)[:, None] * z0 + np.sin(u)[:, None] * side
    x = np.cross(a, z)
    return np.stack([x, a, z], axis=2)


def open_gripper_clearance(
    obj: ObjectModel,
    T_OG: NDArray[np.float64],
    gripper: GripperModel,
    plane_clearance_m: float,
    stroke_m: float | None = None,
) -> tuple[NDArray[np.bool_], NDArray[np.bool_]]:
    """Which gripper poses (n, 4, 4) in O keep the open gripper (above the support, off the object).

    The support plane is the object's bottom (z = ``obj.bottom_z`` in O, the object upright); the
    object is its collision shape (:class:`~seqspa.grasping.object_collider.ObjectCollider`: the hull,
    or a concave object's convex parts). Returns (above_support (n,), clear (n,)): clear implies
    above_support (the object is only tested for the poses above the support).
    """
    centers, halves = gripper.boxes(gripper.max_stroke_m if stroke_m is None else stroke_m)
    rotations = T_OG[:, :3, :3]
    world_centers = np.einsum("nij,bj->nbi", rotations, centers) + T_OG[:, None, :3, 3]  # (n, b, 3)
    corners = BOX_CORNERS[None, :, :] * halves[:, None, :]  # (b, 8, 3)
    corner_z = world_centers[:, :, None, 2] + np.einsum("nj,bkj->nbk", rotations[:, 2, :], corners)
    above = corner_z.min(axis=(1, 2)) >= obj.bottom_z + plane_clearance_m
    clear = above.copy()

    collider = ObjectCollider(obj)
    for i in np.flatnonzero(clear):
        clear[i] = not any(
            collider.box_touches(half, rotations[i], world_centers[i, b]) for b, half in enumerate(halves)
        )
    return above, clear


def _ray_first_hits(mesh, origins: NDArray[np.float64], directions: NDArray[np.float64]):
    """(ray index, triangle index) of the first hit of each ray that hits (embree if installed)."""
    _, index_ray, index_tri = mesh.ray.intersects_location(origins, directions, multiple_hits=False)
    return np.asarray(index_ray, dtype=np.int64), np.asarray(index_tri, dtype=np.int64)


def sample_antipodal(
    obj: ObjectModel,
    settings: SamplingSettings | None = None,
    gripper: GripperModel | None = None,
) -> GraspCandidates:
    """Antipodal grasp candidates of an object (METHOD.md section 2.2, steps 1-7).

    Raises:
        GraspBuildError: (a ValueError) a step leaves no candidate: no ray finds the other side, no
            surface pair fits between l_min and l_max (the object is too large, or too thin, for the
            gripper anywhere), none is antipodal, or none leaves the open gripper collision-free. It
            names the step and carries the counts.
    """
    import trimesh

    settings = settings or SamplingSettings()
    gripper = gripper or load_gripper()
    max_opening = min(settings.max_opening_m, gripper.max_opening_m)
    mesh = obj.mesh()
    points, faces = trimesh.sample.sample_surface(mesh, settings.n_surface_points, seed=settings.seed)
    normals = np.asarray(mesh.face_normals)[faces]
    origins = points - settings.ray_offset_m * normals
    hit_ray, hit_tri = _ray_first_hits(mesh, origins, -normals)
    counts = {"surface_points": int(len(points)), "ray_hits": int(len(hit_ray))}

    # Exact float64 hit points on the hit triangles' planes (embree works in float32).
    p1, d = points[hit_ray], -normals[hit_ray]
    n2 = np.asarray(mesh.face_normals)[hit_tri]
    v0 = np.asarray(mesh.vertices)[np.asarray(mesh.faces)[hit_tri, 0]]
    denominator = np.sum(n2 * d, axis=1)
    ok = np.abs(denominator) > 1e-9
    t = np.where(ok, np.sum(n2 * (v0 - origins[hit_ray]), axis=1) / np.where(ok, denominator, 1.0), 0.0)
    p2 = origins[hit_ray] + t[:, None] * d
    length = np.linalg.norm(p2 - p1, axis=1)
    fits = ok & (length >= settings.min_opening_m) & (length <= max_opening)
    counts["opening_fits"] = int(fits.sum())
    if not fits.any():
        shortest = float(length[ok].min()) if ok.any() else float("nan")
        raise explain(
            obj.name,
            counts,
            1,
            headline=f"object {obj.name!r} cannot be grasped by {gripper.name}: "
            + (
                "no ray from the surface inwards found the other side"
                if not ok.any()
                else f"no antipodal surface pair has an opening within [{settings.min_opening_m}, "
                f"{max_opening:.3f}] m (smallest through-thickness found: {shortest:.3f} m; object extents "
                f"{np.round(obj.extents, 3).tolist()} m)"
            ),
        )
    axis = (p2 - p1) / np.where(length > 0, length, 1.0)[:, None]
    cos_cone = np.sum(axis * n2, axis=1)
    antipodal = fits & (cos_cone >= math.cos(math.atan(settings.friction_coefficient)))
    counts["antipodal"] = int(antipodal.sum())
    if not antipodal.any():
        raise explain(
            obj.name,
            counts,
            1,
            headline=f"object {obj.name!r}: none of the {counts['opening_fits']} surface pairs that fit the "
            f"stroke lies inside the friction cone (mu {settings.friction_coefficient})",
        )
    keep = np.flatnonzero(antipodal)
    p1, p2, axis, length = p1[keep], p2[keep], axis[keep], length[keep]
    cone = np.arccos(np.clip(cos_cone[keep], -1.0, 1.0))

    n_u = len(settings.rotations_rad)
    u = np.tile(np.asarray(settings.rotations_rad, dtype=np.float64), len(keep))
    rep = np.repeat(np.arange(len(keep)), n_u)
    rotations = grasp_frames(axis[rep], u, settings.vertical_axis_cos)
    centers = 0.5 * (p1 + p2)[rep]
    T_OG = np.zeros((len(rep), 4, 4))
    T_OG[:, :3, :3] = rotations
    T_OG[:, :3, 3] = centers
    T_OG[:, 3, 3] = 1.0
    counts["orientations"] = int(len(rep))
    above, clear = open_gripper_clearance(obj, T_OG, gripper, settings.plane_clearance_m)
    counts["clear_of_support"] = int(above.sum())
    counts["collision_free"] = int(clear.sum())
    log.info("grasp sampling %s: %s", obj.name, counts)
    if not clear.any():
        raise explain(
            obj.name,
            counts,
            1,
            headline=f"object {obj.name!r}: none of the {len(rep)} antipodal grasps leaves the open gripper "
            "collision-free (object too large for the gripper, or too close to the support plane)",
            fill=obj.fill,
            parts=len(obj.collision_parts),
        )
    idx = rep[clear]
    return GraspCandidates(
        T_OG=T_OG[clear],
        g=centers[clear],
        axis=axis[idx],
        u=u[clear],
        l=length[idx],
        contacts=np.stack([p1[idx], p2[idx]], axis=1),
        cone_angle=cone[idx],
        counts=counts,
    )
