"""Soak test of the planner: memory stays flat and answers stay the same over many solves.

``python -m seqspa.bench.soak --solves 1000000 --json FILE [--scenes 8] [--samples 100]``

A fixed set of seeded scenes (:func:`seqspa.bench.scenes.make_scene`) is planned over and over, in a
fixed cycle per scene: all pregrasps at once (on one thread for even-numbered scenes of the set, on
two threads for odd ones), then each of the first four pregrasps alone (single-trajectory calls);
after every scene one invalid request (NaN in a pregrasp, a start outside the joint limits, a bad
rotation, a negative obstacle size, no pregrasps, a NaN velocity) that must raise ``ValueError``
(``SeqspaError`` from the core, or the Python checks), to run the error paths many times. Every
planner call counts as a solve.

The planner has no wall-clock cap (``time_budget_s = 0``), so each call must return exactly what it
returned the first time (for the two-thread calls with lazy planning, ``plan_all = False``, only the
chosen candidate: which losing candidates are skipped depends on the threads' timing); any
difference (``mismatches``) or any other exception (``unexpected``) is a failure. The resident set
size (``VmRSS`` of ``/proc/self/status``) is read after a warm-up cycle (``rss_start_mb``) and then
``--samples`` times; ``rss_slope_mb_per_100k`` is the least-squares slope
(``rss_slope_second_half_mb_per_100k`` over the later half of the readings, past one-off growth at
the start). Times are wall-clock on this machine: a table, never a test gate.
"""

from __future__ import annotations

import argparse
import dataclasses
import hashlib
import json
import sys
import time
from collections.abc import Callable
from functools import partial
from pathlib import Path
from typing import Any

import numpy as np

from seqspa.bench.scenes import Scene, make_scene
from seqspa.planning.obstacles import Obstacle
from seqspa.planning.planner import Planner, PlanResult
from seqspa.planning.settings import PlannerSettings
from seqspa.robot import Robot

SINGLE_PREGRASPS = 4  # single-trajectory calls per scene and cycle (pregrasps 0..3)


def rss_mb() -> float:
    """This process's resident set size, MB (VmRSS; ru_maxrss where /proc is missing)."""
    try:
        for line in Path("/proc/self/status").read_text().splitlines():
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024.0
    except OSError:
        pass
    import resource

    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def fingerprint(result: PlanResult, chosen_only: bool = False) -> str:
    """A digest of everything deterministic in a plan: statuses, best, trajectories, goals, costs
    (of the chosen candidate only when ``chosen_only``)."""
    digest = hashlib.blake2b(digest_size=16)
    digest.update(repr(result.best).encode())
    candidates = result.candidates
    if chosen_only:
        candidates = () if result.best is None else (candidates[result.best],)
    for c in candidates:
        digest.update(
            f"{c.status}|{c.pregrasp_index}|{c.arrival_time!r}|{c.iterations}|{c.evaluations}".encode()
        )
        digest.update(repr(sorted(c.cost.items())).encode())
        for array in (c.q_goal, c.qd_goal, c.pregrasp_pose, c.pregrasp_velocity):
            digest.update(np.ascontiguousarray(array, dtype=np.float64).tobytes())
        if c.trajectory is not None:
            digest.update(repr(c.trajectory.dt).encode())
            digest.update(np.ascontiguousarray(c.trajectory.control_points).tobytes())
    return digest.hexdigest()


def _request(scene: Scene, **changes: Any) -> dict[str, Any]:
    request = {
        "q": scene.q_start,
        "t_now": scene.t_now,
        "target_motion": scene.target_motion,
        "target_rotation": scene.target_rotation,
        "pregrasps": scene.pregrasps,
        "obstacles": scene.obstacles,
    }
    request.update(changes)
    return request


def _failure_requests(scene: Scene) -> list[tuple[str, dict[str, Any]]]:
    """Invalid requests that must raise ValueError, one kind per entry."""
    nan_pregrasp = scene.pregrasps.copy()
    nan_pregrasp[0, 0, 3] = np.nan
    return [
        ("nan_pregrasp", _request(scene, pregrasps=nan_pregrasp)),
        ("start_outside_limits", _request(scene, q=np.full(6, 7.0))),
        ("bad_rotation", _request(scene, target_rotation=np.zeros((3, 3)))),
        (
            "negative_obstacle",
            _request(scene, obstacles=(*scene.obstacles, Obstacle.box([0.3, 0.3, 0.3], [-0.1, 0.1, 0.1]))),
        ),
        ("no_pregrasps", _request(scene, pregrasps=np.zeros((0, 4, 4)))),
        ("nan_velocity", {**_request(scene), "qd": np.full(6, np.nan)}),
    ]


def _calls(scene_seeds: list[int]) -> list[tuple[str, Callable[[], PlanResult], bool]]:
    """One cycle of (name, call, must_raise); a name ending in "threads2" is a call whose losing
    candidates may differ between runs (two threads, lazy planning), so only its choice is compared."""
    robot = Robot()
    settings = PlannerSettings(time_budget_s=0.0)
    one = Planner(robot, settings)
    two = Planner(robot, dataclasses.replace(settings, threads=2))
    calls: list[tuple[str, Callable[[], PlanResult], bool]] = []
    for k, seed in enumerate(scene_seeds):
        scene = make_scene(seed)
        request = _request(scene)
        if k % 2 == 0:
            calls.append((f"{seed}/multi", partial(one.plan, **request), False))
        else:
            calls.append((f"{seed}/multi_threads2", partial(two.plan, **request), False))
        for i in range(min(SINGLE_PREGRASPS, len(scene.pregrasps))):
            single = _request(scene, pregrasps=scene.pregrasps[i : i + 1])
            calls.append((f"{seed}/single{i}", partial(one.plan, **single), False))
        failures = _failure_requests(scene)
        name, bad = failures[k % len(failures)]
        calls.append((f"{seed}/{name}", partial(one.plan, **bad), True))
    return calls


def run(solves: int, scenes: int = 8, samples: int = 100, seed: int = 0, on_sample=None) -> dict[str, Any]:
    """Plan ``solves`` times (after one warm-up cycle) and sample the RSS; the summary (JSON-ready).

    Args:
        solves: planner calls after the warm-up. scenes: scene seeds seed .. seed + scenes - 1.
        samples: RSS readings after the start one (at even intervals of solves).
        on_sample: called with the summary so far at each reading (the CLI's progress line and
            partial JSON).
    """
    calls = _calls(list(range(seed, seed + scenes)))
    expected: dict[str, str] = {}
    statuses: dict[str, int] = {}
    counts = {"exceptions": 0, "unexpected": 0, "mismatches": 0}
    problems: list[str] = []

    def call(index: int) -> None:
        name, fn, must_raise = calls[index % len(calls)]
        try:
            result = fn()
        except ValueError as error:  # SeqspaError is a ValueError
            counts["exceptions"] += 1
            if not must_raise:
                counts["unexpected"] += 1
                problems.append(f"{name}: {type(error).__name__}: {error}")
            return
        except Exception as error:  # anything else is a bug, but keep soaking
            counts["exceptions"] += 1
            counts["unexpected"] += 1
            problems.append(f"{name}: {type(error).__name__}: {error}")
            return
        if must_raise:
            counts["unexpected"] += 1
            problems.append(f"{name}: returned instead of raising")
            return
        for c in result.candidates:
            statuses[c.status] = statuses.get(c.status, 0) + 1
        digest = fingerprint(result, chosen_only=name.endswith("threads2"))
        if expected.setdefault(name, digest) != digest:
            counts["mismatches"] += 1
            problems.append(f"{name}: result differs from its first solve")

    for index in range(len(calls)):  # warm-up: caches, thread pool, first answers
        call(index)
    warm_exceptions = counts["exceptions"]
    interval = max(1, solves // max(1, samples))
    readings = [(0, rss_mb())]
    start, cpu_start = time.perf_counter(), time.process_time()

    def summary(done: int) -> dict[str, Any]:
        wall, cpu = time.perf_counter() - start, time.process_time() - cpu_start
        x = np.array([r[0] for r in readings], dtype=float)
        y = np.array([r[1] for r in readings], dtype=float)
        slope = float(np.polyfit(x, y, 1)[0] * 1e5) if len(readings) >= 3 else float("nan")
        half = len(readings) // 2  # the later half: past one-off growth (arenas, pools) of the start
        late = (
            float(np.polyfit(x[half:], y[half:], 1)[0] * 1e5) if len(readings) - half >= 3 else float("nan")
        )
        return {
            "solves": done,
            "solves_requested": solves,
            "complete": done == solves,
            "warmup_solves": len(calls),
            "cycle": [name for name, _, _ in calls],
            "scenes": scenes,
            "seed": seed,
            "rss_start_mb": readings[0][1],
            "rss_end_mb": readings[-1][1],
            "rss_max_mb": float(y.max()),
            "rss_slope_mb_per_100k": slope,
            "rss_slope_second_half_mb_per_100k": late,
            "rss_samples": list(readings),
            "wall_time_s": wall,
            "solves_per_s": done / wall if wall > 0 else float("nan"),
            "ms_per_solve": wall / done * 1e3 if done else float("nan"),
            "cpu_ms_per_solve": cpu / done * 1e3 if done else float("nan"),  # all threads of the process
            "exceptions": counts["exceptions"] - warm_exceptions,
            "unexpected": counts["unexpected"],
            "mismatches": counts["mismatches"],
            "problems": problems[:20],
            "candidate_statuses": dict(statuses),
        }

    for done in range(1, solves + 1):
        call(done - 1)
        if done % interval == 0 or done == solves:
            readings.append((done, rss_mb()))
            if on_sample is not None:
                on_sample(summary(done))
    return summary(solves)


def format_table(r: dict[str, Any]) -> str:
    return "\n".join(
        [
            f"soak: {r['solves']} solves after {r['warmup_solves']} warm-up ({r['scenes']} scenes, seed "
            f"{r['seed']}), {r['wall_time_s']:.1f} s = {r['solves_per_s']:.0f} solves/s "
            f"({r['ms_per_solve']:.3f} ms wall, {r['cpu_ms_per_solve']:.3f} ms CPU per solve)",
            f"RSS start {r['rss_start_mb']:.1f} MB, end {r['rss_end_mb']:.1f} MB, "
            f"max {r['rss_max_mb']:.1f} MB, slope {r['rss_slope_mb_per_100k']:+.3f} MB per 100k solves "
            f"({r['rss_slope_second_half_mb_per_100k']:+.3f} over the second half)",
            f"expected exceptions {r['exceptions']}; unexpected outcomes {r['unexpected']}; "
            f"results differing from the first solve {r['mismatches']}",
            f"candidate statuses: {r['candidate_statuses']}",
            *[f"  problem: {p}" for p in r["problems"]],
        ]
    )


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--solves", type=int, default=1_000_000)
    parser.add_argument("--scenes", type=int, default=8, help="scenes in the fixed set")
    parser.add_argument("--seed", type=int, default=0, help="first scene number")
    parser.add_argument("--samples", type=int, default=100, help="RSS readings after the start")
    parser.add_argument("--json", type=Path, default=None, help="also write the results as JSON")
    args = parser.parse_args(argv)
    if args.solves < 1 or args.scenes < 1 or args.samples < 1:
        parser.error("--solves, --scenes and --samples must be >= 1")
    t0 = time.perf_counter()

    def report(partial: dict[str, Any]) -> None:
        print(
            f"{partial['solves']}/{args.solves} solves, RSS {partial['rss_end_mb']:.1f} MB, "
            f"{time.perf_counter() - t0:.0f} s",
            file=sys.stderr,
        )
        if args.json:  # a partial result survives an interrupted soak ("complete": false)
            args.json.write_text(json.dumps(partial, indent=2))

    if args.json:
        args.json.parent.mkdir(parents=True, exist_ok=True)
    result = run(args.solves, args.scenes, args.samples, args.seed, on_sample=report)
    print(format_table(result))
    if args.json:
        args.json.write_text(json.dumps(result, indent=2))
    return 1 if result["unexpected"] or result["mismatches"] else 0


if __name__ == "__main__":
    sys.exit(main())
