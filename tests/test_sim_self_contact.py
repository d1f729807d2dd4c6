"""The simulator's self-contact monitor: its carried bounds never miss a touch of the exact meshes."""

from __future__ import annotations

import math

import numpy as np

from seqspa.collision_check import ExactCollisionChecker
from seqspa.robot import HOME_Q
from seqspa.sim.self_contact import SelfContactMonitor

FOLDED_Q = np.array([0.0, -math.pi / 2, 2.9, 0.0, 0.0, 0.0])


def test_the_monitor_reports_exactly_the_mesh_pairs_that_touch_along_a_fold(robot):
    checker = ExactCollisionChecker(robot)
    monitor = SelfContactMonitor(checker, 5e-4)
    fingers = {b for b, play in zip(checker.bodies, checker.finger_play_m, strict=True) if play > 0}
    first_touch = None
    for k, q in enumerate(np.linspace(HOME_Q, FOLDED_Q, 400)):
        found = {frozenset((a, b)) for a, b, d in monitor.touching(q) if d is not None}
        checker.update(q)
        touching = {
            frozenset(names)
            for names, (i, j) in zip(monitor.names, monitor.pairs, strict=True)
            if not fingers & set(names) and checker.pair_distance(i, j) <= 5e-4
        }
        assert found == touching, k
        if touching and first_touch is None:
            first_touch = k
    assert first_touch is not None and first_touch > 10  # clear at first, then touching
    assert monitor.queries < 400 * len(monitor.pairs) / 3  # the bounds skip most queries
