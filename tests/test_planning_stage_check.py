"""The grasp-stage check inside the planner call: the same answer as the loop's Python check, the same
choice as checking after the call, and no optimization spent on a candidate it rejects."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from seqspa.bench.corpus import default_corpus
from seqspa.bench.corpus_replay import replay_request
from seqspa.bench.planner import corpus_settings
from seqspa.framework.grasp_stages import grasp_stage_hit, grasp_stage_poses
from seqspa.framework.requests import PlanningRequest, load_requests
from seqspa.planning import Obstacle, Planner
from seqspa.planning.stage_check import GraspStageCheck


@pytest.fixture(scope="module")
def with_boxes() -> list[PlanningRequest]:
    """The shipped corpus's requests that have observed boxes (the check has something to hit)."""
    requests, _ = load_requests(default_corpus())
    return [r for r in requests if r.boxes]


def _plan(planner: Planner, r: PlanningRequest, stages: GraspStageCheck | None):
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
        grasp_stages=stages,
    )


def test_the_check_in_the_call_equals_the_loops_python_check(with_boxes, robot) -> None:
    """At every meeting the search found, stage_collision exactly where grasp_stage_hit (the loop's
    check of the stages' TCP goals, vectorized in numpy) finds a hit."""
    settings = dataclasses.replace(
        corpus_settings()["corpus"], plan_all=True, max_iterations=0, time_budget_s=0.0
    )
    planner = Planner(robot, settings)
    verdicts = []
    for r in with_boxes[::25]:
        result = _plan(planner, r, r.grasp_stage_check())
        assert result.stages_checked
        plans, boxes = r.grasp_plans(), r.box_obstacles()
        for c in result.candidates:
            if c.status in ("no_intersection", "start_in_collision"):
                continue
            plan = plans[c.pregrasp_index]
            hit = grasp_stage_hit(
                planner, r.target_poses, plan, c.arrival_time, c.q_goal, boxes, r.check_margin_m, r.timing
            )
            assert (c.status == "stage_collision") == (hit < math.inf), (r.index, c.pregrasp_index)
            verdicts.append(hit < math.inf)
    assert len(verdicts) > 100
    assert 0.2 < np.mean(verdicts) < 0.8  # both answers occur: the comparison means something


class _CheckAfterTheCall:
    """The planner as it was used before the check moved into the call: no grasp stages."""

    def __init__(self, planner: Planner) -> None:
        self.planner = planner

    def plan(self, *args, grasp_stages=None, **kwargs):
        return self.planner.plan(*args, **kwargs)


def test_the_loop_chooses_as_early_as_with_the_check_after_the_call(with_boxes, robot) -> None:
    """Replayed as the loop answers them (zero time budget: deterministic), against the old way (check
    the feasible candidates after the call, call again with the skipped ones when all were rejected):
    one call, a trajectory whenever the old way found one, no later arrival (the old way could skip an
    earlier clear candidate behind a rejected one) but where the old way's came from a rescue, the
    same trajectory bit for bit in most requests, and the chosen one's stages clear by the loop's
    Python check."""
    planner = Planner(robot, dataclasses.replace(corpus_settings()["corpus"], time_budget_s=0.0))
    recalled = same = both = later = 0
    replayed = with_boxes[::40]
    for r in replayed:
        inside = replay_request(r, planner, robot)
        after = replay_request(r, _CheckAfterTheCall(planner), robot, collision_planner=planner)
        assert inside.calls == 1 and inside.chosen >= after.chosen, r.index
        recalled += after.calls > 1
        if not inside.chosen:
            continue
        chosen = inside.trajectory
        assert inside.pregrasp is not None
        plan = r.grasp_plans()[inside.pregrasp]
        q_end = chosen.sample(chosen.t_end)[0]
        hit = grasp_stage_hit(
            planner, r.target_poses, plan, chosen.t_end, q_end, r.box_obstacles(), r.check_margin_m, r.timing
        )
        assert hit == math.inf
        if after.chosen:
            both += 1
            if chosen.t_end > after.trajectory.t_end + 1e-12:
                # The old way's earlier one failed its optimization in the first call and was rescued
                # in a later call that had no valid candidate; in one call a valid later candidate
                # means no rescue (PlannerSettings.rescue_*): the one exception, and a rare one.
                statuses = [c.status for c in _plan(planner, r, r.grasp_stage_check()).candidates]
                assert after.calls > 1, r.index
                assert statuses[after.pregrasp] in ("collision", "limit_violation", "self_collision"), r.index
                later += 1
            same += chosen.t_end == after.trajectory.t_end and np.array_equal(
                chosen.control_points, after.trajectory.control_points
            )
    assert later <= max(1, 0.05 * both), (later, both)
    assert recalled > 0  # some requests needed a second call the old way
    assert same >= 0.8 * both, (same, both)


def test_a_candidate_whose_lift_hits_a_box_is_not_optimized(with_boxes, robot) -> None:
    settings = dataclasses.replace(corpus_settings()["corpus"], time_budget_s=0.0, stage_retries=0)
    planner = Planner(robot, settings)
    r = next(r for r in with_boxes if _plan(planner, r, None).best is not None)
    first = _plan(planner, r, None)
    best = first.candidates[first.best]
    plan = r.grasp_plans()[best.pregrasp_index]
    _, goals = grasp_stage_poses(r.target_poses, plan, best.arrival_time, r.timing)
    box = Obstacle.box(goals[-1][:3, 3] + [0.0, 0.0, 0.05], [0.05, 0.05, 0.05])  # where the lift ends
    stages = GraspStageCheck.of(r.T_OG, r.backoff_m, [box], r.timing, 0.0, 0.0)
    again = _plan(planner, r, stages)
    blocked = again.candidates[best.pregrasp_index]
    assert blocked.status == "stage_collision"
    assert blocked.trajectory is None and blocked.iterations == 0 and blocked.stage_check_time_s > 0.0
    assert again.best != first.best
    # with later meetings tried, the blocked pregrasp is blocked at every one or meets later
    retried = _plan(Planner(robot, dataclasses.replace(settings, stage_retries=8)), r, stages)
    moved = retried.candidates[best.pregrasp_index]
    assert (
        moved.status == "stage_collision"
        or moved.arrival_time >= best.arrival_time + settings.stage_retry_step_s
    )
    # nothing blocks without the box, and with the box far away
    far = GraspStageCheck.of(
        r.T_OG, r.backoff_m, [Obstacle.box([3.0, 3.0, 3.0], [0.05] * 3)], r.timing, 0.0, 0.0
    )
    assert _plan(planner, r, far).best == first.best


def _timing(stages: GraspStageCheck, **change) -> GraspStageCheck:
    return dataclasses.replace(stages, timing=dataclasses.replace(stages.timing, **change))


@pytest.mark.parametrize(
    ("spoil", "message"),
    [
        (lambda s: dataclasses.replace(s, T_OG=s.T_OG[:1]), "grasps for"),
        (lambda s: dataclasses.replace(s, backoff_m=s.backoff_m[:1]), "backoff_m"),
        (lambda s: dataclasses.replace(s, backoff_m=np.full(len(s.T_OG), np.nan)), "backoff_m"),
        (lambda s: _timing(s, post_check_step_s=0.0), "step_s"),
        (lambda s: _timing(s, lift_time_s=math.nan), "lift_time_s"),
        (lambda s: dataclasses.replace(s, margin_m=-0.01), "margin_m"),
        (lambda s: dataclasses.replace(s, yaw_rate=math.inf), "yaw_rate"),
    ],
)
def test_bad_grasp_stages_are_refused_by_name(with_boxes, robot, spoil, message) -> None:
    r = with_boxes[0]
    assert len(r.T_OG) > 1
    with pytest.raises(ValueError, match=message):
        _plan(Planner(robot), r, spoil(r.grasp_stage_check()))
