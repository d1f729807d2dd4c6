"""Independent exact collision checks of the robot against boxes, on the robot's real meshes.

Built on Pinocchio's and coal's Python bindings, loading the same URDF as :class:`seqspa.Robot` but
none of seqspa's C++ code: it is the oracle that every "collision-free" claim of the planner is
checked against (link meshes as coal BVH models, gripper parts as coal boxes).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from seqspa.robot import OrientedBoxes, Robot


def reduced_pinocchio_model(robot: Robot):
    """The robot's URDF loaded and reduced by Pinocchio's Python API, fingers locked as in ``robot``.

    Returns:
        (model, collision geometry model): the 6-joint ``pinocchio.Model`` and its ``GeometryModel``.
    """
    import pinocchio as pin

    full = pin.buildModelFromUrdf(str(robot.urdf_path))
    geometry = pin.buildGeomFromUrdf(full, str(robot.urdf_path), pin.COLLISION)
    q_ref = pin.neutral(full)
    locked = []
    for name in robot.spec.finger_joints:
        joint_id = full.getJointId(name)
        q_ref[full.joints[joint_id].idx_q] = 0.5 * robot.spec.finger_opening_m
        locked.append(joint_id)
    return pin.buildReducedModel(full, geometry, locked, q_ref)


class ExactCollisionChecker:
    """Signed distances between the robot's exact collision geometry and oriented boxes.

    Args:
        robot: the robot whose URDF, joint names and locked finger opening are used.
    """

    def __init__(self, robot: Robot) -> None:
        import coal
        import pinocchio as pin

        self._pin = pin
        self._coal = coal
        self.urdf_path = robot.urdf_path
        self.finger_opening_m = float(robot.spec.finger_opening_m)
        self.model, self.geometry = reduced_pinocchio_model(robot)
        self._data = self.model.createData()
        self._geometry_data = pin.GeometryData(self.geometry)
        self.bodies: tuple[str, ...] = tuple(
            self.model.frames[obj.parentFrame].name for obj in self.geometry.geometryObjects
        )
        self._request = coal.DistanceRequest()
        self._request.enable_signed_distance = True
        self._collision_requests: dict[float, object] = {}  # coal requests by security margin, m
        self._hull_request = coal.DistanceRequest()
        self._hulls: list | None = None  # each geometry's convex hull (a box is its own), made on use
        self.finger_play_m = _finger_play(robot, self.bodies)
        self._boxes: dict[tuple[float, ...], object] = {}  # coal boxes by full size, m

    def update(self, q: ArrayLike) -> None:
        """Place every collision geometry for q (6,), rad."""
        q = np.asarray(q, dtype=np.float64)
        if q.shape != (self.model.nq,) or not np.all(np.isfinite(q)):
            raise ValueError(f"q must be a finite array of shape ({self.model.nq},), got {q.shape}")
        self._pin.updateGeometryPlacements(self.model, self._data, self.geometry, self._geometry_data, q)

    def placements_along(self, q: ArrayLike) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """World positions (K, n_geometry, 3), m, and rotations (K, n_geometry, 3, 3) of every
        geometry's frame at each of the K configurations q (K, 6), rad.

        The chain's forward kinematics vectorized over the samples from Pinocchio's joint placements
        (axis-aligned revolute joints; any other joint falls back to :meth:`update` per sample);
        equal to :meth:`update` + :meth:`placements` to rounding (a tested invariant)."""
        q = np.asarray(q, dtype=np.float64)
        if q.ndim != 2 or q.shape[1] != self.model.nq or not np.all(np.isfinite(q)):
            raise ValueError(f"q must be a finite array of shape (K, {self.model.nq}), got {q.shape}")
        axes = {"JointModelRX": 0, "JointModelRY": 1, "JointModelRZ": 2}
        model = self.model
        if any(model.joints[i].shortname() not in axes for i in range(1, model.njoints)):
            per_sample = [self._placed(q_t) for q_t in q]
            return np.array([p for p, _ in per_sample]), np.array([r for _, r in per_sample])
        n = len(q)
        joint_rotations = [np.broadcast_to(np.eye(3), (n, 3, 3))]
        joint_positions = [np.zeros((n, 3))]
        for i in range(1, model.njoints):
            placement = model.jointPlacements[i]
            parent_r, parent_p = joint_rotations[model.parents[i]], joint_positions[model.parents[i]]
            rotation = parent_r @ placement.rotation
            angle = q[:, model.joints[i].idx_q]
            c, s_ = np.cos(angle), np.sin(angle)
            about = np.zeros((n, 3, 3))
            a = axes[model.joints[i].shortname()]
            b, d = (a + 1) % 3, (a + 2) % 3
            about[:, a, a] = 1.0
            about[:, b, b] = about[:, d, d] = c
            about[:, d, b], about[:, b, d] = s_, -s_
            joint_positions.append(parent_p + parent_r @ placement.translation)
            joint_rotations.append(rotation @ about)
        objects = self.geometry.geometryObjects
        positions = np.empty((n, len(objects), 3))
        rotations = np.empty((n, len(objects), 3, 3))
        for g, obj in enumerate(objects):
            r_j, p_j = joint_rotations[obj.parentJoint], joint_positions[obj.parentJoint]
            positions[:, g] = p_j + r_j @ obj.placement.translation
            rotations[:, g] = r_j @ obj.placement.rotation
        return positions, rotations

    def _placed(self, q_t: ArrayLike) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        self.update(q_t)
        return self.placements()

    def placements(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """World positions (n_geometry, 3), m, and rotations (n_geometry, 3, 3) of every geometry's
        frame after :meth:`update`."""
        placements = self._geometry_data.oMg
        return np.array([m.translation for m in placements]), np.array([m.rotation for m in placements])

    def distance_to_box(
        self, i: int, center: ArrayLike, rotation: ArrayLike, half_extents: ArrayLike
    ) -> float:
        """Signed distance (m, negative = penetration) from geometry i (placed by :meth:`update`) to a box."""
        coal = self._coal
        placement = self._geometry_data.oMg[i]
        body_pose = coal.Transform3s(placement.rotation, placement.translation)
        box_pose = coal.Transform3s(
            np.asarray(rotation, dtype=np.float64), np.asarray(center, dtype=np.float64)
        )
        sizes = tuple(float(2.0 * h) for h in np.asarray(half_extents, dtype=np.float64))
        box = self._boxes.get(sizes)
        if box is None:
            box = self._boxes[sizes] = coal.Box(*sizes)
        obj = self.geometry.geometryObjects[i]
        return float(
            coal.distance(obj.geometry, body_pose, box, box_pose, self._request, coal.DistanceResult())
        )

    def _poses(self, i: int, j: int):
        coal, placements = self._coal, self._geometry_data.oMg
        a, b = placements[i], placements[j]
        return coal.Transform3s(a.rotation, a.translation), coal.Transform3s(b.rotation, b.translation)

    def pair_distance(self, i: int, j: int) -> float:
        """Distance (m) between geometries i and j (placed by :meth:`update`): 0 when two meshes
        intersect (coal has no penetration depth for them), negative = penetration otherwise."""
        objects = self.geometry.geometryObjects
        pose_i, pose_j = self._poses(i, j)
        return float(
            self._coal.distance(
                objects[i].geometry,
                pose_i,
                objects[j].geometry,
                pose_j,
                self._request,
                self._coal.DistanceResult(),
            )
        )

    def hull_distance(self, i: int, j: int) -> float:
        """Distance (m) between the convex hulls of geometries i and j (placed by :meth:`update`): a
        lower bound of :meth:`pair_distance` wherever it is positive, about 100x cheaper on the UR5's
        meshes (GJK on hulls of 70-220 points against a BVH traversal)."""
        if self._hulls is None:
            self._hulls = [_convex(obj.geometry) for obj in self.geometry.geometryObjects]
        pose_i, pose_j = self._poses(i, j)
        return float(
            self._coal.distance(
                self._hulls[i],
                pose_i,
                self._hulls[j],
                pose_j,
                self._hull_request,
                self._coal.DistanceResult(),
            )
        )

    def pair_collides(self, i: int, j: int, margin_m: float = 0.0) -> tuple[bool, float]:
        """Whether geometries i and j (placed by :meth:`update`) are closer than ``margin_m`` (m), and
        coal's lower bound of their distance, m (valid when they are not; about 10x cheaper than
        :meth:`pair_distance` on the UR5's meshes)."""
        coal, objects = self._coal, self.geometry.geometryObjects
        request = self._collision_requests.get(margin_m)
        if request is None:
            request = self._collision_requests[margin_m] = coal.CollisionRequest()
            request.security_margin = float(margin_m)
        pose_i, pose_j = self._poses(i, j)
        result = coal.CollisionResult()
        hit = coal.collide(objects[i].geometry, pose_i, objects[j].geometry, pose_j, request, result)
        return bool(hit), float(result.distance_lower_bound)

    def distances(self, q: ArrayLike, boxes: OrientedBoxes) -> NDArray[np.float64]:
        """Distances (n_geometry, n_boxes), m, from each collision geometry to each box at q (6,).

        Negative values are penetration depths (coal's signed distance); 0 means touching.
        """
        self.update(q)
        out = np.empty((len(self.geometry.geometryObjects), len(boxes.centers)))
        for k, (center, rotation, half) in enumerate(
            zip(boxes.centers, boxes.rotations, boxes.half_extents, strict=True)
        ):
            for i in range(out.shape[0]):
                out[i, k] = self.distance_to_box(i, center, rotation, half)
        return out

    def min_distance(self, q: ArrayLike, boxes: OrientedBoxes) -> float:
        """The smallest robot-to-box distance at q, m (inf when there are no boxes)."""
        if len(boxes.centers) == 0:
            return float("inf")
        return float(self.distances(q, boxes).min())


def _finger_play(robot: Robot, bodies: tuple[str, ...]) -> NDArray[np.float64]:
    """How far (m) each geometry can move from its locked place: a finger's travel from the locked
    opening to its farther joint limit, 0 for every other body."""
    import pinocchio as pin

    full = pin.buildModelFromUrdf(str(robot.urdf_path))
    play = np.zeros(len(bodies))
    for name in robot.spec.finger_joints:
        joint = full.getJointId(name)
        q_locked = 0.5 * robot.spec.finger_opening_m
        lower = full.lowerPositionLimit[full.joints[joint].idx_q]
        upper = full.upperPositionLimit[full.joints[joint].idx_q]
        carried = {frame.name for frame in full.frames if frame.parentJoint == joint}
        for g, body in enumerate(bodies):
            if body in carried:
                play[g] = max(upper - q_locked, q_locked - lower)
    return play


def _convex(geometry):
    """A coal geometry's convex hull (meshes: built once with qhull; primitives are their own)."""
    if not hasattr(geometry, "buildConvexHull"):
        return geometry
    if geometry.convex is None:
        geometry.buildConvexHull(False, "Qt")
    return geometry.convex
