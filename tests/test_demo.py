"""The demo episode (`seqspa demo`, the README's first command): outcome, animation, trajectory plot."""

from __future__ import annotations

import numpy as np
import pytest

from seqspa.cli import main
from seqspa.framework import EpisodeSettings, run_episode
from seqspa.sim.conditions import make_episode


@pytest.fixture(scope="module")
def demo_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("demo")
    from seqspa.demo import run_demo

    return out, run_demo(out, frame_size=(160, 120), frame_rate_hz=2.0)


def test_demo_command_prints_the_outcome_and_writes_its_files(tmp_path, capsys):
    assert main(["demo", "--test", "--out", str(tmp_path)]) == 0
    printed = capsys.readouterr().out
    assert "outcome: SUCCESS" in printed
    assert "dynamic grasping time" in printed
    import imageio.v3 as iio
    import matplotlib.image

    frames = iio.imread(tmp_path / "demo.gif")
    assert frames.ndim == 4 and frames.shape[0] >= 10  # 4 frames per simulated second, >= 2.5 s
    assert np.std(frames[-1].astype(float)) > 5.0  # not blank
    assert np.abs(frames[0].astype(float) - frames[-1].astype(float)).mean() > 1.0  # something moved
    figure = matplotlib.image.imread(tmp_path / "demo_trajectory.png")
    assert figure.shape[0] >= 400 and np.std(figure[..., :3]) > 0.05


def test_demo_trace_follows_the_episode(demo_run):
    _, output = demo_run
    trace, result = output.trace, output.result
    assert result.success and result.condition == 5 and result.method == "full"
    times = trace.times()
    assert np.all(np.diff(times) > 0) and times[-1] == pytest.approx(result.end_time_s, abs=0.05)
    assert len(trace.plans) >= 1 and trace.plans[-1].pregrasp_index == result.chosen_pregrasp
    stages = [s.stage for s in trace.samples]
    assert stages[0] == "wait" and "pregrasp" in stages and stages[-1] == "hold"
    # the loop's belief about the target stays near its true position while it follows the plan
    errors = [np.linalg.norm(s.target_predicted - s.target) for s in trace.samples if s.stage == "pregrasp"]
    assert max(errors) < 0.03
    # each plan's trajectory, as recorded, is the joint path the arm then follows (position control)
    plan = trace.plans[-1]
    measured = np.array([np.interp(plan.times_s[-1], times, trace.joints()[:, j]) for j in range(6)])
    assert np.max(np.abs(measured - plan.q[-1])) < 0.05
    assert len(trace.frames) == len(trace.frame_times_s) >= 10
    as_dict = trace.to_dict()
    assert len(as_dict["samples"]) == len(trace.samples) and len(as_dict["plans"]) == len(trace.plans)


def test_recording_a_trace_does_not_change_the_episode(demo_run):
    _, output = demo_run
    plain = run_episode(
        make_episode(5, "mustard_bottle", 0), "full", settings=EpisodeSettings(charge_planning_time="fixed")
    )
    traced = output.result
    assert (plain.success, plain.failure, plain.n_plans, plain.chosen_pregrasp) == (
        traced.success,
        traced.failure,
        traced.n_plans,
        traced.chosen_pregrasp,
    )
    assert plain.grasp_time_s == traced.grasp_time_s and plain.end_time_s == traced.end_time_s
