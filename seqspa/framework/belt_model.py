"""The planner's model of the conveyor: boxes whose tops lie in the belt surface (z = 0).

The linear belt is one box along x at y = r (a user's belt: one box at its pose,
:func:`posed_belt_box`), condition 10's table one box under the wander path
(:meth:`~seqspa.sim.wander.WanderPath.table`). The turntable ring of the circular condition is cut
into ``RING_PLANNING_SEGMENTS`` chord boxes; only the ones near the arm and the target are planned
against (the rest of the ring is out of the arm's way and would only slow the cost down). Each
chord box is widened radially so that the ring's inner edge, which sags between the box ends,
stays inside it. The belt's sizes come from the episode's description
(:class:`~seqspa.sim.conditions.EpisodeSpec` ``belt_width_m``, ``belt_end_x_m``), the same the
simulated conveyor is built from.
"""

from __future__ import annotations

import math
from collections.abc import Iterable

import numpy as np

from seqspa.planning.obstacles import Obstacle
from seqspa.sim.belt_pose import BeltPose

SLAB_HALF_THICKNESS_M = 0.02  # the modelled slab under the surface, m
GRIPPER_CLEARANCE_M = 0.01  # the gripper's clearance from the belt, m (the arm's is the caller's)
# [R] 12 chord boxes of 30 degrees, within 40 degrees of an azimuth: on condition 7 (full, 50
# episodes, 2 workers) 92 % success and 22 ms mean planning, against 84 % and 27 ms for 24 boxes of
# 15 degrees within 45 degrees (fewer boxes, faster plans; each box covers more than the ring)
RING_PLANNING_SEGMENTS = 12  # chord boxes of the whole ring
RING_WINDOW_RAD = math.radians(40.0)  # segments within this of a given azimuth are modelled


def _slab(
    center_xy: tuple[float, float],
    half_xy: tuple[float, float],
    rotation: np.ndarray | None,
    clearance_m: float,
) -> Obstacle:
    """A belt box whose top lies in z = 0: centre and half sizes in the surface plane, m."""
    return Obstacle.box(
        [*center_xy, -SLAB_HALF_THICKNESS_M],
        [*half_xy, SLAB_HALF_THICKNESS_M],
        rotation,
        clearance_m=clearance_m,
        gripper_clearance_m=GRIPPER_CLEARANCE_M,
    )


def linear_belt_box(
    belt_y_m: float, clearance_m: float, belt_width_m: float, belt_end_x_m: float
) -> Obstacle:
    """The linear belt: a slab of width belt_width_m along x over |x| <= belt_end_x_m, centred on
    y = belt_y_m (m); the arm keeps clearance_m (m) from it."""
    return _slab((0.0, belt_y_m), (belt_end_x_m, belt_width_m / 2), None, clearance_m)


def posed_belt_box(belt: BeltPose, clearance_m: float, belt_width_m: float, belt_end_x_m: float) -> Obstacle:
    """A user's linear belt at ``belt`` (a resolved :class:`~seqspa.sim.belt_pose.BeltPose`): the slab
    of width belt_width_m over |x_B| <= belt_end_x_m (m) of the belt frame, its top in the belt's top
    plane; the arm keeps clearance_m (m) from it."""
    centre = belt.origin - SLAB_HALF_THICKNESS_M * belt.normal
    return Obstacle.box(
        centre,
        [belt_end_x_m, belt_width_m / 2, SLAB_HALF_THICKNESS_M],
        None if belt.level_along_x else belt.rotation,
        clearance_m=clearance_m,
        gripper_clearance_m=GRIPPER_CLEARANCE_M,
    )


def table_box(centre_xy: tuple[float, float], half_xy: tuple[float, float], clearance_m: float) -> Obstacle:
    """The wander condition's table: a slab of half sizes half_xy around centre_xy in the surface
    plane (m); the arm keeps clearance_m (m) from it."""
    return _slab(centre_xy, half_xy, None, clearance_m)


def _angle_gap(a: float, b: float) -> float:
    """|a - b| wrapped to [0, pi], rad."""
    return abs(math.remainder(a - b, 2.0 * math.pi))


def ring_belt_boxes(
    radius_m: float, near_azimuths_rad: Iterable[float], clearance_m: float, belt_width_m: float
) -> list[Obstacle]:
    """Chord boxes of the ring of centre radius radius_m and width belt_width_m (m) within
    RING_WINDOW_RAD of any of the azimuths (rad, about the base z axis), in ring order; the arm keeps
    clearance_m (m) from them."""
    azimuths = list(near_azimuths_rad)
    half_angle = math.pi / RING_PLANNING_SEGMENTS
    inner = radius_m - belt_width_m / 2
    outer = radius_m + belt_width_m / 2
    half_length = outer * math.tan(half_angle)
    sag = inner * (1.0 - math.cos(half_angle))  # the inner edge at a box end lies this far inside
    middle = radius_m - sag / 2  # radially a box spans [inner - sag, outer]
    half_xy = (half_length, (belt_width_m + sag) / 2)
    boxes = []
    for k in range(RING_PLANNING_SEGMENTS):
        angle = 2.0 * math.pi * k / RING_PLANNING_SEGMENTS
        if not any(_angle_gap(angle, a) <= RING_WINDOW_RAD + half_angle for a in azimuths):
            continue
        c, s = math.cos(angle), math.sin(angle)
        rotation = np.array([[-s, -c, 0.0], [c, -s, 0.0], [0.0, 0.0, 1.0]])  # x along the tangent
        boxes.append(_slab((middle * c, middle * s), half_xy, rotation, clearance_m))
    return boxes
