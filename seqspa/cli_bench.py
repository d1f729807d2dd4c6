"""``seqspa bench``: run (a campaign, or the fault campaign) and report."""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path
from typing import Any

from seqspa.cli_objects import add_object_dir, register_dirs

__all__ = ["RUN_DEFAULTS", "add_bench_commands", "bench_report", "bench_run", "parse_conditions"]


def parse_conditions(text: str) -> list[int]:
    """``1-10``, ``1,3,5`` or a mix (``1-3,7``) as a list of condition numbers."""
    conditions: list[int] = []
    for part in text.split(","):
        part = part.strip()
        if "-" in part:
            low, _, high = part.partition("-")
            conditions += range(int(low), int(high) + 1)
        elif part:
            conditions.append(int(part))
    return conditions


def _split(text: str) -> list[str]:
    return [item.strip() for item in text.split(",") if item.strip()]


RUN_DEFAULTS: dict[str, dict[str, Any]] = {
    "table1": {"conditions": "1-10", "methods": "all", "trials": 40},
    "faults": {"conditions": "1-5", "methods": "full", "trials": 10},
}
"""``seqspa bench run``'s defaults of --conditions, --methods and --trials per --mode."""


def bench_run(args: argparse.Namespace) -> int:
    """Run or resume a campaign: one JSON line per episode in --out/episodes.jsonl."""
    import logging

    from seqspa.bench.campaign import CampaignError, run_campaign
    from seqspa.framework import METHODS, EpisodeSettings

    logging.basicConfig(level=logging.WARNING, format="%(message)s")
    faults = args.mode == "faults"
    defaults = RUN_DEFAULTS["faults" if faults else "table1"]
    text = args.conditions or defaults["conditions"]
    try:
        conditions = parse_conditions(text)
    except ValueError:
        print(f"seqspa bench run: --conditions: expected e.g. 1-10 or 1,3,5, got {text!r}", file=sys.stderr)
        return 2
    method_text = args.methods or defaults["methods"]
    methods = list(METHODS) if method_text == "all" else _split(method_text)
    objects = "all" if args.objects == "all" else _split(args.objects)
    try:
        register_dirs(args.object_dir)
    except ValueError as error:
        print(f"seqspa bench run: {error}", file=sys.stderr)
        return 2
    trials = args.trials if args.trials is not None else int(defaults["trials"])
    try:
        belt = _belt_pose(args)
    except ValueError as error:
        print(f"seqspa bench run: {error}", file=sys.stderr)
        return 2
    options = {
        "workers": args.workers,
        "executor": args.executor,
        "progress": not args.no_progress,
        "ray_address": args.ray_address,
    }
    try:
        settings = EpisodeSettings(
            charge_planning_time="fixed" if args.deterministic else "measured",
            time_limit_s=args.time_limit,
            perception=args.perception,
        )
        if faults:
            from seqspa.bench.fault_campaign import run_fault_campaign

            classes = "all" if args.faults == "all" else _split(args.faults)
            runs = run_fault_campaign(
                args.out, classes, conditions, methods, objects, trials, args.seed, settings, **options
            )
            n_run, n_success = sum(r.n_run for r in runs), sum(r.n_success for r in runs)
            print(f"{n_run} episodes run ({n_success} successful) in {len(runs)} fault classes -> {args.out}")
            print(f"report: seqspa bench report {args.out}")
            return 0
        summary = run_campaign(
            conditions,
            methods,
            objects,
            trials=trials,
            seed=args.seed,
            out_dir=args.out,
            settings=settings,
            belt=belt,
            **options,
        )
    except (CampaignError, ValueError) as error:
        print(f"seqspa bench run: {error}", file=sys.stderr)
        return 2
    print(
        f"{summary.n_run} episodes run ({summary.n_success} successful, {summary.n_errors} errors), "
        f"{summary.n_skipped} already done, {summary.n_episodes} in the campaign, "
        f"{summary.wall_time_s:.0f} s -> {Path(args.out) / 'episodes.jsonl'}"
    )
    print(f"report: seqspa bench report {args.out}")
    return 0


def _belt_pose(args: argparse.Namespace):
    """The --belt-* flags as a :class:`~seqspa.sim.belt_pose.BeltPose`, or None when none is given."""
    from seqspa.sim.belt_pose import BeltPose

    given = (args.belt_yaw_deg, args.belt_height, args.belt_slope_deg, args.belt_center)
    if all(v is None for v in given):
        return None
    centre = None
    if args.belt_center is not None:
        parts = args.belt_center.split(",")
        try:
            x, y = (float(v) for v in parts)
        except ValueError:
            raise ValueError(f"--belt-center: expected X,Y in m, got {args.belt_center!r}") from None
        centre = (x, y)
    return BeltPose(
        yaw_rad=math.radians(args.belt_yaw_deg or 0.0),
        height_m=float(args.belt_height or 0.0),
        slope_rad=math.radians(args.belt_slope_deg or 0.0),
        center_xy=centre,
    )


def bench_report(args: argparse.Namespace) -> int:
    """Write Table 1 (Markdown, CSV), summary.json and plots into DIR (a fault campaign: its fault
    table, faults.md); print the Markdown."""
    from seqspa.bench.campaign import CampaignError
    from seqspa.bench.fault_campaign import fault_report, is_fault_campaign
    from seqspa.bench.report import make_report

    try:
        markdown = fault_report(args.dir) if is_fault_campaign(args.dir) else make_report(args.dir)
    except CampaignError as error:
        print(f"seqspa bench report: {error}", file=sys.stderr)
        return 2
    print(markdown, end="")
    return 0


def add_bench_commands(commands) -> None:
    bench = commands.add_parser("bench", help="experiment campaigns: run, report")
    sub = bench.add_subparsers(dest="bench_command", required=True)
    run = sub.add_parser("run", help="run or resume a campaign (parallel, progress bar, resumable)")
    run.add_argument(
        "--mode",
        choices=("table1", "faults"),
        default="table1",
        help="table1: one campaign; faults: one per fault class into --out/<class> (issue 18)",
    )
    run.add_argument(
        "--conditions",
        default=None,
        help="working conditions: 1-10 (8-10: issue 16's), 1,3,5 or a mix (default 1-10; faults: 1-5)",
    )
    run.add_argument(
        "--methods",
        default=None,
        help="comma-separated method names, or all, baselines included (default all; faults: full)",
    )
    run.add_argument(
        "--objects",
        default="all",
        help="comma-separated object names or paths (an object folder, mesh or database), or all (shipped)",
    )
    add_object_dir(run)
    run.add_argument(
        "--trials", type=int, default=None, help="episodes per condition, object and method (40; faults: 10)"
    )
    run.add_argument("--faults", default="all", help="--mode faults: comma-separated fault classes, or all")
    run.add_argument("--seed", type=int, default=0, help="campaign seed (episode seeds derive from it)")
    run.add_argument("--out", required=True, help="campaign folder (episodes.jsonl, campaign.json)")
    run.add_argument("--workers", type=int, default=None, help="parallel episodes (default: CPU count)")
    run.add_argument("--executor", choices=("process", "serial", "ray"), default="process")
    run.add_argument("--ray-address", default=None, help="Ray cluster address (default: a local instance)")
    run.add_argument(
        "--deterministic", action="store_true", help="charge a fixed planning time (reproducible rows)"
    )
    run.add_argument("--time-limit", type=float, default=None, help="episode time limit, s (default 30)")
    run.add_argument(
        "--perception",
        choices=("noisy_truth", "depth"),
        default="noisy_truth",
        help="observation source: true poses + noise, or the RGB-D camera's estimates",
    )
    run.add_argument(
        "--belt-yaw-deg", type=float, default=None, help="linear belt's direction about the base z axis, deg"
    )
    run.add_argument(
        "--belt-height", type=float, default=None, help="linear belt's top height, m (default 0)"
    )
    run.add_argument(
        "--belt-slope-deg", type=float, default=None, help="linear belt's rise along its direction, deg"
    )
    run.add_argument(
        "--belt-center",
        default=None,
        metavar="X,Y",
        help="linear belt's centre in the base frame, m (default: the condition's (0, r) turned by the yaw)",
    )
    run.add_argument("--no-progress", action="store_true", help="no progress bar")
    run.set_defaults(handler=bench_run)
    report = sub.add_parser("report", help="Table 1 (Markdown + CSV), summary.json and plots of a campaign")
    report.add_argument("dir", help="campaign folder")
    report.set_defaults(handler=bench_report)
