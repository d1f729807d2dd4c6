"""Campaigns (seqspa.bench.campaign, seqspa.bench.report, ``seqspa bench``): a tiny campaign end to end,
resume after killed processes, corrupt and mismatched folders, a local Ray instance, and the report."""

from __future__ import annotations

import contextlib
import dataclasses
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

import seqspa
import seqspa.framework
from seqspa.bench.campaign import (
    CAMPAIGN_FILE,
    EPISODES_FILE,
    ERROR_FAILURE,
    CampaignError,
    EpisodeKey,
    _locked,
    campaign_keys,
    episode_seed,
    read_episodes,
    row_key,
    run_campaign,
)
from seqspa.bench.report import make_report, summarize, table1_csv, table1_markdown
from seqspa.cli import main
from seqspa.framework import EpisodeResult, EpisodeSettings
from seqspa.sim.conditions import CONDITIONS

METHODS4 = ("full", "one_grasp", "no_prediction", "no_prediction_one_grasp")
OBJECT = "mustard_bottle"
TIME_LIMIT_S = 1.0  # s, not 30: no_prediction replans all pregrasps at 50 Hz, ~6 s CPU per simulated s
FAST = EpisodeSettings(charge_planning_time="fixed", time_limit_s=TIME_LIMIT_S)


@pytest.fixture(scope="module")
def tiny(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """Every condition x the four methods, 1 trial, one object, deterministic, 2 worker processes."""
    out = tmp_path_factory.mktemp("tiny") / "campaign"
    summary = run_campaign(
        CONDITIONS, METHODS4, [OBJECT], 1, 0, out, workers=2, settings=FAST, progress=False
    )
    assert summary.n_run == summary.n_episodes == len(CONDITIONS) * len(METHODS4)
    return out


def _rows_by_key(path: Path) -> dict[EpisodeKey, dict]:
    return {row_key(row): row for row in read_episodes(path)}


def _outcome(row: dict) -> tuple:
    return (row["episode_seed"], row["success"], row["failure"], row["grasp_time_s"], row["end_time_s"])


# -- (a) the tiny campaign end to end --------------------------------------------------------------


def test_tiny_campaign_has_one_row_per_condition_and_method(tiny: Path) -> None:
    rows = read_episodes(tiny / EPISODES_FILE)
    keys = [row_key(row) for row in rows]
    assert sorted(keys) == sorted(campaign_keys(CONDITIONS, METHODS4, [OBJECT], 1))
    assert len(set(keys)) == len(keys) == len(CONDITIONS) * len(METHODS4) == 40
    for row in rows:
        assert row["trial"] == 0 and row["wall_time_s"] > 0.0 and row["cpu_time_s"] > 0.0
        assert row["failure"] != ERROR_FAILURE, row["detail"]
        assert row["episode_seed"] == episode_seed(0, row["condition"], OBJECT, 0)  # same for every method
        assert row["seed"] == row["episode_seed"]
        assert set(EpisodeResult.__dataclass_fields__) <= set(row)
    stored = json.loads((tiny / CAMPAIGN_FILE).read_text())
    assert stored["conditions"] == list(CONDITIONS) and stored["methods"] == list(METHODS4)
    assert stored["objects"] == [OBJECT] and stored["trials"] == 1 and stored["seed"] == 0
    assert stored["settings"]["charge_planning_time"] == "fixed"
    assert stored["settings"]["time_limit_s"] == TIME_LIMIT_S


def test_tiny_campaign_report_writes_table_summary_and_plots(tiny: Path, capsys) -> None:
    assert main(["bench", "report", str(tiny)]) == 0
    printed = capsys.readouterr().out
    assert printed == (tiny / "table1.md").read_text()
    table = [line for line in printed.splitlines() if line.startswith("| ")]
    assert table[0] == "| |" + "".join(f" {m} |" for m in METHODS4)
    for condition in CONDITIONS:
        assert any(line.startswith(f"| {condition} ") for line in table)
    csv_lines = (tiny / "table1.csv").read_text().splitlines()
    assert len(csv_lines) == 1 + len(CONDITIONS)
    assert csv_lines[0].split(",")[:5] == [
        "condition",
        "name",
        "full_success_pct",
        "full_grasp_time_s",
        "full_n",
    ]
    summary = json.loads((tiny / "summary.json").read_text())
    rows = read_episodes(tiny / EPISODES_FILE)
    assert summary["simulated_time_s"] == pytest.approx(sum(r["end_time_s"] for r in rows))
    assert summary["worker_wall_time_s"] == pytest.approx(sum(r["wall_time_s"] for r in rows))
    assert summary["sim_speed_per_worker"] == pytest.approx(
        summary["simulated_time_s"] / summary["worker_wall_time_s"]
    )
    assert f"Throughput: {summary['sim_speed_per_worker']:.2f} simulated s per wall s per worker" in printed
    for condition in CONDITIONS:
        for method in METHODS4:
            assert summary["n_episodes"][str(condition)][method] == 1
            assert summary["success_rate"][str(condition)][method] in (0.0, 1.0)
            time_s = summary["grasp_time_s"][str(condition)][method]
            assert (time_s is None) == (summary["success_rate"][str(condition)][method] == 0.0)
    import matplotlib.image

    for name in ("success_by_condition.png", "grasp_time_by_condition.png"):
        image = matplotlib.image.imread(tiny / name)
        assert image.shape[0] > 100 and image.shape[1] > 100


def test_rerunning_a_finished_campaign_runs_nothing(tiny: Path) -> None:
    before = (tiny / EPISODES_FILE).read_bytes()
    summary = run_campaign(
        CONDITIONS, METHODS4, [OBJECT], 1, 0, tiny, workers=2, settings=FAST, progress=False
    )
    assert (summary.n_run, summary.n_skipped) == (0, len(CONDITIONS) * len(METHODS4))
    assert (tiny / EPISODES_FILE).read_bytes() == before


# -- (b) resume after the runner and a worker were killed ------------------------------------------


def _complete_lines(path: Path) -> int:
    return path.read_bytes().count(b"\n") if path.exists() else 0


def _wait_for(predicate, process: subprocess.Popen, timeout_s: float, what: str) -> None:
    deadline = time.monotonic() + timeout_s
    while not predicate():
        if process.poll() is not None:
            pytest.fail(f"the campaign ended (code {process.returncode}) before {what}")
        if time.monotonic() > deadline:
            pytest.fail(f"timed out waiting for {what}")
        time.sleep(0.05)


def _spawned_workers(pid: int) -> list[int]:
    """Process-pool workers (multiprocessing spawn children) of ``pid`` (Linux /proc)."""
    children = Path(f"/proc/{pid}/task/{pid}/children").read_text().split()
    workers = []
    for child in map(int, children):
        try:
            cmdline = Path(f"/proc/{child}/cmdline").read_bytes()
        except FileNotFoundError:
            continue
        if b"spawn_main" in cmdline:
            workers.append(child)
    return workers


@pytest.mark.skipif(not Path("/proc/self/task").exists(), reason="needs Linux /proc to find worker pids")
def test_killed_worker_and_runner_resume_without_lost_or_duplicated_episodes(
    tiny: Path, tmp_path: Path
) -> None:
    out = tmp_path / "campaign"
    conditions, methods, trials = (1, 7), ("full", "one_grasp"), 2
    command = [
        sys.executable, "-m", "seqspa", "bench", "run", "--conditions", "1,7", "--methods", ",".join(methods),
        "--objects", OBJECT, "--trials", str(trials), "--seed", "0", "--out", str(out), "--workers", "2",
        "--deterministic", "--time-limit", str(TIME_LIMIT_S), "--no-progress",
    ]  # fmt: skip
    # the seqspa this test imported (the installed package, or a source tree with its extension built),
    # run from outside the source tree so that its seqspa/ cannot shadow it
    package_root = str(Path(seqspa.__file__).resolve().parent.parent)
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([package_root, os.environ.get("PYTHONPATH", "")])}
    episodes = out / EPISODES_FILE
    with open(tmp_path / "stderr.txt", "wb") as stderr:
        runner = subprocess.Popen(
            command, env=env, cwd=tmp_path, stdout=subprocess.DEVNULL, stderr=stderr, start_new_session=True
        )
        try:
            _wait_for(lambda: _complete_lines(episodes) >= 1, runner, 240.0, "the first row")
            workers = _spawned_workers(runner.pid)
            assert workers, "no worker processes found"
            os.kill(workers[0], signal.SIGKILL)  # the pool breaks; the runner restarts it
            written = _complete_lines(episodes)
            _wait_for(lambda: _complete_lines(episodes) > written, runner, 240.0, "a row after the restart")
        finally:
            with contextlib.suppress(ProcessLookupError):  # the runner and its workers, mid-campaign
                os.killpg(runner.pid, signal.SIGKILL)
            runner.wait()
    assert "a worker process died" in (tmp_path / "stderr.txt").read_text()
    before = read_episodes(episodes)
    total = len(conditions) * len(methods) * trials
    assert 0 < len(before) < total
    with open(episodes, "ab") as handle:  # the runner killed in the middle of a write
        handle.write(b'{"condition": 7, "object_name": "mustard_bottle", "seed": 12, "meth')

    summary = run_campaign(
        conditions, methods, [OBJECT], trials, 0, out, workers=2, settings=FAST, progress=False
    )
    assert (summary.n_skipped, summary.n_run) == (len(before), total - len(before))
    assert episodes.read_bytes().endswith(b"}\n")
    rows = _rows_by_key(episodes)  # raises on a duplicate
    assert sorted(rows) == sorted(campaign_keys(conditions, methods, [OBJECT], trials))
    uninterrupted = _rows_by_key(tiny / EPISODES_FILE)
    for key, row in rows.items():
        assert row["failure"] != ERROR_FAILURE, row["detail"]
        if key.trial == 0:  # the same episode as in the uninterrupted tiny campaign
            assert _outcome(row) == _outcome(uninterrupted[key])


# -- (c) corrupt files and mismatched parameters (no simulation) ------------------------------------


def _fake_result(spec, method="full", seed=None, settings=None) -> EpisodeResult:
    """A stand-in for run_episode: instantaneous, deterministic in the spec."""
    if spec.condition == 3 and method == "one_grasp":
        raise RuntimeError("the simulator exploded")
    success = spec.seed % 2 == 0
    return EpisodeResult(
        condition=spec.condition, object_name=spec.object_name, seed=spec.seed, method=method,
        success=success, failure=None if success else "timeout", grasp_time_s=4.0 if success else None,
        end_time_s=6.0, n_plans=1, n_requests=1, n_feasible_plans=1, planning_times_s=(0.01,),
        charged_times_s=(0.005,), chosen_pregrasp=0, min_clearance_m=0.3, stage_times_s={}, aborts=0,
    )  # fmt: skip


@pytest.fixture
def fake_episodes(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(seqspa.framework, "run_episode", _fake_result)


def _fake_campaign(out: Path, **changes) -> object:
    arguments = dict(conditions=(1, 3), methods=("full", "one_grasp"), objects=[OBJECT], trials=2, seed=0)
    arguments.update(executor="serial", settings=FAST, progress=False)
    arguments.update(changes)
    return run_campaign(**arguments, out_dir=out)


def test_an_episode_that_raises_becomes_an_error_row(fake_episodes, tmp_path: Path) -> None:
    summary = _fake_campaign(tmp_path)
    assert (summary.n_run, summary.n_errors) == (8, 2)
    rows = _rows_by_key(tmp_path / EPISODES_FILE)
    error = rows[EpisodeKey(3, "one_grasp", OBJECT, 1)]
    assert error["failure"] == ERROR_FAILURE and not error["success"]
    assert "RuntimeError: the simulator exploded" in error["detail"]
    assert "Traceback" in error["error_traceback"]
    for key, row in rows.items():  # common random numbers
        assert row["episode_seed"] == rows[key._replace(method="full")]["episode_seed"]


def test_a_corrupt_line_in_the_middle_is_a_clear_error(fake_episodes, tmp_path: Path) -> None:
    _fake_campaign(tmp_path)
    path = tmp_path / EPISODES_FILE
    lines = path.read_bytes().split(b"\n")
    lines[2] = lines[2][: len(lines[2]) // 2]  # cut in the middle, yet followed by a newline
    path.write_bytes(b"\n".join(lines))
    with pytest.raises(CampaignError, match=r"episodes\.jsonl:3: corrupt row"):
        _fake_campaign(tmp_path)
    with pytest.raises(CampaignError, match=r"episodes\.jsonl:3: corrupt row"):
        make_report(tmp_path)
    lines[2] = json.dumps({"condition": 1}).encode()
    path.write_bytes(b"\n".join(lines))
    with pytest.raises(CampaignError, match=r"episodes\.jsonl:3: corrupt row \(missing method"):
        read_episodes(path)
    lines[2] = lines[3]
    path.write_bytes(b"\n".join(lines))
    with pytest.raises(CampaignError, match=r"episodes\.jsonl:4: duplicate episode .* \(first at line 3\)"):
        read_episodes(path)


def test_resuming_with_other_parameters_is_refused_but_extending_is_not(
    fake_episodes, tmp_path: Path
) -> None:
    _fake_campaign(tmp_path)
    with pytest.raises(CampaignError, match="made with seed 0, not 1"):
        _fake_campaign(tmp_path, seed=1)
    with pytest.raises(CampaignError, match="other episode settings .*time_limit_s"):
        run_campaign(
            (1, 3), ("full", "one_grasp"), [OBJECT], 2, 0, tmp_path, executor="serial", progress=False
        )
    with pytest.raises(CampaignError, match=r"conditions \[3\] that this run leaves out"):
        _fake_campaign(tmp_path, conditions=(1,))
    with pytest.raises(CampaignError, match="has 2 trials, this run asks for 1"):
        _fake_campaign(tmp_path, trials=1)
    custom = dataclasses.replace(seqspa.framework.get_method("full"), prediction_error_threshold_m=0.05)
    with pytest.raises(CampaignError, match=r"method 'full' was configured differently \(prediction_error"):
        _fake_campaign(tmp_path, methods=(custom, "one_grasp"))
    # a field the code no longer has (no_prediction's use_prediction before issue 16): refused
    stored = json.loads((tmp_path / CAMPAIGN_FILE).read_text())
    original = json.dumps(stored)
    stored["method_configs"]["full"]["use_prediction"] = True
    (tmp_path / CAMPAIGN_FILE).write_text(json.dumps(stored))
    with pytest.raises(
        CampaignError, match=r"method 'full' was configured differently \(lost use_prediction"
    ):
        _fake_campaign(tmp_path)
    (tmp_path / CAMPAIGN_FILE).write_text(original)
    extended = _fake_campaign(tmp_path, conditions=(1, 3, 7), trials=3)
    assert (extended.n_skipped, extended.n_run) == (8, 3 * 2 * 3 - 8)
    stored = json.loads((tmp_path / CAMPAIGN_FILE).read_text())
    assert (stored["conditions"], stored["trials"]) == ([1, 3, 7], 3)
    assert len(read_episodes(tmp_path / EPISODES_FILE)) == 18


def test_a_second_runner_on_the_same_folder_is_refused(fake_episodes, tmp_path: Path) -> None:
    with _locked(tmp_path), pytest.raises(CampaignError, match="another campaign runner"):
        _fake_campaign(tmp_path)


def test_bad_arguments_are_clear_errors(tmp_path: Path, capsys) -> None:
    for arguments, message in [
        (dict(conditions=(11,)), "11 is not one of"),
        (dict(methods=("nope",)), "method must be one of"),
        (dict(objects=["teapot"]), "'teapot' is not one of"),
        (dict(trials=0), "trials must be a positive integer"),
        (dict(executor="threads"), "executor must be one of"),
    ]:
        with pytest.raises(CampaignError, match=message):
            _fake_campaign(tmp_path, **arguments)
    assert main(["bench", "run", "--conditions", "1-x", "--out", str(tmp_path)]) == 2
    assert "--conditions" in capsys.readouterr().err
    assert main(["bench", "report", str(tmp_path / "missing")]) == 2
    assert "no such file" in capsys.readouterr().err


def test_the_cli_runs_the_new_conditions_and_methods(tmp_path: Path, capsys) -> None:
    out = tmp_path / "new"
    arguments = ["bench", "run", "--conditions", "8-10", "--methods", "constant_velocity,no_prediction"]
    arguments += ["--objects", OBJECT, "--trials", "1", "--time-limit", "0.3", "--deterministic"]
    assert main([*arguments, "--executor", "serial", "--no-progress", "--out", str(out)]) == 0
    rows = read_episodes(out / "episodes.jsonl")
    assert {(r["condition"], r["method"]) for r in rows} == {
        (c, m) for c in (8, 9, 10) for m in ("constant_velocity", "no_prediction")
    }
    assert all(r["failure"] != ERROR_FAILURE for r in rows), [r["detail"] for r in rows]
    configs = json.loads((out / "campaign.json").read_text())["method_configs"]
    assert configs["no_prediction"]["prediction"] == "none"
    assert configs["constant_velocity"]["prediction"] == "constant_velocity"
    capsys.readouterr()


# -- (d) a local Ray instance -----------------------------------------------------------------------


MEASURED_FIELDS = ("wall_time_s", "cpu_time_s", "planning_times_s")
"""Row fields that are wall or CPU times (never reproducible); every other field is."""


def test_tiny_campaign_on_a_local_ray_instance_gives_the_process_executors_rows(
    tiny: Path, tmp_path: Path, monkeypatch
) -> None:
    pytest.importorskip("ray", reason="Ray is an optional extra: pip install 'seqspa[ray]'")
    monkeypatch.chdir(tmp_path)  # Ray's workers start in the driver's directory: not the source tree
    conditions, methods = [1, 4, 9], ["full", "one_grasp"]
    summary = run_campaign(
        conditions,
        methods,
        [OBJECT],
        1,
        0,
        tmp_path,
        workers=2,
        executor="ray",
        settings=FAST,
        progress=False,
    )
    assert summary.n_run == 6
    rows, by_processes = _rows_by_key(tmp_path / EPISODES_FILE), _rows_by_key(tiny / EPISODES_FILE)
    assert sorted(rows) == sorted(campaign_keys(conditions, methods, [OBJECT], 1))
    for key, row in rows.items():
        assert row["failure"] != ERROR_FAILURE, row["detail"]
        assert row["wall_time_s"] > 0.0 and row["cpu_time_s"] > 0.0
        same = {k: v for k, v in row.items() if k not in MEASURED_FIELDS}
        assert same == {k: v for k, v in by_processes[key].items() if k not in MEASURED_FIELDS}


# -- (e) the report's logic on synthetic rows -------------------------------------------------------


def _row(condition: int, method: str, success: bool, time_s: float | None = None, **extra) -> dict:
    failure = None if success else extra.pop("failure", "timeout")
    row = dict(condition=condition, method=method, object_name=extra.pop("object_name", OBJECT), trial=0)
    return {**row, "success": success, "failure": failure, "grasp_time_s": time_s, **extra}


def _synthetic() -> list[dict]:
    rows = []
    for trial, (a, b, c) in enumerate([(True, True, True), (True, True, False), (False, False, False)]):
        # condition 1: full and one_grasp tie on success (2/3), one_grasp is faster -> one_grasp bold
        rows += [{**_row(1, "full", a, 5.0 if a else None), "trial": trial}]
        rows += [{**_row(1, "one_grasp", b, 4.0 if b else None), "trial": trial}]
        rows += [{**_row(1, "no_prediction", c, 3.0 if c else None), "trial": trial}]
    # condition 2: an exact tie (success and time) -> both bold; no_prediction has no episodes
    rows += [_row(2, "full", True, 4.0), _row(2, "one_grasp", True, 4.001)]
    # condition 3: nobody succeeds -> nothing bold; one error row
    rows += [_row(3, "full", False), _row(3, "one_grasp", False, failure="collision")]
    rows += [_row(3, "no_prediction", False, failure=ERROR_FAILURE, object_name="sugar_box")]
    return rows


def test_report_bolds_the_best_breaks_ties_by_time_and_leaves_empty_cells() -> None:
    methods = ["full", "one_grasp", "no_prediction"]
    summary = summarize(_synthetic(), conditions=[1, 2, 3, 4], methods=methods)
    assert summary["best"] == {"1": ["one_grasp"], "2": ["full", "one_grasp"], "3": [], "4": []}
    assert summary["success_rate"]["1"] == pytest.approx(
        {"full": 2 / 3, "one_grasp": 2 / 3, "no_prediction": 1 / 3}
    )
    assert summary["grasp_time_s"]["1"] == {"full": 5.0, "one_grasp": 4.0, "no_prediction": 3.0}
    assert summary["success_rate"]["2"]["no_prediction"] is None
    assert summary["n_episodes"]["4"] == {"full": 0, "one_grasp": 0, "no_prediction": 0}
    assert summary["failures"]["3"] == {
        "full": {"timeout": 1},
        "one_grasp": {"collision": 1},
        "no_prediction": {"error": 1},
    }
    assert summary["n_errors"] == 1
    assert summary["sim_speed_per_worker"] is None  # no row carries its times
    assert "Throughput" not in table1_markdown(summary)
    timed = [{**r, "end_time_s": 6.0, "wall_time_s": 2.0} for r in _synthetic()[:2]]
    timed.append({**_synthetic()[2], "end_time_s": 3.0, "wall_time_s": 0.25})
    timed.append({**_synthetic()[3], "wall_time_s": None})  # an error row: no times
    speed = summarize(timed, methods=methods)
    assert (speed["simulated_time_s"], speed["worker_wall_time_s"]) == (15.0, 4.25)
    assert speed["sim_speed_per_worker"] == pytest.approx(15.0 / 4.25)
    assert "Throughput: 3.53 simulated s per wall s per worker (15 s simulated in 4 s" in table1_markdown(
        speed
    )
    assert summary["by_object"]["success_rate"]["sugar_box"]["no_prediction"] == 0.0
    markdown = table1_markdown(summary)
    lines = markdown.splitlines()
    assert (
        "| 1 linear | 66.7 % [20.8, 93.9] / 5.00 s | **66.7 % [20.8, 93.9] / 4.00 s** "
        "| 33.3 % [6.1, 79.2] / 3.00 s |"
    ) in lines
    assert (
        "| 2 linear_static_obstacles | **100.0 % [20.7, 100.0] / 4.00 s** "
        "| **100.0 % [20.7, 100.0] / 4.00 s** | – |"
    ) in lines
    assert (
        "| 3 linear_belt_obstacle | 0.0 % [0.0, 79.3] / – | 0.0 % [0.0, 79.3] / – | 0.0 % [0.0, 79.3] / – |"
        in lines
    )
    assert summary["success_ci95"]["1"]["full"] == pytest.approx([0.2077, 0.9385], abs=1e-4)
    assert summary["success_ci95"]["4"]["full"] is None
    assert "| 4 linear_external_obstacle | – | – | – |" in lines
    assert "1 episodes ended in an error" in markdown
    assert "| 3 linear_belt_obstacle | timeout 1 | collision 1 | error 1 |" in lines
    csv_lines = table1_csv(summary).splitlines()
    assert csv_lines[1] == (
        "1,linear,66.67,5.0000,3,20.77,93.85,66.67,4.0000,3,20.77,93.85,33.33,3.0000,3,6.15,79.23"
    )
    assert csv_lines[4] == "4,linear_external_obstacle,,,0,,,,,0,,,,,0,,"


def test_make_report_on_synthetic_rows_without_successes(tmp_path: Path) -> None:
    rows = [_row(5, "full", False), _row(6, "ruckig", False, failure="no_plan")]
    (tmp_path / EPISODES_FILE).write_text("".join(json.dumps(r) + "\n" for r in rows))
    markdown = make_report(tmp_path)
    assert "| | full | ruckig |" in markdown  # no campaign.json: known methods first, then the others
    for name in (
        "table1.md",
        "table1.csv",
        "summary.json",
        "success_by_condition.png",
        "grasp_time_by_condition.png",
    ):
        assert (tmp_path / name).stat().st_size > 0
    assert json.loads((tmp_path / "summary.json").read_text())["conditions"] == [5, 6]
    (tmp_path / EPISODES_FILE).write_text("")
    with pytest.raises(CampaignError, match="no episodes yet"):
        make_report(tmp_path)


# -- a user's belt ----------------------------------------------------------------------------------


def test_a_campaign_on_a_users_belt_records_it_runs_on_it_and_refuses_another(tmp_path: Path) -> None:
    import math

    from seqspa.cli import main
    from seqspa.sim.belt_pose import BeltPose

    out = tmp_path / "belt"
    args = ["bench", "run", "--conditions", "1", "--methods", "full", "--objects", OBJECT, "--trials", "1"]
    args += ["--deterministic", "--executor", "serial", "--no-progress", "--time-limit", str(TIME_LIMIT_S)]
    assert main([*args, "--out", str(out), "--belt-yaw-deg", "60", "--belt-height", "0.2"]) == 0
    stored = json.loads((out / "campaign.json").read_text())["belt"]
    assert stored == {"yaw_rad": math.radians(60.0), "height_m": 0.2, "slope_rad": 0.0, "center_xy": None}
    (row,) = read_episodes(out / "episodes.jsonl")
    assert row["failure"] != "error", row.get("detail")
    with pytest.raises(CampaignError, match="made with belt"):  # the same folder, the default belt
        run_campaign([1], ["full"], [OBJECT], 1, 0, out, executor="serial", settings=FAST, progress=False)
    with pytest.raises(CampaignError, match="no linear belt"):
        run_campaign(
            [1, 7], ["full"], [OBJECT], 1, 0, tmp_path / "c7", belt=BeltPose(yaw_rad=1.0), progress=False
        )
    with pytest.raises(CampaignError, match="through the base"):
        run_campaign([1], ["full"], [OBJECT], 1, 0, tmp_path / "bad", belt=BeltPose(center_xy=(0.0, 0.05)))
    assert main([*args, "--out", str(tmp_path / "parse"), "--belt-center", "0.4"]) == 2
