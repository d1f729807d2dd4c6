"""The arm's self-contacts in the simulator, on the exact meshes (coal), as the verifier sees them.

pybullet collides a mesh link as the convex hull of its mesh, and for the UR5's concave links that
hull reaches well past the mesh: loaded with ``URDF_USE_SELF_COLLISION`` (parent-child pairs left
out, every other unchecked pair filtered), a seeded condition-4 ``no_prediction`` episode had the
forearm's hull touch wrist 2 at t = 2.85 s while their meshes were 14 mm apart, and the hull contact
changed the arm's motion from there on (its recorded row went from a timeout at 23.6 s to an obstacle
collision at 11.0 s). So the world does not let pybullet collide the arm with itself; it watches the
checked pairs (:func:`seqspa.self_collision.self_collision_pairs`) at every physics step instead:

- a lower bound of each pair's distance is carried from its last query (minus the pair's Lipschitz
  constants times the joints' change since: valid after a teleport too), as in
  :mod:`seqspa.planning.self_clearance`;
- where it falls below the contact tolerance, the convex hulls' distance (coal, ~10 us), then coal's
  collision test of the meshes, then their exact distance decide;
- a finger moves in the simulator but not in the checker (locked open): its pairs are bounded with
  the finger's travel; a near one is decided on the meshes while the fingers stand at the locked
  opening (open: PREGRASP and APPROACH), else by pybullet's closest points (a finger is a box, which
  pybullet holds exactly; the other link is its hull, so the verdict errs on the safe side: in a
  seeded condition-6 episode the upper arm's hull was 0.3 mm from an open finger, its mesh 2.0 mm).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numpy.typing import ArrayLike

__all__ = ["REFRESH_M", "SelfContactMonitor"]

REFRESH_M = 0.01  # a pair's bound is refreshed (one hull query) when within this of touching, m

_CHECKERS: dict[tuple[str, object], object] = {}  # one exact checker per robot model, per process


class SelfContactMonitor:
    """Which checked link pairs touch, physics step after physics step.

    Args:
        checker: an :class:`~seqspa.collision_check.ExactCollisionChecker` of the world's robot.
        tolerance_m: a pair nearer than this touches, m.
    """

    @classmethod
    def of(cls, robot, tolerance_m: float) -> SelfContactMonitor:
        """A fresh monitor of `robot`'s self-contacts, on this process's exact checker of its model
        (one per model: it loads the meshes)."""
        key = (str(robot.urdf_path), robot.spec)
        if key not in _CHECKERS:
            from seqspa.collision_check import ExactCollisionChecker

            _CHECKERS[key] = ExactCollisionChecker(robot)
        return cls(_CHECKERS[key], tolerance_m)

    def __init__(self, checker, tolerance_m: float) -> None:
        from seqspa.self_collision import self_collision_pairs

        self.checker = checker
        pairs = self_collision_pairs(self.checker)
        self.pairs = pairs.pairs
        self.names = pairs.bodies
        self.tolerance_m = float(tolerance_m)
        play = self.checker.finger_play_m
        self._play = np.array([play[i] + play[j] for i, j in pairs.pairs])
        self._rates = pairs.lipschitz
        self._anchor = np.full((len(pairs.pairs), self.checker.model.nq), np.nan)
        self._bound = np.zeros(len(pairs.pairs))
        self._rate_sum = np.maximum(np.sum(self._rates, axis=1), 1e-12)
        # every pair stays clear while no joint moves more than _free_rad (rad) from _reference
        self._reference = np.zeros(self.checker.model.nq)
        self._free_rad = 0.0
        self.queries = 0  # coal queries made

    def touching(
        self, q: ArrayLike, fingers_locked: Callable[[], bool] | None = None
    ) -> list[tuple[str, str, float | None]]:
        """The checked pairs touching at the arm's joints q (6,) rad: (link, link, exact distance m),
        the distance None for a finger pair near enough that the caller must decide it (unless
        ``fingers_locked()``, asked then: the fingers stand at the checker's locked opening, so its
        meshes hold)."""
        q = np.asarray(q, dtype=np.float64)
        if float(np.max(np.abs(q - self._reference))) < self._free_rad:
            return []  # no pair can have come near since the reference (the common case)
        carried = self._bound - np.sum(np.abs(q - self._anchor) * self._rates, axis=1)
        # a pair is queried again once its bound is within REFRESH_M of touching (NaN anchors: now)
        due = np.flatnonzero(~(carried >= self.tolerance_m + self._play + REFRESH_M))
        self._reference = q
        if len(due) == 0:
            self._free_rad = float(np.min((carried - self.tolerance_m - self._play) / self._rate_sum))
            return []
        checker = self.checker
        out: list[tuple[str, str, float | None]] = []
        checker.update(q)
        for p in due:
            i, j = self.pairs[p]
            hull = checker.hull_distance(i, j)
            self.queries += 1
            self._anchor[p], self._bound[p] = q, max(hull, 0.0)
            carried[p] = self._bound[p]
            if hull >= self.tolerance_m + self._play[p]:
                continue
            if self._play[p] > 0.0 and not (fingers_locked is not None and fingers_locked()):
                out.append((*self.names[p], None))
                continue
            hit, _ = checker.pair_collides(i, j, self.tolerance_m)
            self.queries += 1
            if hit:
                out.append((*self.names[p], checker.pair_distance(i, j)))
        self._free_rad = max(0.0, float(np.min((carried - self.tolerance_m - self._play) / self._rate_sum)))
        return out
