"""How well the depth camera's pose estimates follow the truth, and what they do to the grasps.

``python -m seqspa.bench.depth_perception --trials N --json F`` runs, for every object (default: the
five :data:`~seqspa.objects.OBJECT_NAMES`), condition (default 1-5) and trial, the episode
``make_episode(condition, object, trial)`` twice with the same method (default ``full``): once with
the depth source (``EpisodeSettings(perception="depth")``) and once with the noisy-truth camera.
From the depth run's frame log (:attr:`seqspa.sim.depth_observations.DepthObservations.log`) it
tables, per object and per condition:

- the target's position error (mean, 90th percentile; mm) and yaw error (mean, p90; deg, modulo the
  shape's yaw symmetry; ``-`` for a cylinder, whose yaw is not observable) over the frames with an
  estimate;
- the share of frames captured in APPROACH and in CLOSE in which the target was lost;
- the success rate with depth and with the noisy truth, side by side;

and the obstacles' errors per kind. Plans are charged a fixed time (``--measured``: the measured
wall time) so that a row is reproducible. Prints markdown tables; ``--json`` writes the cells and
every episode's row.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import sys
from collections.abc import Iterable, Sequence
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

import numpy as np

from seqspa.framework import EpisodeSettings
from seqspa.objects import OBJECT_NAMES

__all__ = ["depth_episode_row", "main", "run_depth_episode", "summarize", "tables"]

_STAGES = ("approach", "close")


def run_depth_episode(spec, method: str, settings: EpisodeSettings):
    """One episode with the depth source (as :func:`seqspa.framework.run_episode` builds it): the
    EpisodeResult, the source's frame log (FrameRecord list), each body's yaw symmetry, and counts:
    observations of boxes out of view moved on (coasted), frames, and the measured wall time per frame
    of rendering and of estimation, ms."""
    from seqspa.framework.context import robot_model
    from seqspa.framework.episode import run_loop
    from seqspa.sim.arm import PybulletArm
    from seqspa.sim.depth_observations import DepthObservations
    from seqspa.sim.world import World

    with World(spec, robot=robot_model(), visual_shapes=False) as world:
        source = DepthObservations(world, settings.depth_camera, spec.seed)
        world.attach_camera(source)
        result = run_loop(spec, method, PybulletArm(world), source, world, spec.seed, settings)
        symmetry = dict(source.symmetry)
        timing = {
            "frames": source.frames,
            "render_ms_per_frame": 1e3 * source.render_s / max(1, source.frames),
            "estimate_ms_per_frame": 1e3 * source.estimate_s / max(1, source.frames),
        }
        return result, source.log, symmetry, {"coasted": source.coasted, **timing}


def _yaw(pose: np.ndarray) -> float:
    return math.atan2(float(pose[1, 0]), float(pose[0, 0]))


def _errors(log: Iterable[Any], symmetry: dict[str, int]) -> dict[str, dict[str, list[float]]]:
    """Per body: position errors (mm) and yaw errors (deg) of its estimated frames."""
    from seqspa.perception import yaw_error

    out: dict[str, dict[str, list[float]]] = {}
    for record in log:
        if record.estimate is None:
            continue
        cell = out.setdefault(record.name, {"position_mm": [], "yaw_deg": []})
        cell["position_mm"].append(
            1e3 * float(np.linalg.norm(record.estimate[:3, 3] - record.true_pose[:3, 3]))
        )
        error = yaw_error(_yaw(record.estimate), _yaw(record.true_pose), symmetry[record.name])
        if error is not None:
            cell["yaw_deg"].append(math.degrees(error))
    return out


def depth_episode_row(
    object_name: str, condition: int, trial: int, method: str, settings: EpisodeSettings
) -> dict[str, Any]:
    """One (object, condition, trial): the depth run's errors, losses and outcome beside the
    noisy-truth run's outcome."""
    from seqspa.framework import run_episode
    from seqspa.sim.conditions import make_episode

    spec = make_episode(condition, object_name, trial)
    depth = dataclasses.replace(settings, perception="depth")
    result, log, symmetry, counts = run_depth_episode(spec, method, depth)
    truth = run_episode(spec, method, settings=dataclasses.replace(settings, perception="noisy_truth"))
    target = [r for r in log if r.name == "target"]
    frames = {stage: [r for r in target if r.stage == stage] for stage in _STAGES}
    errors = _errors(log, symmetry)
    kinds = {r.name: r.kind for r in log}
    return {
        "object": object_name,
        "condition": condition,
        "trial": trial,
        "method": method,
        "target_symmetry": symmetry.get("target"),
        "frames": len(target),
        "lost_frames": sum(r.estimate is None for r in target),
        **{f"{stage}_frames": len(frames[stage]) for stage in _STAGES},
        **{f"{stage}_lost": sum(r.estimate is None for r in frames[stage]) for stage in _STAGES},
        "target_points_median": {  # the target's valid pixels per frame, by stage (occlusion)
            stage: float(np.median([r.n_points for r in target if r.stage == stage]))
            for stage in sorted({r.stage for r in target})
        },
        "target_errors": errors.get("target", {"position_mm": [], "yaw_deg": []}),
        "obstacles": {
            name: {
                "kind": kind,
                "frames": sum(r.name == name for r in log),
                **errors.get(name, {"position_mm": [], "yaw_deg": []}),
            }
            for name, kind in kinds.items()
            if name != "target"
        },
        "coasted": counts["coasted"],
        "render_ms_per_frame": counts["render_ms_per_frame"],
        "estimate_ms_per_frame": counts["estimate_ms_per_frame"],
        "depth_success": bool(result.success),
        "depth_failure": result.failure,
        "truth_success": bool(truth.success),
        "truth_failure": truth.failure,
    }


def _stats(values: Sequence[float]) -> tuple[float, float]:
    """(mean, 90th percentile), nan when empty."""
    if not values:
        return math.nan, math.nan
    return float(np.mean(values)), float(np.percentile(values, 90))


def _cell(rows: Sequence[dict[str, Any]]) -> dict[str, Any]:
    """Pooled statistics of some episode rows."""
    position = [v for r in rows for v in r["target_errors"]["position_mm"]]
    yaw = [v for r in rows for v in r["target_errors"]["yaw_deg"]]
    cell: dict[str, Any] = {"episodes": len(rows), "frames": sum(r["frames"] for r in rows)}
    cell["position_mean_mm"], cell["position_p90_mm"] = _stats(position)
    cell["yaw_mean_deg"], cell["yaw_p90_deg"] = _stats(yaw)
    cell["lost_fraction"] = sum(r["lost_frames"] for r in rows) / max(1, cell["frames"])
    for stage in _STAGES:
        n = sum(r[f"{stage}_frames"] for r in rows)
        cell[f"{stage}_frames"] = n
        cell[f"{stage}_lost_fraction"] = sum(r[f"{stage}_lost"] for r in rows) / n if n else math.nan
    for name in ("render_ms_per_frame", "estimate_ms_per_frame"):
        values = [r[name] for r in rows if name in r]
        cell[name] = float(np.mean(values)) if values else math.nan
    cell["depth_success"] = sum(r["depth_success"] for r in rows) / max(1, len(rows))
    cell["truth_success"] = sum(r["truth_success"] for r in rows) / max(1, len(rows))
    return cell


def summarize(rows: Sequence[dict[str, Any]]) -> dict[str, Any]:
    """The cells: per object, per condition, per (object, condition), all, and the obstacles per kind."""
    objects = sorted({r["object"] for r in rows}, key=lambda n: (n not in OBJECT_NAMES, n))
    conditions = sorted({r["condition"] for r in rows})
    kinds: dict[str, dict[str, Any]] = {}
    for kind in sorted({o["kind"] for r in rows for o in r["obstacles"].values()}):
        cells = [o for r in rows for o in r["obstacles"].values() if o["kind"] == kind]
        frames = sum(o["frames"] for o in cells)
        position = _stats([v for o in cells for v in o["position_mm"]])
        yaw = _stats([v for o in cells for v in o["yaw_deg"]])
        kinds[kind] = {
            "boxes": len(cells),
            "never_found": sum(not o["position_mm"] for o in cells),
            "frames": frames,
            "lost_fraction": 1.0 - sum(len(o["position_mm"]) for o in cells) / max(1, frames),
            "position_mean_mm": position[0],
            "position_p90_mm": position[1],
            "yaw_mean_deg": yaw[0],
            "yaw_p90_deg": yaw[1],
        }
    return {
        "all": _cell(rows),
        "objects": {o: _cell([r for r in rows if r["object"] == o]) for o in objects},
        "conditions": {str(c): _cell([r for r in rows if r["condition"] == c]) for c in conditions},
        "cells": {
            f"{o}/{c}": _cell([r for r in rows if r["object"] == o and r["condition"] == c])
            for o in objects
            for c in conditions
        },
        "obstacles": kinds,
    }


def _fmt(value: float, digits: int = 1) -> str:
    return "-" if value is None or not math.isfinite(value) else f"{value:.{digits}f}"


def _pct(value: float) -> str:
    return "-" if not math.isfinite(value) else f"{100.0 * value:.0f} %"


def tables(summary: dict[str, Any]) -> str:
    """The markdown tables of :func:`summarize`'s cells."""
    head = (
        "| {} | episodes | frames | pos mean mm | pos p90 mm | yaw mean deg | yaw p90 deg | lost (all) "
        "| lost APPROACH | lost CLOSE | success depth | success noisy truth |\n"
        "|---|---|---|---|---|---|---|---|---|---|---|---|\n"
    )

    def line(label: str, c: dict[str, Any]) -> str:
        return (
            f"| {label} | {c['episodes']} | {c['frames']} | {_fmt(c['position_mean_mm'])} "
            f"| {_fmt(c['position_p90_mm'])} | {_fmt(c['yaw_mean_deg'], 2)} | {_fmt(c['yaw_p90_deg'], 2)} "
            f"| {_pct(c['lost_fraction'])} | {_pct(c['approach_lost_fraction'])} "
            f"| {_pct(c['close_lost_fraction'])} | {_pct(c['depth_success'])} "
            f"| {_pct(c['truth_success'])} |\n"
        )

    text = "Target, per object\n\n" + head.format("object")
    text += "".join(line(name, c) for name, c in summary["objects"].items())
    text += line("**all**", summary["all"])
    render = _fmt(summary["all"].get("render_ms_per_frame", math.nan))
    estimate = _fmt(summary["all"].get("estimate_ms_per_frame", math.nan))
    text += (
        f"\nWall time per frame (mean over episodes): rendering {render} ms, pose estimation {estimate} ms\n"
    )
    text += "\nTarget, per condition\n\n" + head.format("condition")
    text += "".join(line(name, c) for name, c in summary["conditions"].items())
    text += "\nObstacle boxes, per kind\n\n"
    text += "| kind | boxes | never found | frames | lost | pos mean mm | pos p90 mm | yaw mean deg "
    text += "| yaw p90 deg |\n|---|---|---|---|---|---|---|---|---|\n"
    for kind, c in summary["obstacles"].items():
        text += (
            f"| {kind} | {c['boxes']} | {c['never_found']} | {c['frames']} | {_pct(c['lost_fraction'])} "
            f"| {_fmt(c['position_mean_mm'])} "
            f"| {_fmt(c['position_p90_mm'])} | {_fmt(c['yaw_mean_deg'], 2)} | {_fmt(c['yaw_p90_deg'], 2)} |\n"
        )
    return text


def _row(job: tuple[str, int, int, str, EpisodeSettings]) -> dict[str, Any]:
    return depth_episode_row(*job)


def main(argv: Sequence[str] | None = None) -> int:
    """The command line (see the module docstring)."""
    parser = argparse.ArgumentParser(prog="python -m seqspa.bench.depth_perception", description=__doc__)
    parser.add_argument("--trials", type=int, default=2, help="trials (episode seeds 0..N-1) per cell")
    parser.add_argument("--objects", default=",".join(OBJECT_NAMES), help="comma-separated object names")
    parser.add_argument("--conditions", default="1,2,3,4,5", help="comma-separated conditions")
    parser.add_argument("--method", default="full", help="the method of both runs")
    parser.add_argument("--measured", action="store_true", help="charge measured planning times")
    parser.add_argument("--time-limit", type=float, default=None, help="episode time limit, s")
    parser.add_argument("--jobs", type=int, default=1, help="worker processes")
    parser.add_argument("--json", type=Path, default=None, help="write the cells and rows here")
    args = parser.parse_args(argv)
    settings = EpisodeSettings(
        charge_planning_time="measured" if args.measured else "fixed", time_limit_s=args.time_limit
    )
    objects = [o for o in args.objects.split(",") if o]
    conditions = [int(c) for c in args.conditions.split(",") if c]
    jobs = [(o, c, k, args.method, settings) for o in objects for c in conditions for k in range(args.trials)]
    if args.jobs > 1:
        with ProcessPoolExecutor(args.jobs) as pool:
            rows = list(pool.map(_row, jobs))
    else:
        rows = []
        for job in jobs:
            rows.append(_row(job))
            print(f"{job[0]} condition {job[1]} trial {job[2]}: done", file=sys.stderr, flush=True)
    summary = summarize(rows)
    print(tables(summary))
    if args.json is not None:
        payload = {"settings": dataclasses.asdict(settings), "summary": summary, "rows": rows}
        args.json.write_text(json.dumps(payload, indent=1, default=str))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
