"""Reliability: thread safety and reproducibility of the planner, deterministic episodes, pickle-free
grasp databases, and a small exact-check campaign (issue 8)."""

from __future__ import annotations

import dataclasses
import json
import os
import threading
from pathlib import Path

import numpy as np
import pytest

from seqspa.bench import verify as verify_bench
from seqspa.bench.planner import plan_scene
from seqspa.bench.scenes import make_scene
from seqspa.framework import METHODS, EpisodeSettings, run_episode
from seqspa.grasping import DatabaseError, load_database, load_pregrasps
from seqspa.planning import Planner, PlannerSettings, PlanResult
from seqspa.robot import Robot
from seqspa.sim.conditions import make_episode

SEEDS = range(10)
DETERMINISTIC = PlannerSettings(time_budget_s=0.0)  # no wall-clock cap: output depends on input only
GRASPS_DIR = Path(__file__).resolve().parents[1] / "assets" / "grasps"


@pytest.fixture(scope="module")
def robot() -> Robot:
    return Robot()


@pytest.fixture(scope="module")
def scenes():
    return [make_scene(seed) for seed in SEEDS]


def assert_identical(a: PlanResult, b: PlanResult) -> None:
    """Bit-for-bit equality of everything but the wall times."""
    assert a.best == b.best
    assert len(a.candidates) == len(b.candidates)
    for x, y in zip(a.candidates, b.candidates, strict=True):
        assert (x.status, x.pregrasp_index, x.iterations, x.evaluations) == (
            y.status,
            y.pregrasp_index,
            y.iterations,
            y.evaluations,
        )
        assert x.arrival_time == y.arrival_time
        assert x.cost == y.cost
        for name in ("q_goal", "qd_goal", "pregrasp_pose", "pregrasp_velocity"):
            assert np.array_equal(getattr(x, name), getattr(y, name)), name
        assert (x.trajectory is None) == (y.trajectory is None)
        if x.trajectory is not None:
            assert x.trajectory.dt == y.trajectory.dt
            assert x.trajectory.t_start == y.trajectory.t_start
            assert x.trajectory.control_points.tobytes() == y.trajectory.control_points.tobytes()


def assert_same_choice(a: PlanResult, b: PlanResult) -> None:
    """The same chosen candidate, bit for bit."""
    assert a.best == b.best
    if a.best is not None:
        assert_identical(
            PlanResult((a.candidates[a.best],), 0, a.wall_time_s),
            PlanResult((b.candidates[b.best],), 0, b.wall_time_s),
        )


# -- (a) threads ----------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("threads", "plan_all"),
    [(1, False), (1, True), (2, True), (2, False)],
    ids=["threads1", "threads1_plan_all", "threads2_plan_all", "threads2_lazy"],
)
def test_solving_from_four_python_threads_at_once_matches_solving_one_by_one(
    robot, scenes, threads, plan_all
):
    """Bit-identical results, except in the one nondeterministic mode: with several planner threads
    and ``plan_all=False``, which losing candidates are skipped ("not_planned") depends on which
    valid candidate finishes first; the chosen candidate and its trajectory must still match."""
    settings = dataclasses.replace(DETERMINISTIC, threads=threads, plan_all=plan_all)
    planner = Planner(robot, settings)  # one instance shared by all threads
    sequential = [plan_scene(planner, scene) for scene in scenes]
    outputs: list[list[PlanResult] | None] = [None] * 4
    errors: list[BaseException] = []
    barrier = threading.Barrier(4)

    def work(k: int) -> None:
        try:
            barrier.wait()
            order = scenes if k % 2 == 0 else scenes[::-1]  # different scenes in flight at once
            results = {id(scene): plan_scene(planner, scene) for scene in order}
            outputs[k] = [results[id(scene)] for scene in scenes]
        except BaseException as error:  # re-raised in the main thread below
            errors.append(error)

    workers = [threading.Thread(target=work, args=(k,)) for k in range(4)]
    for worker in workers:
        worker.start()
    for worker in workers:
        worker.join(timeout=120)
    assert not any(worker.is_alive() for worker in workers), "a planning thread hung"
    assert not errors, errors
    assert any(result.best is not None for result in sequential)
    for results in outputs:
        assert results is not None
        for one, other in zip(sequential, results, strict=True):
            if threads == 1 or plan_all:
                assert_identical(one, other)
            else:
                assert_same_choice(one, other)


# -- (b) same seed, fresh planners ----------------------------------------------------------------


def test_same_seed_gives_bit_identical_output_from_two_fresh_planners(robot):
    for seed in (0, 3, 6):
        first = plan_scene(Planner(robot, DETERMINISTIC), make_scene(seed))
        second = plan_scene(Planner(Robot(), DETERMINISTIC), make_scene(seed))
        assert_identical(first, second)


# -- (c) deterministic episodes -------------------------------------------------------------------

# Simulated time limits per method, s: long enough for ``full`` to grasp and hold (6.07 s), shorter for
# the others (the no-prediction methods plan every 10-20 ms of simulated time and dominate the cost).
EPISODE_LIMITS_S = {
    "full": 6.5,
    "one_grasp": 3.5,
    "no_prediction": 0.4,
    "no_prediction_one_grasp": 1.0,
    "constant_velocity": 0.4,  # the same controllers on a constant-velocity target (issue 16)
    "constant_velocity_one_grasp": 1.0,
    "ompl_toppra": 3.5,  # the baselines (issue 7)
    "ruckig": 2.0,
    "pbvs": 6.5,
}


def test_episode_limits_cover_every_method():
    assert set(EPISODE_LIMITS_S) == set(METHODS)


@pytest.mark.parametrize("method", sorted(EPISODE_LIMITS_S))
def test_seeded_fixed_charge_episode_repeats_exactly(method):
    settings = EpisodeSettings(charge_planning_time="fixed", time_limit_s=EPISODE_LIMITS_S[method])
    first = run_episode(make_episode(1, "mustard_bottle", 0), method, settings=settings)
    second = run_episode(make_episode(1, "mustard_bottle", 0), method, settings=settings)
    assert first.n_plans >= 1
    if method in ("full", "pbvs"):
        assert first.success and first.grasp_time_s is not None, first.detail
    for name in (
        "success",
        "failure",
        "grasp_time_s",
        "end_time_s",
        "n_plans",
        "n_requests",
        "n_feasible_plans",
        "charged_times_s",
        "chosen_pregrasp",
        "min_clearance_m",
        "stage_times_s",
        "aborts",
        "first_target_contact",
    ):
        assert getattr(first, name) == getattr(second, name), name


# -- (d) grasp databases without pickle -----------------------------------------------------------

SHIPPED = sorted(GRASPS_DIR.glob("*.grasps.npz"))


def test_grasp_databases_are_shipped():
    assert len(SHIPPED) >= 5


@pytest.mark.parametrize("path", SHIPPED, ids=[p.name.split(".")[0] for p in SHIPPED])
def test_shipped_grasp_database_loads_without_pickle(path):
    with np.load(path, allow_pickle=False) as raw:  # every entry is readable without pickle
        assert all(raw[name].dtype != object for name in raw.files)
    db = load_database(path)
    assert len(db) > 0 and db.object_name == path.name.split(".")[0]


def _contents(path: Path) -> dict[str, np.ndarray]:
    with np.load(path, allow_pickle=False) as raw:
        return {name: raw[name] for name in raw.files}


class _RunsCode:
    """Unpickling this creates a directory: proof that code ran."""

    def __init__(self, marker: Path) -> None:
        self.marker = marker

    def __reduce__(self):
        return (os.mkdir, (str(self.marker),))


@pytest.mark.parametrize("entry", ["metadata", "T_OG", "extra"])
def test_a_database_with_an_object_array_is_refused_without_running_it(tmp_path, entry):
    contents = _contents(SHIPPED[0])
    marker = tmp_path / "code_ran"
    contents[entry] = np.array([_RunsCode(marker)], dtype=object)
    path = tmp_path / "evil.grasps.npz"
    np.savez(path, allow_pickle=True, **contents)  # numpy pickles the object array into the archive
    for load in (load_database, load_pregrasps):
        with pytest.raises(DatabaseError, match="not a readable .npz grasp database") as info:
            load(path)
        assert "allow_pickle" in str(info.value) or "Object arrays" in str(info.value)
    assert not marker.exists()


@pytest.mark.parametrize("keep", [0.5, 0.9, 0.0])
def test_a_truncated_database_is_a_clear_error(tmp_path, keep):
    data = SHIPPED[0].read_bytes()
    path = tmp_path / "truncated.grasps.npz"
    path.write_bytes(data[: int(len(data) * keep)])
    for load in (load_database, load_pregrasps):
        with pytest.raises(DatabaseError, match=r"corrupt, truncated or not an \.npz file"):
            load(path)


def test_a_corrupted_database_is_a_clear_error(tmp_path):
    data = bytearray(SHIPPED[0].read_bytes())
    rng = np.random.default_rng(8)
    for i in rng.integers(len(data) // 4, len(data) - 64, size=64):  # inside the compressed members
        data[i] ^= 0xFF
    path = tmp_path / "corrupt.grasps.npz"
    path.write_bytes(bytes(data))
    with pytest.raises(DatabaseError, match=str(path.name)):
        load_database(path)


# -- (e) the exact-check campaign -----------------------------------------------------------------

CAMPAIGN_FIELDS = (
    "scenes",
    "candidates",
    "feasible",
    "false_feasible",
    "false_feasible_seeds",
    "min_clearance_m",
    "max_position_error_m",
    "max_angle_error_deg",
    "max_velocity_error_mps",
    "min_velocity_margin",
    "min_acceleration_margin",
    "min_position_limit_margin_rad",
    "wall_time_s",
)


def test_a_small_verify_campaign_has_no_false_feasible_and_resumes(tmp_path):
    # 20 scenes, the first 2 pregrasps each, the verifier at 50 ms (the campaign's is 1 ms) to stay fast.
    progress = tmp_path / "verify.jsonl"
    args = {"scenes": 20, "seed": 0, "workers": 1, "step_s": 0.05, "max_pregrasps": 2}
    result = verify_bench.run(**args, progress=progress)
    for name in CAMPAIGN_FIELDS:
        assert name in result, name
    assert result["scenes"] == 20 and result["candidates"] == 40
    assert result["feasible"] > 0
    assert result["false_feasible"] == 0, result["false_feasible_cases"]
    assert 0.0 < result["min_clearance_m"] <= result["clearance_cap_m"]
    assert result["max_position_error_m"] < 0.005 and result["max_angle_error_deg"] < 2.0
    assert result["min_velocity_margin"] >= 0.0 and result["min_acceleration_margin"] >= 0.0
    json.dumps(result)  # JSON-ready
    assert len(progress.read_text().splitlines()) == 20
    again = verify_bench.run(**args, progress=progress)  # everything resumed, nothing repeated
    assert again["resumed_scenes"] == 20
    assert len(progress.read_text().splitlines()) == 20
    for name in ("feasible", "false_feasible", "min_clearance_m", "max_position_error_m"):
        assert again[name] == result[name]
    other = verify_bench.run(**{**args, "scenes": 1, "step_s": 0.1}, progress=progress)
    assert other["resumed_scenes"] == 0  # another verifier step is another campaign


def test_verify_cli_writes_the_json_and_worker_processes_agree(tmp_path):
    path = tmp_path / "verify.json"
    argv = ["--scenes", "3", "--seed", "5", "--step", "0.05", "--pregrasps", "1", "--no-progress"]
    assert verify_bench.main([*argv, "--workers", "2", "--json", str(path)]) == 0
    parallel = json.loads(path.read_text())
    assert verify_bench.main([*argv, "--workers", "1", "--json", str(path)]) == 0
    serial = json.loads(path.read_text())
    for name in CAMPAIGN_FIELDS[:-1]:
        assert parallel[name] == serial[name], name
    assert parallel["workers"] == 2


def test_a_false_feasible_candidate_is_counted_and_its_seed_listed():
    def entry(index: int, ok: bool, clearance: float) -> dict:
        return {
            "pregrasp_index": index,
            "ok": ok,
            "reasons": [] if ok else ["collision"],
            "min_clearance_m": clearance,
            "position_error_m": 1e-6,
            "angle_error_deg": 1e-4,
            "velocity_error_mps": 1e-4,
            "velocity_margin": 0.5,
            "acceleration_margin": 0.4,
            "position_limit_margin_rad": 1.0,
            "duration_s": 2.0,
            "samples": 2001,
        }

    records = [
        {"seed": 7, "statuses": ["ok", "ok"], "best": 1, "plan_s": 0.01, "check_s": 1.0, "checked": [
            entry(0, True, 0.02), entry(1, False, -0.001)]},
        {"seed": 3, "statuses": ["ok", "collision"], "best": 0, "plan_s": 0.01, "check_s": 1.0, "checked": [
            entry(0, True, 0.05)]},
    ]  # fmt: skip
    summary = verify_bench.summarize(records)
    assert (summary["scenes"], summary["candidates"], summary["feasible"]) == (2, 4, 3)
    assert summary["false_feasible"] == 1 and summary["false_feasible_seeds"] == [7]
    case = summary["false_feasible_cases"][0]
    assert case["pregrasp_index"] == 1 and case["chosen"] and case["reasons"] == ["collision"]
    assert summary["min_clearance_m"] == -0.001 and summary["min_clearance_seed"] == 7
    table = verify_bench.format_table(
        {**summary, "seed": 3, "workers": 1, "time_budget_s": 0.0, "step_s": 1e-3, "max_pregrasps": None,
         "resumed_scenes": 0, "wall_time_s": 2.0, "scenes_per_s_this_run": 1.0}
    )  # fmt: skip
    assert "FALSE FEASIBLE 1" in table and "collision" in table
