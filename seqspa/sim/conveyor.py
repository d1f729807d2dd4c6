"""The simulated conveyor's pybullet bodies: the linear belt's slab (at its pose), the turntable
ring's box segments or the wander table (METHOD.md 12.1; the world drives them every step).
"""

from __future__ import annotations

import math

from seqspa.se3 import quaternion_xyzw
from seqspa.sim.conditions import EpisodeSpec

__all__ = ["BELT_THICKNESS_M", "RING_CHUNK", "RING_SEGMENTS", "build_conveyor"]

BELT_THICKNESS_M = 0.04  # conveyor slab thickness, m (top at z = 0, or at the belt's top plane)
RING_SEGMENTS = 64  # box segments of the circular conveyor
RING_CHUNK = 16  # segments per pybullet body (a compound shape holds at most 16 children)


def build_conveyor(
    p, c: int | None, spec: EpisodeSpec, mass_kg: float, friction: float
) -> tuple[list[int], list[float], list[float]]:
    """The conveyor of ``spec`` in pybullet (module ``p``, client c), of total mass mass_kg (kg) and
    lateral friction ``friction``: (its bodies, their base position (3,) m, their orientation (xyzw))."""
    half_t = BELT_THICKNESS_M / 2
    half_t = BELT_THICKNESS_M / 2
    half_width = spec.belt_width_m / 2
    belts: list[int] = []
    quaternion: list[float] = [0.0, 0.0, 0.0, 1.0]
    if spec.path in ("linear", "wander"):
        centre_xy = (0.0, spec.belt_radius_m)
        if spec.wander is not None:
            centre_xy, _ = spec.wander.table()
        half = [spec.belt_length_m / 2, half_width, half_t]
        shape = p.createCollisionShape(p.GEOM_BOX, halfExtents=half, physicsClientId=c)
        visual = p.createVisualShape(
            p.GEOM_BOX, halfExtents=half, rgbaColor=[0.2, 0.2, 0.2, 1], physicsClientId=c
        )
        position: list[float] = [*centre_xy, -half_t]
        if spec.wander is None and not spec.belt_canonical:  # a user's belt: its pose
            pose = spec.belt
            position = (pose.origin - half_t * pose.normal).tolist()
            quaternion = list(quaternion_xyzw(pose.rotation))
        belts.append(
            p.createMultiBody(
                mass_kg,
                shape,
                visual,
                position,
                quaternion,
                physicsClientId=c,
            )
        )
    else:
        r = spec.belt_radius_m
        outer = r + half_width
        half_len = outer * math.tan(math.pi / RING_SEGMENTS) * 1.02
        angles = [2 * math.pi * k / RING_SEGMENTS for k in range(RING_SEGMENTS)]
        position = [0.0, 0.0, -half_t]
        for first in range(0, RING_SEGMENTS, RING_CHUNK):  # pybullet compounds hold few children
            chunk = angles[first : first + RING_CHUNK]
            frames = {
                "halfExtents": [[half_len, half_width, half_t]] * len(chunk),
                "physicsClientId": c,
            }
            positions = [[r * math.cos(a), r * math.sin(a), 0.0] for a in chunk]
            orientations = [p.getQuaternionFromEuler([0, 0, a + math.pi / 2]) for a in chunk]
            shape = p.createCollisionShapeArray(
                [p.GEOM_BOX] * len(chunk),
                collisionFramePositions=positions,
                collisionFrameOrientations=orientations,
                **frames,
            )
            visual = p.createVisualShapeArray(
                [p.GEOM_BOX] * len(chunk),
                visualFramePositions=positions,
                visualFrameOrientations=orientations,
                rgbaColors=[[0.2, 0.2, 0.2, 1]] * len(chunk),
                **frames,
            )
            belts.append(
                p.createMultiBody(
                    mass_kg / (RING_SEGMENTS // RING_CHUNK),
                    shape,
                    visual,
                    position,
                    baseInertialFramePosition=[0, 0, 0],  # spins about the base z axis
                    physicsClientId=c,
                )
            )
    for index, belt in enumerate(belts):
        p.changeDynamics(belt, -1, lateralFriction=friction, physicsClientId=c)
        for other in belts[:index]:  # the chunks overlap at their joints
            p.setCollisionFilterPair(belt, other, -1, -1, 0, physicsClientId=c)
    return belts, position, quaternion
