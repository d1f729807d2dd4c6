"""Every baseline runs in one seeded harness episode per working condition (issue 7), through the same
loop as seqspa's methods: same perception, pregrasp ranking, stages and outcome checks."""

from __future__ import annotations

import math

import pytest

from seqspa.framework import FAILURE_CAUSES, STAGES, EpisodeSettings, EpisodeTrace, run_episode
from seqspa.framework.methods import BASELINE_METHODS
from seqspa.sim.conditions import CONDITIONS, make_episode

FIXED = EpisodeSettings(charge_planning_time="fixed", time_limit_s=15.0)


@pytest.mark.parametrize("condition", CONDITIONS)
@pytest.mark.parametrize("method", BASELINE_METHODS)
def test_a_baseline_runs_a_seeded_episode_of_each_condition(method: str, condition: int) -> None:
    trace = EpisodeTrace(rate_hz=5.0)
    result = run_episode(make_episode(condition, "tomato_soup_can", 0), method, settings=FIXED, trace=trace)
    assert result.method == method and result.condition == condition
    assert result.success == (result.failure is None)
    assert result.failure is None or result.failure in FAILURE_CAUSES
    assert set(result.stage_times_s) == set(STAGES)
    assert math.isclose(sum(result.stage_times_s.values()), result.end_time_s, abs_tol=0.02)
    assert result.n_requests >= 1 and result.n_plans == len(result.planning_times_s)
    if method == "ompl_toppra":  # the trajectories come from the baseline, not seqspa's optimizer
        assert {plan.trajectory_type for plan in trace.plans} <= {"PathTrajectory"}
        assert trace.plans or not result.n_feasible_plans
    else:  # reactive: the goal is re-ranked at every camera frame (20 Hz), no trajectory at all
        assert result.n_requests >= 10 and not trace.plans
    if result.success:
        assert result.stage_times_s["pregrasp"] > 0.0 and result.grasp_time_s is not None
    if condition == 1:  # the plain linear belt: every baseline catches this target
        assert result.success, result.detail
