"""Exact-check campaign: every trajectory the planner labels feasible, checked by the independent verifier.

``python -m seqspa.bench.verify --scenes 10000 --seed 0 --json FILE [--workers N] [--progress FILE]``

Each seeded scene (:func:`seqspa.bench.scenes.make_scene`) is planned to all its pregrasps, as in the
planner benchmark, and EVERY candidate with status "ok" (not only the chosen one) is checked by
:class:`seqspa.planning.verify.TrajectoryVerifier`: the robot's exact coal meshes every 1 ms against the
obstacles moved along their motions, the robot against itself (its non-adjacent geometry pairs,
:mod:`seqspa.self_collision`, at the same samples), the hardware joint limits, and the end state. A
candidate the
planner calls feasible and the verifier rejects is a *false feasible*: its scene seed and pregrasp index
are listed (``python -m seqspa.bench.verify --scenes 1 --seed SEED`` reproduces it).

The planner runs with ``time_budget_s = 0`` by default (no wall-clock cap), so its output, and hence
every listed seed, is deterministic; ``--time-budget`` plans as in production instead. It also runs
with ``plan_all = True`` (every pregrasp optimized, so every trajectory it could label feasible is
checked); ``--lazy`` skips the candidates that cannot beat a valid one, as in production.

Scenes are spread over worker processes (``--workers``, default ``os.cpu_count()``). One line per scene
is appended to the progress file (default: the JSON path + ``.jsonl``); a rerun with the same file
skips the scenes already there, so an interrupted campaign resumes without losing or repeating scenes.
The exact check dominates the cost (about 0.1 s of CPU per trajectory here, a quarter of it the
self-collision check of 26 geometry pairs; ``self_collision_rejected`` counts the trajectories it
rejected): wall times are a table, never a test gate.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import multiprocessing
import os
import sys
import time
from collections.abc import Iterable, Iterator
from pathlib import Path
from typing import Any

import numpy as np

from seqspa.planning.self_clearance import SELF_CLEARANCE_CAP_M
from seqspa.planning.verify import (
    ANGLE_TOLERANCE_RAD,
    CLEARANCE_CAP_M,
    POSITION_TOLERANCE_M,
    VELOCITY_TOLERANCE_MPS,
)

_WORKER: dict[str, Any] = {}  # per-process planner and verifier (built once by _init_worker)


def _init_worker(time_budget_s: float, step_s: float, plan_all: bool = True) -> None:
    from seqspa.planning.planner import Planner
    from seqspa.planning.settings import PlannerSettings
    from seqspa.planning.verify import TrajectoryVerifier
    from seqspa.robot import Robot

    robot = Robot()
    settings = PlannerSettings(time_budget_s=time_budget_s, threads=1, plan_all=plan_all)
    _WORKER["planner"] = Planner(robot, settings)
    _WORKER["verifier"] = TrajectoryVerifier(robot, step_s=step_s)
    _WORKER["robot"] = robot


def _reasons(report) -> list[str]:
    """Which of the verifier's conditions a report fails."""
    checks = {
        "collision": report.min_clearance_m > 0.0,
        "self_collision": report.min_self_clearance_m > 0.0,
        "velocity_limit": report.max_velocity_ratio <= 1.0,
        "acceleration_limit": report.max_acceleration_ratio <= 1.0,
        "position_limit": report.within_position_limits,
        "terminal_position": report.terminal_position_error_m < POSITION_TOLERANCE_M,
        "terminal_angle": report.terminal_angle_rad < ANGLE_TOLERANCE_RAD,
        "terminal_velocity": report.terminal_velocity_error_mps < VELOCITY_TOLERANCE_MPS,
    }
    return [name for name, ok in checks.items() if not ok]


def check_scene(seed: int, max_pregrasps: int | None = None) -> dict[str, Any]:
    """Plan scene ``seed`` and verify each feasible candidate (in a process set up by _init_worker).

    Returns:
        A JSON-ready record: seed, statuses, best, and one entry per feasible candidate with the
        verifier's numbers (clearance m, errors m / deg / m/s, limit margins as 1 - ratio and rad).
    """
    from seqspa.bench.planner import plan_scene
    from seqspa.bench.scenes import make_scene

    planner, verifier, robot = _WORKER["planner"], _WORKER["verifier"], _WORKER["robot"]
    scene = make_scene(seed)
    if max_pregrasps is not None:
        scene = dataclasses.replace(scene, pregrasps=scene.pregrasps[:max_pregrasps])
    start, cpu_start = time.perf_counter(), time.process_time()
    result = plan_scene(planner, scene)
    plan_s = time.perf_counter() - start
    checked = []
    for candidate in result.candidates:
        if not candidate.feasible:
            continue
        trajectory = candidate.trajectory
        assert trajectory is not None  # a feasible candidate carries its trajectory
        report = verifier.verify(
            trajectory, scene.obstacles, candidate.pregrasp_pose, candidate.pregrasp_velocity
        )
        # Joint position margin at the verifier's own sample times (the report only has a bool).
        times = np.append(np.arange(trajectory.t_start, trajectory.t_end, verifier.step_s), trajectory.t_end)
        q, _, _ = trajectory.sample(times)
        position_margin = float(min(np.min(q - robot.limits.lower), np.min(robot.limits.upper - q)))
        checked.append(
            {
                "pregrasp_index": candidate.pregrasp_index,
                "ok": bool(report.ok),
                "reasons": _reasons(report),
                "min_clearance_m": report.min_clearance_m,
                "min_self_clearance_m": report.min_self_clearance_m,
                "position_error_m": report.terminal_position_error_m,
                "angle_error_deg": math.degrees(report.terminal_angle_rad),
                "velocity_error_mps": report.terminal_velocity_error_mps,
                "velocity_margin": 1.0 - report.max_velocity_ratio,
                "acceleration_margin": 1.0 - report.max_acceleration_ratio,
                "position_limit_margin_rad": position_margin,
                "duration_s": trajectory.duration,
                "samples": report.samples,
            }
        )
    return {
        "seed": seed,
        "statuses": [c.status for c in result.candidates],
        "best": result.best,
        "plan_s": plan_s,
        "check_s": time.perf_counter() - start - plan_s,
        "cpu_s": time.process_time() - cpu_start,  # plan + check, this process
        "self_collision_pairs": len(verifier.self_pairs),
        "checked": checked,
    }


def _check_scene_args(args: tuple[int, int | None]) -> dict[str, Any]:
    return check_scene(*args)


def _records(
    seeds: list[int],
    workers: int,
    time_budget_s: float,
    step_s: float,
    max_pregrasps: int | None,
    plan_all: bool,
) -> Iterator[dict[str, Any]]:
    """Scene records, in completion order (in this process when workers == 1)."""
    if workers <= 1:
        _init_worker(time_budget_s, step_s, plan_all)
        for seed in seeds:
            yield check_scene(seed, max_pregrasps)
        return
    context = multiprocessing.get_context("spawn")  # no fork of a process holding native threads
    with context.Pool(workers, initializer=_init_worker, initargs=(time_budget_s, step_s, plan_all)) as pool:
        yield from pool.imap_unordered(
            _check_scene_args, [(seed, max_pregrasps) for seed in seeds], chunksize=1
        )


def _read_progress(path: Path, seeds: set[int], config: dict[str, Any]) -> dict[int, dict[str, Any]]:
    """Records already in the progress file for these seeds and this configuration (planner budget,
    verifier step, pregrasps); a torn last line is ignored."""
    done: dict[int, dict[str, Any]] = {}
    if not path.is_file():
        return done
    for line in path.read_text().splitlines():
        try:
            record = json.loads(line)
        except json.JSONDecodeError:
            continue
        if isinstance(record, dict) and record.get("seed") in seeds and record.get("config") == config:
            done[int(record["seed"])] = record
    return done


def summarize(records: Iterable[dict[str, Any]]) -> dict[str, Any]:
    """Aggregate scene records into the campaign's numbers (see the module docstring)."""
    records = sorted(records, key=lambda r: r["seed"])
    statuses: dict[str, int] = {}
    checked = []
    false_cases = []
    for record in records:
        for status in record["statuses"]:
            statuses[status] = statuses.get(status, 0) + 1
        for entry in record["checked"]:
            checked.append(entry)
            if not entry["ok"]:
                false_cases.append(
                    {
                        "seed": record["seed"],
                        "pregrasp_index": entry["pregrasp_index"],
                        "chosen": entry["pregrasp_index"] == record["best"],
                        "reasons": entry["reasons"],
                        "min_clearance_m": entry["min_clearance_m"],
                    }
                )

    def extreme(key: str, pick=min) -> float | None:
        values = [entry[key] for entry in checked if key in entry]
        return float(pick(values)) if values else None

    def seed_of(key: str, pick=min) -> int | None:
        pairs = [(entry[key], record["seed"]) for record in records for entry in record["checked"]]
        return pick(pairs, key=lambda pair: pair[0])[1] if pairs else None

    return {
        "scenes": len(records),
        "candidates": sum(len(r["statuses"]) for r in records),
        "feasible": len(checked),
        "false_feasible": len(false_cases),
        "false_feasible_cases": false_cases,
        "false_feasible_seeds": sorted({case["seed"] for case in false_cases}),
        "self_collision_checked": True,
        "self_collision_pairs": max(
            (r["self_collision_pairs"] for r in records if "self_collision_pairs" in r), default=None
        ),
        "self_collision_rejected": sum("self_collision" in entry["reasons"] for entry in checked),
        "self_clearance_cap_m": SELF_CLEARANCE_CAP_M,
        "min_self_clearance_m": extreme("min_self_clearance_m"),
        "scenes_with_a_plan": sum(r["best"] is not None for r in records),
        "candidate_statuses": statuses,
        "clearance_cap_m": CLEARANCE_CAP_M,
        "min_clearance_m": extreme("min_clearance_m"),
        "min_clearance_seed": seed_of("min_clearance_m"),
        "max_position_error_m": extreme("position_error_m", max),
        "max_angle_error_deg": extreme("angle_error_deg", max),
        "max_velocity_error_mps": extreme("velocity_error_mps", max),
        "min_velocity_margin": extreme("velocity_margin"),
        "min_acceleration_margin": extreme("acceleration_margin"),
        "min_position_limit_margin_rad": extreme("position_limit_margin_rad"),
        "checked_samples": int(sum(entry["samples"] for entry in checked)),
        "plan_s_total": float(sum(r["plan_s"] for r in records)),
        "check_s_total": float(sum(r["check_s"] for r in records)),
        "cpu_s_per_scene": float(np.mean([r["cpu_s"] for r in records if "cpu_s" in r]))
        if any("cpu_s" in r for r in records)
        else None,
    }


def run(
    scenes: int,
    seed: int = 0,
    workers: int | None = None,
    time_budget_s: float = 0.0,
    step_s: float = 1e-3,
    max_pregrasps: int | None = None,
    progress: Path | None = None,
    on_record=None,
    plan_all: bool = True,
) -> dict[str, Any]:
    """Plan and verify scenes seed .. seed + scenes - 1; the summary dict (JSON-ready).

    Args:
        scenes: number of scenes; seed: the first scene number.
        workers: processes (default os.cpu_count(); 1 = this process).
        time_budget_s: the planner's wall-clock cap per trajectory, s (0 = none: deterministic).
        step_s: the verifier's sampling step, s (1 ms is the campaign's; coarser only for smoke tests).
        max_pregrasps: plan only the first this many pregrasps of each scene (None = all 10).
        progress: JSONL file of scene records to append to and resume from (None = none).
        plan_all: optimize every pregrasp (``PlannerSettings.plan_all``), so that every trajectory
            the planner can label feasible is checked; False plans lazily, as in production.
        on_record: called with (records done, total) after each scene (the CLI's progress line).
    """
    workers = (os.cpu_count() or 1) if workers is None else max(1, int(workers))
    seeds = list(range(seed, seed + scenes))
    config = {
        "time_budget_s": time_budget_s,
        "step_s": step_s,
        "max_pregrasps": max_pregrasps,
        "plan_all": plan_all,
        "self_collision": True,  # records of runs without the self-collision check are not reused
    }
    done = _read_progress(progress, set(seeds), config) if progress is not None else {}
    todo = [s for s in seeds if s not in done]
    start = time.perf_counter()
    records = dict(done)
    stream = progress.open("a") if progress is not None else None
    try:
        if todo:
            for record in _records(todo, workers, time_budget_s, step_s, max_pregrasps, plan_all):
                record["config"] = config
                records[record["seed"]] = record
                if stream is not None:
                    stream.write(json.dumps(record) + "\n")
                    stream.flush()
                if on_record is not None:
                    on_record(len(records), len(seeds))
    finally:
        if stream is not None:
            stream.close()
    wall = time.perf_counter() - start
    summary = summarize(records.values())
    summary.update(
        {
            "seed": seed,
            "workers": workers,
            "time_budget_s": time_budget_s,
            "step_s": step_s,
            "max_pregrasps": max_pregrasps,
            "plan_all": plan_all,
            "resumed_scenes": len(done),
            "wall_time_s": wall,
            "scenes_per_s_this_run": len(todo) / wall if todo and wall > 0 else None,
        }
    )
    return summary


def _fmt(value: float | None, spec: str) -> str:
    return "-" if value is None else format(value, spec)


def format_table(r: dict[str, Any]) -> str:
    rate = r["scenes_per_s_this_run"]
    lines = [
        f"scenes {r['scenes']} (seed {r['seed']}, {r['workers']} workers, "
        f"time budget {r['time_budget_s']} s, verifier step {r['step_s'] * 1e3:g} ms): "
        f"candidates {r['candidates']}, feasible {r['feasible']}, FALSE FEASIBLE {r['false_feasible']}",
        f"candidate statuses: {r['candidate_statuses']}",
        f"{'exact check over all feasible trajectories':<48} {'value':>12}",
        f"{'  min clearance, m (capped at ' + format(r['clearance_cap_m'], 'g') + ')':<48} "
        f"{_fmt(r['min_clearance_m'], '>12.5f')}   seed {r['min_clearance_seed']}",
        f"{'  min self clearance, m (capped at ' + format(r['self_clearance_cap_m'], 'g') + ')':<48} "
        f"{_fmt(r['min_self_clearance_m'], '>12.5f')}   rejected by it {r['self_collision_rejected']}",
        f"{'  max terminal position error, m':<48} {_fmt(r['max_position_error_m'], '>12.2e')}",
        f"{'  max terminal angle error, deg':<48} {_fmt(r['max_angle_error_deg'], '>12.2e')}",
        f"{'  max terminal velocity error, m/s':<48} {_fmt(r['max_velocity_error_mps'], '>12.2e')}",
        f"{'  min velocity margin (1 - |qd|/limit)':<48} {_fmt(r['min_velocity_margin'], '>12.4f')}",
        f"{'  min acceleration margin (1 - |qdd|/limit)':<48} {_fmt(r['min_acceleration_margin'], '>12.4f')}",
        f"{'  min joint position margin, rad':<48} {_fmt(r['min_position_limit_margin_rad'], '>12.4f')}",
        f"wall {r['wall_time_s']:.1f} s, CPU {_fmt(r['cpu_s_per_scene'], '.2f')} s per scene"
        + (f", {rate:.4f} scenes/s this run" if rate else "")
        + (f" ({r['resumed_scenes']} scenes resumed from the progress file)" if r["resumed_scenes"] else ""),
    ]
    if r["false_feasible_cases"]:
        lines.append("false feasible (seed, pregrasp, reasons): reproduce with --scenes 1 --seed SEED")
        lines += [
            f"  {c['seed']:>6} {c['pregrasp_index']:>3} {','.join(c['reasons'])}"
            f" clearance {c['min_clearance_m']:.5f}{' (chosen)' if c['chosen'] else ''}"
            for c in r["false_feasible_cases"]
        ]
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenes", type=int, default=10000)
    parser.add_argument("--seed", type=int, default=0, help="first scene number")
    parser.add_argument("--workers", type=int, default=None, help="processes (default: os.cpu_count())")
    parser.add_argument(
        "--time-budget", type=float, default=0.0, help="planner time_budget_s (0 = none: deterministic)"
    )
    parser.add_argument("--step", type=float, default=1e-3, help="verifier sampling step, s")
    parser.add_argument(
        "--pregrasps", type=int, default=None, help="plan only the first N pregrasps (default: all)"
    )
    parser.add_argument(
        "--lazy", action="store_true", help="plan_all=False (production): skip hopeless candidates"
    )
    parser.add_argument("--json", type=Path, default=None, help="also write the results as JSON")
    parser.add_argument(
        "--progress",
        type=Path,
        default=None,
        help="JSONL of scene records to resume from (default: JSON + .jsonl)",
    )
    parser.add_argument("--no-progress", action="store_true", help="keep no progress file")
    args = parser.parse_args(argv)
    if args.scenes < 1:
        parser.error("--scenes must be >= 1")
    if not args.step > 0:
        parser.error("--step must be > 0")
    if args.pregrasps is not None and args.pregrasps < 1:
        parser.error("--pregrasps must be >= 1")
    progress = args.progress
    if progress is None and args.json is not None and not args.no_progress:
        progress = args.json.with_name(args.json.name + ".jsonl")
    if args.json is not None:
        args.json.parent.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()

    def report(done: int, total: int) -> None:
        elapsed = time.perf_counter() - t0
        if sys.stderr.isatty():
            print(f"\r{done}/{total} scenes, {elapsed:.0f} s", end="", file=sys.stderr, flush=True)
        elif done % 10 == 0 or done == total:
            print(f"{done}/{total} scenes, {elapsed:.0f} s", file=sys.stderr, flush=True)

    result = run(
        args.scenes,
        args.seed,
        args.workers,
        args.time_budget,
        args.step,
        args.pregrasps,
        progress=progress,
        on_record=report,
        plan_all=not args.lazy,
    )
    print(file=sys.stderr)
    print(format_table(result))
    if args.json:
        args.json.write_text(json.dumps(result, indent=2))
    return 1 if result["false_feasible"] else 0


if __name__ == "__main__":
    sys.exit(main())
