"""The planner's rescue: a request whose every optimized candidate failed gets its earliest failed
candidates optimized again with more effort; the rescued trajectory passes the exact verifier, and a
request that needed no rescue is answered exactly as without it."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from seqspa.bench.corpus import default_corpus
from seqspa.bench.planner import corpus_settings
from seqspa.framework.requests import PlanningRequest, load_requests
from seqspa.planning import Planner, PlannerSettings
from seqspa.planning.verify import TrajectoryVerifier

# Requests of the shipped seed-1 corpus (every 4th was searched): the loop's setting finds no valid
# candidate without the rescue (360: one pregrasp, limit_violation; 668: two, both limit_violation;
# 772: seven, six of them stage_collision, one limit_violation).
RESCUED = (360, 668, 772)
SETTINGS = dataclasses.replace(corpus_settings()["corpus"], time_budget_s=0.0)  # deterministic


@pytest.fixture(scope="module")
def corpus() -> list[PlanningRequest]:
    requests, _ = load_requests(default_corpus())
    return requests


def _plan(planner: Planner, r: PlanningRequest):
    return planner.plan(
        r.q,
        r.t_start,
        r.target_motion,
        r.target_pose(r.t_start)[:3, :3],
        r.T_OP,
        r.obstacles,
        r.qd,
        r.qdd,
        latest_arrival=r.latest_arrival,
        grasp_stages=r.grasp_stage_check(),
        target_velocity=r.target_velocity,
    )


@pytest.mark.parametrize("index", RESCUED)
def test_a_request_with_no_valid_candidate_is_rescued_and_verified(corpus, robot, index) -> None:
    r = corpus[index]
    without = _plan(Planner(robot, dataclasses.replace(SETTINGS, rescue_max_iterations=0)), r)
    assert without.best is None
    failed = [c for c in without.candidates if c.status in ("collision", "limit_violation", "self_collision")]
    assert failed, "the request must have an optimized candidate that failed"
    rescued = _plan(Planner(robot, SETTINGS), r)
    assert rescued.best is not None
    best = rescued.candidates[rescued.best]
    assert best.status == "ok"
    assert best.iterations > without.candidates[rescued.best].iterations  # it was optimized again
    report = TrajectoryVerifier(robot).verify(
        best.trajectory, r.obstacles, best.pregrasp_pose, best.pregrasp_velocity
    )
    assert report.ok
    # with rescue_candidates = 1, the rescued one is the earliest failed candidate by arrival
    assert rescued.best == min(failed, key=lambda c: (c.arrival_time, c.pregrasp_index)).pregrasp_index


def test_no_rescue_where_a_candidate_is_valid(corpus, robot) -> None:
    """Requests answered without the rescue get the same trajectory with it (bit for bit)."""
    with_rescue, without = (
        Planner(robot, SETTINGS),
        Planner(robot, dataclasses.replace(SETTINGS, rescue_candidates=0)),
    )
    compared = 0
    for r in corpus[1::40]:
        a = _plan(without, r)
        if a.best is None:
            continue
        b = _plan(with_rescue, r)
        assert b.best == a.best
        assert [c.status for c in b.candidates] == [c.status for c in a.candidates]
        np.testing.assert_array_equal(
            b.candidates[b.best].trajectory.control_points, a.candidates[a.best].trajectory.control_points
        )
        compared += 1
    assert compared >= 15


def test_only_the_earliest_failed_candidates_are_rescued(corpus, robot) -> None:
    """rescue_candidates bounds the work: with 0 nothing is optimized again, with 1 at most one."""
    r = corpus[772]  # seven pregrasps: six stage-blocked, one limit_violation
    plain = _plan(Planner(robot, dataclasses.replace(SETTINGS, rescue_candidates=0)), r)
    one = _plan(Planner(robot, dataclasses.replace(SETTINGS, rescue_candidates=1)), r)
    again = [
        k
        for k, (a, b) in enumerate(zip(plain.candidates, one.candidates, strict=True))
        if a.iterations != b.iterations
    ]
    assert len(again) == 1  # the limit_violation one, rescued (the stage-blocked ones are not optimized)


@pytest.mark.parametrize(
    ("field", "value"),
    [("rescue_max_iterations", -1), ("rescue_candidates", -1), ("rescue_feasibility_restart_factor", 0.5)],
)
def test_bad_rescue_settings_are_refused_by_name(robot, field, value) -> None:
    with pytest.raises(ValueError, match=field):
        Planner(robot, dataclasses.replace(PlannerSettings(), **{field: value}))
