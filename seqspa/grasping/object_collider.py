"""Boxes against an object's collision shape (coal): its convex hull, or its convex parts.

The open-gripper checks of the sampler and the pregrasp filter ask, for thousands of gripper poses,
whether a box touches the object. A convex object is its hull. A concave object is the union of its
convex parts (:mod:`seqspa.decomposition`), each inside the hull: a box clear of the hull is clear of
every part, and a part is only tested when the box's bounding sphere reaches the part's.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from seqspa.decomposition import ConvexPart
from seqspa.objects import ObjectModel


def convex_shape(part: ConvexPart):
    """A coal ``Convex`` of (vertices (n, 3) m, triangles (m, 3))."""
    import coal

    vertices, faces = part
    points = coal.StdVec_Vec3s()
    for vertex in vertices:
        points.append(np.asarray(vertex, dtype=np.float64))
    triangles = coal.StdVec_Triangle()
    for a, b, c in faces:
        triangles.append(coal.Triangle(int(a), int(b), int(c)))
    return coal.Convex(points, triangles)


class ObjectCollider:
    """Collision queries of boxes against one object, in its frame O.

    Args:
        obj: the object: boxes hit its convex hull, or its ``collision_parts`` when it has them.
    """

    def __init__(self, obj: ObjectModel) -> None:
        import coal

        self._coal = coal
        self._hull = convex_shape((obj.hull_vertices, obj.hull_faces))
        self._parts = [convex_shape(part) for part in obj.collision_parts]
        centers = [0.5 * (v.min(axis=0) + v.max(axis=0)) for v, _ in obj.collision_parts]
        self._part_centers = np.array(centers, dtype=np.float64).reshape(-1, 3)
        self._part_radii = np.array(
            [
                np.linalg.norm(v - c, axis=1).max()
                for (v, _), c in zip(obj.collision_parts, centers, strict=True)
            ]
        )
        self._boxes: dict[tuple[float, ...], object] = {}
        self._identity = coal.Transform3s()
        self._transform = coal.Transform3s()
        self._request, self._result = coal.CollisionRequest(), coal.CollisionResult()

    @property
    def n_parts(self) -> int:
        """Convex parts (0: the hull is the shape)."""
        return len(self._parts)

    def _collide(self, box, shape) -> bool:
        self._result.clear()
        return bool(
            self._coal.collide(box, self._transform, shape, self._identity, self._request, self._result)
        )

    def box_touches(
        self, half_extents: NDArray[np.float64], rotation: NDArray[np.float64], center: NDArray[np.float64]
    ) -> bool:
        """Whether a box (half sizes (3,) m, rotation (3, 3) and centre (3,) in O) touches the object."""
        key = tuple(float(h) for h in half_extents)
        box = self._boxes.get(key)
        if box is None:
            box = self._boxes[key] = self._coal.Box(*(2.0 * np.asarray(half_extents, dtype=np.float64)))
        self._transform.setRotation(np.asarray(rotation, dtype=np.float64))
        self._transform.setTranslation(np.asarray(center, dtype=np.float64))
        if not self._collide(box, self._hull):
            return False
        if not self._parts:
            return True
        reach = self._part_radii + float(np.linalg.norm(half_extents))
        near = np.flatnonzero(np.linalg.norm(self._part_centers - center, axis=1) <= reach)
        return any(self._collide(box, self._parts[k]) for k in near)
