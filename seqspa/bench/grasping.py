"""Benchmark of grasp planning: database build, re-evaluated representatives, online filter + rank.

Usage::

    python -m seqspa.bench.grasping --json FILE [--objects NAME ...] [--build-candidates N]
        [--trials N] [--reeval-trials N] [--filter-calls N] [--workers N] [--seed S]

Per shipped object:

- **build**: a reduced ``build_database`` run (the full pipeline: 10 000 surface samples, antipodal
  filter, collision check, ``--build-candidates`` candidates x ``--trials`` noisy pybullet lifts over
  ``--workers`` processes): wall time and physics candidates evaluated per second. The shipped
  database's own full build (from its metadata) is reported beside it.
- **top-10**: the shipped database clustered (k = 10, seed 0); each representative re-evaluated with
  ``--reeval-trials`` fresh-noise lifts (a noise seed the build never used). Reported: the mean
  success over the 10 representatives and the worst representative.
- **filter + rank**: ``PregraspFilter.filter_and_rank`` with the 10 pregrasps, IK on the robot, 3
  obstacles per call (condition 5 of METHOD.md section 12.2: one static box in a region around the
  base, one on the belt beside the target, one external box above the belt), the target at a random
  belt pose: wall time per call, median and p90.

Targets (issue 5): ``top10_success_min`` >= 0.9, filter + rank <= 1 ms median. Timing is reported,
never asserted.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

from seqspa.grasping import (
    OBJECT_NAMES,
    BuildSettings,
    EvaluationSettings,
    PregraspFilter,
    build_database,
    cluster_grasps,
    evaluate_grasps,
    load_database,
    load_gripper,
    load_object,
    make_pregrasps,
    shipped_database_path,
)
from seqspa.robot import OrientedBoxes
from seqspa.se3 import pose, rotation_about

REEVAL_SEED = 1_000_003  # the shipped databases were built with seed 0: this noise is fresh


def _scenario(rng: np.random.Generator, obj) -> tuple[np.ndarray, OrientedBoxes]:
    """A target pose on the belt and 3 obstacles (static, on the belt, external)."""
    r = rng.uniform(0.35, 0.55)
    x = rng.uniform(-0.30, 0.30)
    T_WO = pose(rotation_about((0, 0, 1), rng.uniform(-math.pi, math.pi)), (x, r, -obj.bottom_z))
    centers, halves, rotations = [], [], []
    # Static: a 0.06 x 0.06 x U[0.3, 0.6] box in an azimuth sector of the 0.30-0.55 m annulus.
    sector = [(10, 60), (120, 170), (200, 340)][rng.integers(3)]
    azimuth = math.radians(rng.uniform(*sector))
    radius = rng.uniform(0.30, 0.55)
    height = rng.uniform(0.3, 0.6)
    centers.append((radius * math.cos(azimuth), radius * math.sin(azimuth), 0.5 * height))
    halves.append((0.03, 0.03, 0.5 * height))
    rotations.append(rotation_about((0, 0, 1), rng.uniform(-math.pi, math.pi)))
    # On the belt, beside the target.
    side, tall = rng.uniform(0.05, 0.08), rng.uniform(0.08, 0.20)
    dx = rng.choice([-1.0, 1.0]) * rng.uniform(0.12, 0.20)
    centers.append((x + dx, r + rng.uniform(-0.05, 0.05), 0.5 * tall))
    halves.append((0.5 * side, 0.5 * side, 0.5 * tall))
    rotations.append(np.eye(3))
    # External, above the belt.
    size = rng.uniform(0.08, 0.15)
    centers.append((x + rng.uniform(-0.3, 0.3), r + rng.uniform(-0.1, 0.1), rng.uniform(0.2, 0.8)))
    halves.append((0.5 * size,) * 3)
    rotations.append(np.eye(3))
    return T_WO, OrientedBoxes(np.array(centers), np.array(rotations), np.array(halves), ("obstacle",) * 3)


def bench_object(name: str, args: argparse.Namespace, robot) -> dict[str, Any]:
    from seqspa import HOME_Q

    obj = load_object(name)
    gripper = load_gripper()
    row: dict[str, Any] = {"object": name}

    settings = BuildSettings(  # a timed build: its yield is not the point (min_grasps 0: no check)
        seed=args.seed,
        n_evaluate=args.build_candidates,
        min_grasps=0,
        evaluation=EvaluationSettings(n_trials=args.trials),
    )
    started = time.perf_counter()
    small = build_database(obj, settings, workers=args.workers, gripper=gripper)
    row["build_s"] = time.perf_counter() - started
    row["build_candidates"] = int(small.metadata["counts"]["evaluated"])
    row["build_trials_run"] = int(small.metadata["counts"]["trials_run"])
    row["candidates_per_s"] = row["build_candidates"] / max(small.metadata["timing"]["evaluation_s"], 1e-9)
    row["trials_per_s"] = row["build_trials_run"] / max(small.metadata["timing"]["evaluation_s"], 1e-9)
    row["sampling_s"] = row["build_s"] - small.metadata["timing"]["evaluation_s"]

    db = load_database(shipped_database_path(name), gripper=gripper, object_name=name)
    shipped = db.metadata
    row["shipped_grasps"] = len(db)
    row["shipped_build_s"] = shipped["timing"]["total_s"]
    row["shipped_evaluated"] = shipped["counts"]["evaluated"]
    row["shipped_success_median"] = float(np.median(db.success_rate))

    clusters = cluster_grasps(db.T_OG, k=10, seed=0, success_rate=db.success_rate)
    reps = clusters.representative
    results = evaluate_grasps(
        obj,
        db.T_OG[reps],
        reps,
        REEVAL_SEED + args.seed,
        EvaluationSettings(n_trials=args.reeval_trials, early_stop=False),
        workers=args.workers,
        chunk_size=max(1, math.ceil(len(reps) / max(1, args.workers))),
        gripper=gripper,
    )
    rates = results[:, 0] / results[:, 1]
    row["top10_success"] = float(results[:, 0].sum() / results[:, 1].sum())
    row["top10_worst_representative"] = float(rates.min())
    row["top10_rates"] = rates.round(3).tolist()

    pregrasps = make_pregrasps(db, clusters, gripper=gripper)
    grasp_filter = PregraspFilter(pregrasps, obj=obj, gripper=gripper)
    rng = np.random.default_rng(args.seed)
    ee = robot.fk(HOME_Q)
    times, survivors = [], []
    for call in range(args.filter_calls + 20):
        T_WO, obstacles = _scenario(rng, obj)
        t0 = time.perf_counter()
        result = grasp_filter.filter_and_rank(T_WO, obstacles, ee, HOME_Q, robot)
        elapsed = time.perf_counter() - t0
        if call >= 20:  # warm-up
            times.append(elapsed * 1e3)
            survivors.append(len(result))
    times_arr = np.array(times)
    row["filter_rank_ms_median"] = float(np.median(times_arr))
    row["filter_rank_ms_p90"] = float(np.percentile(times_arr, 90))
    row["survivors_median"] = float(np.median(survivors))
    row["pregrasps"] = len(pregrasps)
    row["_times_ms"] = times_arr
    return row


def _table(rows: list[dict[str, Any]]) -> str:
    header = (
        f"{'object':<16} {'build s':>8} {'cand/s':>7} {'trials/s':>8} {'db K':>5} {'db build s':>10} "
        f"{'top10 succ':>10} {'worst rep':>9} {'f+r ms med':>10} {'p90':>6} {'kept/10':>7}"
    )
    lines = [header, "-" * len(header)]
    for r in rows:
        lines.append(
            f"{r['object']:<16} {r['build_s']:8.1f} {r['candidates_per_s']:7.2f} {r['trials_per_s']:8.1f} "
            f"{r['shipped_grasps']:5d} {r['shipped_build_s']:10.0f} {r['top10_success']:10.3f} "
            f"{r['top10_worst_representative']:9.2f} {r['filter_rank_ms_median']:10.3f} "
            f"{r['filter_rank_ms_p90']:6.3f} {r['survivors_median']:7.1f}"
        )
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--json", type=Path, required=True, help="output JSON file")
    parser.add_argument("--objects", nargs="*", default=list(OBJECT_NAMES), help="shipped objects")
    parser.add_argument("--build-candidates", type=int, default=24, help="candidates of the timed build")
    parser.add_argument("--trials", type=int, default=20, help="lifts per candidate in the timed build")
    parser.add_argument("--reeval-trials", type=int, default=20, help="fresh lifts per representative")
    parser.add_argument("--filter-calls", type=int, default=1000, help="timed filter + rank calls per object")
    parser.add_argument("--workers", type=int, default=1, help="physics processes")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args(argv)

    from tqdm import tqdm

    import seqspa

    robot = seqspa.Robot()
    rows = [bench_object(name, args, robot) for name in tqdm(args.objects, desc="objects", file=sys.stderr)]
    all_times = np.concatenate([r.pop("_times_ms") for r in rows])
    report = {
        "objects": {r["object"]: r for r in rows},
        "top10_success_min": min(r["top10_success"] for r in rows),
        "top10_worst_representative": min(r["top10_worst_representative"] for r in rows),
        "filter_rank_ms_median": float(np.median(all_times)),  # over every timed call of every object
        "filter_rank_ms_p90": float(np.percentile(all_times, 90)),
        "targets": {"top10_success_min": 0.9, "filter_rank_ms_median": 1.0},
        "settings": vars(args) | {"json": str(args.json)},
    }
    args.json.parent.mkdir(parents=True, exist_ok=True)
    args.json.write_text(json.dumps(report, indent=2) + "\n")
    print(_table(rows))
    print(
        f"top10_success_min = {report['top10_success_min']:.3f} (target >= 0.9); filter+rank median "
        f"{report['filter_rank_ms_median']:.3f} ms, p90 {report['filter_rank_ms_p90']:.3f} ms "
        "(target <= 1 ms median; 10 pregrasps, 3 obstacles, IK)"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
