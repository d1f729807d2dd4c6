"""The SeqSPA loop end to end: a seeded condition-1 episode with the ``full`` method."""

from __future__ import annotations

import math

import pytest

from seqspa.framework import (
    FAILURE_CAUSES,
    METHODS,
    STAGES,
    EpisodeResult,
    EpisodeSettings,
    MethodConfig,
    get_method,
    run_episode,
)
from seqspa.framework.methods import ABLATION_METHODS, BASELINE_METHODS, PAPER_METHODS
from seqspa.sim.conditions import make_episode

FIXED = EpisodeSettings(charge_planning_time="fixed", fixed_planning_time_s=0.005)


@pytest.fixture(scope="module")
def fixed_result() -> EpisodeResult:
    return run_episode(make_episode(1, "mustard_bottle", 0), "full", settings=FIXED)


def _check_valid(result: EpisodeResult) -> None:
    assert result.success == (result.failure is None)
    assert result.failure is None or result.failure in FAILURE_CAUSES
    assert set(result.stage_times_s) == set(STAGES)
    assert all(v >= 0.0 for v in result.stage_times_s.values())
    assert math.isclose(sum(result.stage_times_s.values()), result.end_time_s, abs_tol=0.02)
    assert result.n_plans == len(result.planning_times_s) == len(result.charged_times_s)
    assert 0 <= result.n_feasible_plans <= result.n_requests <= result.n_plans
    assert all(t >= 0.0 for t in result.planning_times_s)
    assert 0.0 < result.end_time_s <= 35.0
    assert result.min_clearance_m <= 0.3
    if result.success:
        assert result.grasp_time_s is not None and 0.0 < result.grasp_time_s < result.end_time_s
        assert result.chosen_pregrasp is not None and 0 <= result.chosen_pregrasp < 10
    else:
        assert result.grasp_time_s is None


def test_seeded_condition_1_full_episode_succeeds(fixed_result: EpisodeResult) -> None:
    _check_valid(fixed_result)
    assert fixed_result.success, fixed_result.detail
    assert fixed_result.n_plans >= 1
    assert fixed_result.stage_times_s["close"] == pytest.approx(0.5, abs=0.02)
    assert fixed_result.stage_times_s["lift"] == pytest.approx(1.0, abs=0.02)
    assert all(t == 0.005 for t in fixed_result.charged_times_s)
    assert fixed_result.to_dict()["success"] is True


def test_fixed_charging_reproduces_the_episode(fixed_result: EpisodeResult) -> None:
    again = run_episode(make_episode(1, "mustard_bottle", 0), "full", settings=FIXED)
    assert again.success == fixed_result.success
    assert again.failure == fixed_result.failure
    assert again.grasp_time_s == fixed_result.grasp_time_s
    assert again.n_plans == fixed_result.n_plans
    assert again.chosen_pregrasp == fixed_result.chosen_pregrasp
    assert again.end_time_s == fixed_result.end_time_s


def test_measured_charging_runs_end_to_end() -> None:
    result = run_episode(make_episode(1, "tomato_soup_can", 0), "full")
    _check_valid(result)
    assert result.charged_times_s == result.planning_times_s  # the wall time is what is charged


def test_methods_are_configurations_of_one_loop() -> None:
    assert set(METHODS) == set(PAPER_METHODS) | set(ABLATION_METHODS) | set(BASELINE_METHODS)
    assert PAPER_METHODS == ("full", "one_grasp", "no_prediction", "no_prediction_one_grasp")
    assert get_method("ompl_toppra").planner == "ompl_toppra" and get_method("ompl_toppra").controller is None
    assert get_method("ruckig").controller == "ruckig" and get_method("pbvs").controller == "pbvs"
    seqspa_methods = PAPER_METHODS + ABLATION_METHODS
    assert all(get_method(m).planner == "seqspa" and get_method(m).controller is None for m in seqspa_methods)
    with pytest.raises(ValueError, match="planner"):
        MethodConfig("bad", planner="rrt_star")
    with pytest.raises(ValueError, match="controller"):
        MethodConfig("bad", controller="mpc")
    assert get_method("no_prediction").control_rate_hz == 50.0
    assert get_method("no_prediction_one_grasp").control_rate_hz == 100.0
    assert not get_method("one_grasp").all_pregrasps and get_method("one_grasp").use_prediction
    custom = MethodConfig("custom", prediction_error_threshold_m=0.05)
    assert get_method(custom) is custom
    with pytest.raises(ValueError, match="method must be one of"):
        get_method("nope")
    with pytest.raises(ValueError, match="charge_planning_time"):
        EpisodeSettings(charge_planning_time="sometimes")


def test_a_failed_episode_records_a_valid_cause() -> None:
    short = EpisodeSettings(charge_planning_time="fixed", time_limit_s=1.5)
    result = run_episode(make_episode(1, "mustard_bottle", 0), "full", settings=short)
    _check_valid(result)
    assert not result.success and result.failure == "timeout"
    assert result.stage_times_s["pregrasp"] > 0.0


def test_one_grasp_plans_one_pregrasp_per_call() -> None:
    result = run_episode(make_episode(1, "tomato_soup_can", 0), "one_grasp", settings=FIXED)
    _check_valid(result)
    assert result.success, result.detail


def test_no_prediction_keeps_its_control_rate() -> None:
    short = EpisodeSettings(charge_planning_time="fixed", time_limit_s=1.0)
    result = run_episode(make_episode(1, "tomato_soup_can", 0), "no_prediction_one_grasp", settings=short)
    _check_valid(result)
    planning_window_s = result.stage_times_s["wait"] + result.stage_times_s["pregrasp"] - 0.05
    # 100 Hz while the fixed 5 ms charge fits in the 10 ms period (the first frame arrives at 0.05 s)
    assert result.n_requests >= 0.95 * 100.0 * planning_window_s - 1
    assert result.n_requests <= 100.0 * planning_window_s + 3  # both ends of the window count


@pytest.mark.parametrize("condition", (8, 9, 10))
def test_an_episode_of_each_harder_condition_runs_to_an_end_state(condition: int) -> None:
    settings = EpisodeSettings(charge_planning_time="fixed", time_limit_s=8.0)
    spec = make_episode(condition, "mustard_bottle", 1)
    result = run_episode(spec, "full", settings=settings)
    _check_valid(result)
    assert result.condition == condition and result.n_requests >= 1
    assert result.failure != "collision" or "touched" in result.detail


class _FoldingArm:
    """A pybullet arm whose driver sends every joint command to a folded configuration instead (a
    fault that drives the arm into itself)."""

    def __init__(self, arm, folded) -> None:
        self._arm, self._folded = arm, folded
        self.control_period_s = arm.control_period_s

    def read(self):
        return self._arm.read()

    def command(self, q, qd=None) -> None:
        self._arm.command(self._folded)

    def gripper_open(self) -> None:
        self._arm.gripper_open()

    def gripper_close(self) -> None:
        self._arm.gripper_close()

    def wait_for_next_cycle(self) -> None:
        self._arm.wait_for_next_cycle()


def test_an_episode_whose_arm_folds_into_itself_ends_in_self_collision() -> None:
    import numpy as np

    from seqspa.framework import run_loop
    from seqspa.framework.context import robot_model
    from seqspa.sim.arm import PybulletArm
    from seqspa.sim.observations import Camera
    from seqspa.sim.world import World

    spec = make_episode(1, "mustard_bottle", 0)
    folded = np.array([0.0, -math.pi / 2, 2.9, 0.0, 0.0, 0.0])
    with World(spec, robot=robot_model()) as world:
        camera = Camera(seed=0)
        world.attach_camera(camera)
        arm = _FoldingArm(PybulletArm(world), folded)
        result = run_loop(spec, "full", arm, camera, world, 0, FIXED)
    assert result.failure == "self_collision", (result.failure, result.detail)
    assert not result.success and "touched" in result.detail and result.end_time_s < 5.0
    assert "self_collision" in FAILURE_CAUSES
