"""Baseline comparison: the planner benchmark for seqspa vs OMPL+toppra, and optionally a campaign.

``python -m baselines.compare [--scenes 50] [--seed 0] [--campaign DIR --conditions 1,3 --trials 2]``

1. Planner table: :func:`seqspa.bench.planner.run` on the same seeded scenes, seqspa's optimizer and
   the OMPL RRT-Connect + toppra baseline answering the same call, both checked by the same
   independent verifier; the two methods side by side (success, times, ratio).
2. Campaign table (``--campaign DIR``): a small :func:`seqspa.bench.campaign.run_campaign` with the
   four seqspa methods and every baseline the framework knows by name (``ompl_toppra``, ``ruckig``,
   ``pbvs`` in :data:`seqspa.framework.METHODS`), then its report. Skipped with a note when the
   campaign module is not importable; baselines not yet registered in the framework are listed.

Times are wall-clock on this machine: a table, never a test gate.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

SEQSPA_METHODS = ("full", "one_grasp", "no_prediction", "no_prediction_one_grasp")
BASELINE_METHODS = ("ompl_toppra", "ruckig", "pbvs")


def planner_table(r: dict) -> str:
    """seqspa and OMPL+toppra side by side from a :func:`seqspa.bench.planner.run` result."""
    ratio = r["ompl_toppra_ms_median"] / r["seqspa_multi_ms_median_same_scenes"]
    rows = [
        ("scenes planned", f"{r['scenes']}", f"{r['ompl_toppra_scenes']}"),
        (
            "solvable scenes (see the benchmark docs)",
            f"{r['solvable_scenes']}",
            f"{r['ompl_toppra_solvable_scenes']}",
        ),
        ("planned and verified", f"{r['successful_scenes']}", f"{r['ompl_toppra_successful_scenes']}"),
        (
            "success rate (each over its solvable)",
            f"{r['success_rate']:.3f}",
            f"{r['ompl_toppra_success_rate']:.3f}",
        ),
        (
            "success rate, same scenes + denominator",
            f"{r['seqspa_success_rate_same_scenes']:.3f}",
            f"{r['ompl_toppra_success_rate']:.3f}",
        ),
        ("false feasible", f"{r['false_feasible']}", f"{r['ompl_toppra_false_feasible']}"),
        (
            "one trajectory ms, median",
            f"{r['solve_ms_median']:.2f}",
            f"{r['ompl_toppra_solve_ms_median']:.2f}",
        ),
        ("one trajectory ms, p90", f"{r['solve_ms_p90']:.2f}", f"{r['ompl_toppra_solve_ms_p90']:.2f}"),
        (
            "all pregrasps ms, median (same scenes)",
            f"{r['seqspa_multi_ms_median_same_scenes']:.2f}",
            f"{r['ompl_toppra_ms_median']:.2f}",
        ),
        (
            "all pregrasps ms, p90 (same scenes)",
            f"{r['seqspa_multi_ms_p90_same_scenes']:.2f}",
            f"{r['ompl_toppra_ms_p90']:.2f}",
        ),
    ]
    lines = [f"{'planner benchmark (seed ' + str(r['seed']) + ')':<40} {'seqspa':>12} {'OMPL+toppra':>14}"]
    lines += [f"{label:<40} {a:>12} {b:>14}" for label, a, b in rows]
    lines.append(f"speed ratio optimizer : OMPL+toppra (all pregrasps, median) = 1 : {ratio:.0f}")
    return "\n".join(lines)


def campaign_table(args: argparse.Namespace) -> str:
    """Run the campaign and return its report, or a note saying why it was skipped."""
    try:
        from seqspa.bench.campaign import run_campaign
        from seqspa.framework import METHODS
    except ImportError as error:
        return f"campaign skipped: seqspa.bench.campaign is not importable ({error})"
    try:
        from seqspa.bench.report import make_report
    except ImportError:
        try:
            from seqspa.bench.campaign import make_report  # type: ignore[attr-defined,no-redef]
        except ImportError as error:
            return f"campaign skipped: no make_report ({error})"
    baselines = [m for m in BASELINE_METHODS if m in METHODS]
    missing = [m for m in BASELINE_METHODS if m not in METHODS]
    methods = [m for m in SEQSPA_METHODS if m in METHODS] + baselines
    conditions = [int(c) for c in args.conditions.split(",")]
    run_campaign(
        conditions,
        methods,
        args.objects,
        args.trials,
        args.seed,
        args.campaign,
        workers=args.workers,
        progress=False,
    )
    report = make_report(args.campaign)
    note = (
        f"\n(baselines not registered in seqspa.framework.METHODS, so not run: {missing})" if missing else ""
    )
    return report + note


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenes", type=int, default=50, help="planner benchmark scenes")
    parser.add_argument("--seed", type=int, default=0, help="first scene number / campaign seed")
    parser.add_argument(
        "--ompl-scenes", type=int, default=None, help="scenes also planned by OMPL+toppra (default: all)"
    )
    parser.add_argument("--campaign", type=Path, default=None, help="also run a campaign into this folder")
    parser.add_argument("--conditions", default="1,3", help="campaign conditions, comma-separated")
    parser.add_argument("--objects", default="all", help="campaign objects, comma-separated, or all")
    parser.add_argument("--trials", type=int, default=2, help="campaign trials per object and condition")
    parser.add_argument("--workers", type=int, default=None, help="campaign worker processes")
    parser.add_argument("--json", type=Path, default=None, help="also write the planner results as JSON")
    args = parser.parse_args(argv)
    if args.scenes < 1:
        parser.error("--scenes must be >= 1")
    from seqspa.bench.planner import run

    ompl_scenes = args.scenes if args.ompl_scenes is None else args.ompl_scenes
    if ompl_scenes < 1:
        parser.error("--ompl-scenes must be >= 1")
    result = run(args.scenes, args.seed, 0, ompl_scenes)
    print(planner_table(result))
    if args.json:
        args.json.write_text(json.dumps(result, indent=2))
    if args.campaign is not None:
        print()
        print(campaign_table(args))
    return 0


if __name__ == "__main__":
    sys.exit(main())
