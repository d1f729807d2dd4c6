"""A linear episode drawn on the default belt, carried onto a user's belt pose
(:class:`~seqspa.sim.belt_pose.BeltPose`; :func:`seqspa.sim.conditions.make_episode`'s ``belt``).

The target and what rides the belt follow the pose's slope; static posts stand upright, turned and
raised with the belt; condition 9's boxes keep their place relative to the belt. Checks against the
arm, which does not move with the belt, use :func:`canonical_bounds`.
"""

from __future__ import annotations

import dataclasses
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from seqspa.sim.belt_pose import BeltPose

if TYPE_CHECKING:
    from seqspa.sim.conditions import EpisodeSpec

__all__ = ["canonical_bounds", "on_belt"]


def canonical_bounds(
    lower: NDArray[np.float64], upper: NDArray[np.float64], belt: BeltPose, r: float, upright: bool
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """World axis-aligned boxes (lower (n, 3), upper (n, 3), m) as bounds in the canonical frame of
    ``belt`` (a resolved pose; r = the belt radius, m; ``upright``: the posts' map, without the
    slope): the bounds of their mapped corners (they contain the boxes)."""
    corners = np.stack(
        [np.where(np.array(bits, dtype=bool), upper, lower) for bits in np.ndindex(2, 2, 2)], axis=1
    )  # (n, 8, 3)
    mapped = belt.unmap(corners, r, upright)
    return mapped.min(axis=1), mapped.max(axis=1)


def on_belt(spec: EpisodeSpec, belt: BeltPose) -> EpisodeSpec:
    """The linear episode ``spec`` (drawn on the default belt) on the belt at ``belt`` (resolved)."""
    r = spec.belt_radius_m
    dx, dy, dz = (float(v) for v in belt.direction)
    direction = (dx, dy, dz)
    target = belt.map([*spec.target_start, 0.0], r)
    obstacles = []
    for o in spec.obstacles:
        post = o.kind == "static" and spec.condition != 9  # condition 9's boxes sit relative to the belt
        centre = belt.map_upright(o.start, r) if post else belt.map(o.start, r)
        moved = dataclasses.replace(
            o,
            start=(float(centre[0]), float(centre[1]), float(centre[2])),
            yaw=o.yaw + belt.yaw_rad,
            pitch_rad=-belt.slope_rad if o.kind == "belt" else 0.0,
            direction=direction if o.kind == "external" else o.direction,
        )
        obstacles.append(moved)
    return dataclasses.replace(
        spec,
        target_start=(float(target[0]), float(target[1])),
        target_yaw_rad=spec.target_yaw_rad + belt.yaw_rad,
        obstacles=tuple(obstacles),
        belt_pose=belt,
    )
