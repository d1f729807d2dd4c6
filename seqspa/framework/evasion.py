"""Where the TCP can go when a moving obstacle's prediction hits the arm in a straight Cartesian move.

In LIFT and HOLD (the object held), in RETREAT (after an abort) and while the arm rests in WAIT, the
loop checks at every perception tick the rest of the TCP's move against the moving obstacles'
refitted predictions. When it is hit, the loop tries positions near the move's goal, nearest first
(:func:`evasive_positions`), and moves to the first whose whole predicted path (IK along the move,
then held: until the success window ends, or for ``rest_horizon_s``) stays clear of every observed
box; with none clear, to the one hit last. An abort's retreat is chosen the same way.

A held object never goes more than 5 cm below its nominal lift (repeated evasions could otherwise
step it down), and an empty gripper never goes lower than it is (the belt and the target are not
among the boxes checked). The candidates are a small grid ([R], our choice: an external box sweeps
along x at a fixed height, so moving inward, along, or under it clears it):

- lower by up to 3 cm or higher by 10 cm;
- toward the robot's base by up to 0.2 m;
- along the belt (world x on the default belt) by up to 0.2 m.
"""

from __future__ import annotations

import itertools

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["EVASION_DOWN_M", "STEP_DOWN_M", "evasive_positions", "evasion_duration_s"]

STEP_DOWN_M = 0.03  # the lowest candidate lies this far below the goal it evades from, m
EVASION_DOWN_M = 0.05  # the loop never holds an object more than this below its nominal lift, m
_UP_M = (0.0, -STEP_DOWN_M, 0.10)  # vertical offsets, m
_INWARD_M = (0.0, 0.1, 0.2)  # offsets toward the base (horizontal), m
_ALONG_M = (0.0, 0.1, -0.1, 0.2, -0.2)  # offsets along world x, m


def evasive_positions(nominal: ArrayLike, along: ArrayLike | None = None) -> list[NDArray[np.float64]]:
    """Candidate held TCP positions (3,) m around ``nominal`` (world frame), nearest first; the
    nominal itself is not among them. ``along``: the horizontal unit direction (3,) of the belt
    (default world x)."""
    nominal = np.asarray(nominal, dtype=np.float64).reshape(3)
    axis = None if along is None else np.asarray(along, dtype=np.float64).reshape(3)
    radial = nominal[:2]
    norm = float(np.linalg.norm(radial))
    inward = np.zeros(3) if norm < 1e-9 else np.append(-radial / norm, 0.0)
    out = []
    for up, ins, along in itertools.product(_UP_M, _INWARD_M, _ALONG_M):
        if up == 0.0 and ins == 0.0 and along == 0.0:
            continue
        if axis is None:
            out.append(nominal + np.array([along, 0.0, up]) + ins * inward)
        else:
            out.append(nominal + along * axis + np.array([0.0, 0.0, up]) + ins * inward)
    out.sort(key=lambda p: float(np.linalg.norm(p - nominal)))
    return out


def evasion_duration_s(distance_m: float, peak_speed_mps: float = 0.4, min_duration_s: float = 0.4) -> float:
    """Duration (s) of a min-jerk move of distance_m (m) whose peak speed (1.875 d / T) stays below
    peak_speed_mps (m/s), and at least min_duration_s."""
    return max(min_duration_s, 1.875 * float(distance_m) / peak_speed_mps)
