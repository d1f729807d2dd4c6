"""Motion-generation benchmark on seeded scenes: success, exact verification, solve times.

``python -m seqspa.bench.planner --scenes 200 --seed 0 [--json FILE]``

Each scene (:mod:`seqspa.bench.scenes`: belt, moving target, 10 pregrasps, 0-3 obstacles) is planned
with the default settings (one thread). The chosen trajectory is checked by the independent
:class:`TrajectoryVerifier` (exact coal meshes at 1 ms, limits, end state). A scene counts as solvable
when the default planner or a generous offline search (the same optimizer with a 50 ms budget,
2,000 iterations per run, the collision and feasibility restarts, and a finer meeting-time grid) or,
on the scenes it runs on, the OMPL+toppra baseline finds a verified trajectory; success_rate is over
the solvable scenes. The baseline, measured in the same run, is the same optimization problem solved
by the numpy reference cost with scipy's L-BFGS-B from the same initial B-spline, on a subset of scenes.
The sampling-based baseline (``baselines.OmplToppraPlanner``: OMPL RRT-Connect, shortcuts, toppra)
answers the same planner call on the first ``--ompl-scenes`` scenes; its chosen trajectory is checked
by the same verifier. Its success rate is over the scenes of that subset that seqspa's criterion or the
baseline itself solved; the speed ratio compares the all-pregrasp call on the same scenes.
Times are wall-clock on this machine: a table, never a test gate.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

from seqspa.bench.scenes import Scene, make_scene
from seqspa.planning.planner import Candidate, Planner, PlanResult
from seqspa.planning.reference import ReferenceCost
from seqspa.planning.settings import PlannerSettings
from seqspa.planning.verify import TrajectoryVerifier
from seqspa.robot import Robot

GENEROUS: dict[str, Any] = {
    "time_budget_s": 0.05,
    "max_iterations": 2000,
    "intersection_step_s": 0.025,
    "collision_restart": True,
    "feasibility_restart_factor": 30.0,
}


def plan_scene(planner: Planner, scene: Scene) -> PlanResult:
    return planner.plan(
        scene.q_start,
        scene.t_now,
        scene.target_motion,
        scene.target_rotation,
        scene.pregrasps,
        scene.obstacles,
    )


def verified(verifier: TrajectoryVerifier, scene: Scene, candidate: Candidate) -> bool:
    if candidate.trajectory is None:
        return False
    report = verifier.verify(
        candidate.trajectory, scene.obstacles, candidate.pregrasp_pose, candidate.pregrasp_velocity
    )
    return report.ok


def reference_solve(
    robot: Robot, settings: PlannerSettings, scene: Scene, initial: Candidate
) -> tuple[float, int]:
    """Solve one candidate's problem with the numpy reference cost and scipy L-BFGS-B from the same
    initial B-spline; (wall time s, iterations)."""
    from scipy.optimize import minimize

    if initial.trajectory is None:
        raise ValueError("reference_solve needs a candidate with a trajectory")
    Q = initial.trajectory.control_points
    dt = initial.trajectory.dt
    cost = ReferenceCost(
        robot,
        settings,
        scene.obstacles,
        (scene.q_start, np.zeros(6), np.zeros(6)),
        initial.q_goal,
        initial.qd_goal,
        dt,
        Q.shape[0] - 3,
        scene.t_now,
    )
    end_acceleration = (Q[-1] - 2 * Q[-2] + Q[-3]) / dt**2
    x0 = np.concatenate([Q[3:-3].ravel(), end_acceleration])
    start = time.perf_counter()
    result = minimize(
        lambda x: cost(x)[:2],
        x0,
        jac=True,
        method="L-BFGS-B",
        options={
            "maxiter": settings.max_iterations,
            "gtol": settings.gradient_tolerance,
            "maxcor": settings.lbfgs_memory,
        },
    )
    return time.perf_counter() - start, int(result.nit)


def run(scenes: int, seed: int, reference_scenes: int, ompl_scenes: int = 0) -> dict:
    robot = Robot()
    settings = PlannerSettings()
    planner = Planner(robot, settings)
    threaded = Planner(robot, dataclasses.replace(settings, threads=2))
    exhaustive = Planner(robot, dataclasses.replace(settings, plan_all=True))
    generous = Planner(robot, dataclasses.replace(settings, **GENEROUS))
    initial_only = Planner(robot, dataclasses.replace(settings, max_iterations=0))
    verifier = TrajectoryVerifier(robot)
    ompl = None
    if ompl_scenes > 0:
        from seqspa.registry import OmplToppraPlanner

        ompl = OmplToppraPlanner(robot, intersection_settings=settings)
    ompl_ms, ompl_pair_ms, ompl_solve_ms = [], [], []
    ompl_counts = {"scenes": 0, "solvable": 0, "success": 0, "only": 0, "false_feasible": 0, "seqspa": 0}
    ompl_statuses: dict[str, int] = {}
    solve_ms, multi_ms, multi2_ms, multi_all_ms, iterations, stage_ms = [], [], [], [], [], []
    reference_ms: list[float] = []
    reference_pair_ms: list[float] = []
    single_ok = 0
    single_verified: dict[int, list[bool]] = {}  # by number of extra obstacles
    counts = {
        "solvable": 0,
        "success": 0,
        "false_feasible": 0,
        "start_in_collision": 0,
        "false_feasible_single": 0,
    }
    statuses: dict[str, int] = {}
    for index in range(seed, seed + scenes):
        scene = make_scene(index)
        plan_scene(planner, scene)  # warm the caches once; the timed call follows
        result = plan_scene(planner, scene)
        multi_ms.append(result.wall_time_s * 1e3)
        multi2_ms.append(plan_scene(threaded, scene).wall_time_s * 1e3)
        multi_all_ms.append(plan_scene(exhaustive, scene).wall_time_s * 1e3)
        for c in result.candidates:
            statuses[c.status] = statuses.get(c.status, 0) + 1
        # one trajectory: one planner call per pregrasp (intersection, optimization, validation)
        for k in range(len(scene.pregrasps)):
            single = plan_scene(planner, dataclasses.replace(scene, pregrasps=scene.pregrasps[k : k + 1]))
            c = single.candidates[0]
            if c.status not in ("start_in_collision", "no_intersection"):
                solve_ms.append(single.wall_time_s * 1e3)
                single_ok += int(c.status == "ok")
                ok = c.status == "ok" and verified(verifier, scene, c)
                single_verified.setdefault(len(scene.kinds), []).append(ok)
                counts["false_feasible_single"] += int(c.status == "ok" and not ok)
                iterations.append(c.iterations)
                stage_ms.append(
                    (c.intersection_time_s * 1e3, c.optimization_time_s * 1e3, c.validation_time_s * 1e3)
                )
        if result.candidates[0].status == "start_in_collision":
            counts["start_in_collision"] += 1
            continue
        ok = result.best is not None and verified(verifier, scene, result.candidates[result.best])
        if result.best is not None and not ok:
            counts["false_feasible"] += 1
        if not ok:
            fallback = plan_scene(generous, scene)
            solvable = fallback.best is not None and verified(
                verifier, scene, fallback.candidates[fallback.best]
            )
        else:
            solvable = True
        counts["solvable"] += int(solvable)
        counts["success"] += int(ok)
        if ompl is not None and index < seed + ompl_scenes:
            baseline = plan_scene(ompl, scene)
            ompl_ms.append(baseline.wall_time_s * 1e3)
            ompl_pair_ms.append(result.wall_time_s * 1e3)
            for c in baseline.candidates:
                ompl_statuses[c.status] = ompl_statuses.get(c.status, 0) + 1
                if c.status not in ("start_in_collision", "no_intersection", "not_planned"):
                    ompl_solve_ms.append(c.solve_time_s * 1e3)
            ompl_ok = baseline.best is not None and verified(
                verifier, scene, baseline.candidates[baseline.best]
            )
            ompl_counts["scenes"] += 1
            ompl_counts["false_feasible"] += int(baseline.best is not None and not ompl_ok)
            ompl_counts["solvable"] += int(solvable or ompl_ok)
            ompl_counts["only"] += int(ompl_ok and not solvable)
            ompl_counts["success"] += int(ompl_ok)
            ompl_counts["seqspa"] += int(ok)
            # a scene the baseline solved (verified) has a solution: seqspa's denominator counts it too
            counts["solvable"] += int(ompl_ok and not solvable)
        if len(reference_ms) < reference_scenes:
            first = next(
                (c for c in plan_scene(initial_only, scene).candidates if c.trajectory is not None), None
            )
            optimized = (
                next((c for c in result.candidates if c.pregrasp_index == first.pregrasp_index), None)
                if first
                else None
            )
            if first is not None and optimized is not None and optimized.iterations > 0:
                seconds, _ = reference_solve(robot, settings, scene, first)
                reference_ms.append(seconds * 1e3)
                reference_pair_ms.append(optimized.optimization_time_s * 1e3)
    stages = np.array(stage_ms) if stage_ms else np.zeros((1, 3))
    return {
        "scenes": scenes,
        "seed": seed,
        "start_in_collision_scenes": counts["start_in_collision"],
        "solvable_scenes": counts["solvable"],
        "successful_scenes": counts["success"],
        "success_rate": counts["success"] / max(1, counts["solvable"]),
        "false_feasible": counts["false_feasible"],
        "candidate_statuses": statuses,
        "single_calls": len(solve_ms),
        "single_ok_fraction": single_ok / max(1, len(solve_ms)),
        # one-pregrasp calls with a meeting time: a trajectory the exact verifier accepts
        "one_pregrasp_success": float(np.mean([v for vs in single_verified.values() for v in vs])),
        "one_pregrasp_success_by_obstacles": {
            str(k): float(np.mean(v)) for k, v in sorted(single_verified.items())
        },
        "one_pregrasp_false_feasible": counts["false_feasible_single"],
        "solve_ms_median": float(np.median(solve_ms)),
        "solve_ms_p90": float(np.percentile(solve_ms, 90)),
        "intersection_ms_median": float(np.median(stages[:, 0])),
        "optimization_ms_median": float(np.median(stages[:, 1])),
        "optimization_ms_p90": float(np.percentile(stages[:, 1], 90)),
        "validation_ms_median": float(np.median(stages[:, 2])),
        "multi_ms_median": float(np.median(multi_ms)),
        "multi_ms_p90": float(np.percentile(multi_ms, 90)),
        "multi_threads2_ms_median": float(np.median(multi2_ms)),
        "multi_plan_all_ms_median": float(np.median(multi_all_ms)),
        "multi_plan_all_ms_p90": float(np.percentile(multi_all_ms, 90)),
        "iterations_median": float(np.median(iterations)),
        "reference_problems": len(reference_ms),
        "reference_ms_median": float(np.median(reference_ms)) if reference_ms else float("nan"),
        "reference_ms_p90": float(np.percentile(reference_ms, 90)) if reference_ms else float("nan"),
        "optimizer_ms_median_same_problems": float(np.median(reference_pair_ms))
        if reference_pair_ms
        else float("nan"),
        "optimizer_ms_p90_same_problems": float(np.percentile(reference_pair_ms, 90))
        if reference_pair_ms
        else float("nan"),
        **_ompl_summary(ompl_counts, ompl_statuses, ompl_ms, ompl_pair_ms, ompl_solve_ms),
    }


def _ompl_summary(
    counts: dict[str, int],
    statuses: dict[str, int],
    ms: list[float],
    pair_ms: list[float],
    solve_ms: list[float],
) -> dict:
    def stat(values: list[float], q: float) -> float:
        return float(np.percentile(values, q)) if values else float("nan")

    return {
        "ompl_toppra_scenes": counts["scenes"],
        "ompl_toppra_solvable_scenes": counts["solvable"],
        "ompl_toppra_successful_scenes": counts["success"],
        "ompl_toppra_only_scenes": counts["only"],
        "ompl_toppra_false_feasible": counts["false_feasible"],
        "ompl_toppra_success_rate": counts["success"] / counts["solvable"]
        if counts["solvable"]
        else float("nan"),
        "ompl_toppra_candidate_statuses": statuses,
        # seqspa on the same subset and the same denominator (scenes either method solved)
        "seqspa_successful_scenes_same_scenes": counts["seqspa"],
        "seqspa_success_rate_same_scenes": counts["seqspa"] / counts["solvable"]
        if counts["solvable"]
        else float("nan"),
        "ompl_toppra_ms_median": stat(ms, 50),
        "ompl_toppra_ms_p90": stat(ms, 90),
        "ompl_toppra_solve_ms_median": stat(solve_ms, 50),
        "ompl_toppra_solve_ms_p90": stat(solve_ms, 90),
        "seqspa_multi_ms_median_same_scenes": stat(pair_ms, 50),
        "seqspa_multi_ms_p90_same_scenes": stat(pair_ms, 90),
    }


def _row(label: str, median: float, p90: float | None = None, note: str = "") -> str:
    p90_text = f"{p90:>9.3f}" if p90 is not None else " " * 9
    return f"{label:<48} {median:>9.3f} {p90_text}{note}"


def _ompl_rows(r: dict) -> list[str]:
    if not r.get("ompl_toppra_scenes"):
        return []
    ratio = r["ompl_toppra_ms_median"] / r["seqspa_multi_ms_median_same_scenes"]
    return [
        f"OMPL RRT-Connect + toppra, first {r['ompl_toppra_scenes']} scenes (same call, same verifier): "
        f"planned and verified {r['ompl_toppra_successful_scenes']} of {r['ompl_toppra_solvable_scenes']} "
        f"solvable -> success rate {r['ompl_toppra_success_rate']:.3f} (seqspa-unsolved scenes it solved "
        f"{r['ompl_toppra_only_scenes']}; false feasible {r['ompl_toppra_false_feasible']})",
        f"  seqspa on the same scenes and denominator: {r['seqspa_successful_scenes_same_scenes']} of "
        f"{r['ompl_toppra_solvable_scenes']} -> {r['seqspa_success_rate_same_scenes']:.3f}",
        f"OMPL+toppra candidate statuses: {r['ompl_toppra_candidate_statuses']}",
        _row("  OMPL+toppra one trajectory", r["ompl_toppra_solve_ms_median"], r["ompl_toppra_solve_ms_p90"]),
        _row(
            "  seqspa all 10 pregrasps, 1 thread (same scenes)",
            r["seqspa_multi_ms_median_same_scenes"],
            r["seqspa_multi_ms_p90_same_scenes"],
        ),
        _row(
            "  OMPL+toppra all 10 pregrasps",
            r["ompl_toppra_ms_median"],
            r["ompl_toppra_ms_p90"],
            f"   optimizer : OMPL+toppra = 1 : {ratio:.0f}",
        ),
    ]


def format_table(r: dict) -> str:
    ratio = r["reference_ms_median"] / r["optimizer_ms_median_same_problems"]
    return "\n".join(
        [
            f"scenes {r['scenes']} (seed {r['seed']}): solvable {r['solvable_scenes']}, planned and verified "
            f"{r['successful_scenes']} -> success rate {r['success_rate']:.3f}; false feasible "
            f"{r['false_feasible']}; start in collision {r['start_in_collision_scenes']}",
            f"candidate statuses: {r['candidate_statuses']}",
            f"{'timing (ms)':<48} {'median':>9} {'p90':>9}",
            _row(
                "one trajectory (intersection+optimize+validate)",
                r["solve_ms_median"],
                r["solve_ms_p90"],
                f"   {r['single_calls']} one-pregrasp calls, {100 * r['single_ok_fraction']:.0f}% feasible",
            ),
            f"one-pregrasp verified success {100 * r['one_pregrasp_success']:.1f} %, by extra obstacles "
            + ", ".join(f"{k}: {100 * v:.1f} %" for k, v in r["one_pregrasp_success_by_obstacles"].items())
            + f" (false feasible {r['one_pregrasp_false_feasible']})",
            _row("  intersection search", r["intersection_ms_median"]),
            _row("  L-BFGS", r["optimization_ms_median"], r["optimization_ms_p90"]),
            _row("  validation", r["validation_ms_median"]),
            _row("10 pregrasps -> fastest feasible, 1 thread", r["multi_ms_median"], r["multi_ms_p90"]),
            _row("10 pregrasps -> fastest feasible, 2 threads", r["multi_threads2_ms_median"]),
            _row(
                "10 pregrasps, every one optimized (plan_all)",
                r["multi_plan_all_ms_median"],
                r["multi_plan_all_ms_p90"],
            ),
            f"L-BFGS iterations median {r['iterations_median']:.0f}",
            f"optimization of the same {r['reference_problems']} problems from the same initial spline:",
            _row(
                "  seqspa C++ L-BFGS",
                r["optimizer_ms_median_same_problems"],
                r["optimizer_ms_p90_same_problems"],
            ),
            _row(
                "  numpy reference + scipy L-BFGS-B",
                r["reference_ms_median"],
                r["reference_ms_p90"],
                f"   reference / seqspa {ratio:.0f}x",
            ),
            *_ompl_rows(r),
        ]
    )


def corpus_settings() -> dict[str, PlannerSettings]:
    """The planner settings compared on the corpus: the loop's own (``full`` with the measured-mode
    budget, one setting for every method), and the shipped slow configuration of issue 15 (20
    iterations, both restarts)."""
    from seqspa.framework import EpisodeSettings
    from seqspa.framework.methods import planner_settings

    budget = EpisodeSettings().planner_time_budget_s
    return {
        "corpus": planner_settings(budget),
        "corpus_slow": dataclasses.replace(
            planner_settings(budget),
            max_iterations=20,
            collision_restart=True,
            feasibility_restart_factor=30.0,
            rescue_max_iterations=0,  # as it was shipped: the effort everywhere, no rescue
        ),
    }


def run_corpus(path: Path, ompl_every: int = 1, limit: int | None = None) -> dict:
    """Replay every request of a corpus with each of :func:`corpus_settings` and (every
    ``ompl_every``-th request, 0 = none) with OMPL RRT-Connect + toppra, interleaved in one run."""
    from seqspa.bench.corpus_replay import replay_request, summarize, toppra_duration
    from seqspa.framework.requests import load_requests
    from seqspa.grasping import PregraspFilter, load_object, load_pregrasps

    requests, info = load_requests(path)
    if limit is not None:
        requests = requests[:limit]
    robot = Robot()
    verifier = TrajectoryVerifier(robot)
    configs = corpus_settings()
    planners = {name: Planner(robot, settings) for name, settings in configs.items()}
    main_settings = configs["corpus"]
    # the limits the planner's validation holds its trajectories to
    v_limit = np.minimum(robot.limits.velocity, main_settings.limit_tolerance * main_settings.max_velocity)
    a_limit = np.minimum(
        robot.limits.acceleration, main_settings.limit_tolerance * main_settings.max_acceleration
    )
    filters = {}
    ompl = None
    if ompl_every > 0:
        from seqspa.registry import OmplToppraPlanner, OmplToppraSettings

        ompl = OmplToppraPlanner(
            robot, OmplToppraSettings(stop_at_first_feasible=True), intersection_settings=main_settings
        )
    outcomes: dict[str, list] = {name: [] for name in planners}
    outcomes["corpus_ompl"], paired = [], []
    for i, request in enumerate(requests):
        if request.object_name not in filters:
            name = request.object_name
            filters[name] = PregraspFilter(load_pregrasps(name), obj=load_object(name))
        for name, planner in planners.items():
            outcomes[name].append(
                replay_request(
                    request,
                    planner,
                    robot,
                    verifier,
                    filters[request.object_name],
                    duration_reference=(lambda tr: toppra_duration(tr, v_limit, a_limit))
                    if name == "corpus"
                    else None,
                )
            )
        if ompl is not None and i % ompl_every == 0:
            outcomes["corpus_ompl"].append(
                replay_request(request, ompl, robot, verifier, collision_planner=planners["corpus"])
            )
            paired.append(outcomes["corpus"][-1])
    result: dict[str, Any] = {"corpus_file": str(path), "corpus_info": info}
    for name, values in outcomes.items():
        result.update(summarize(values, name))
    result.update(
        {
            "corpus_request_success_by_condition": _by_condition(requests, outcomes["corpus"]),
            "corpus_slow_request_success_by_condition": _by_condition(requests, outcomes["corpus_slow"]),
            "false_feasible_corpus": result["corpus_false_feasible"] + result["corpus_slow_false_feasible"],
            "duration_ratio_to_toppra_median": result["corpus_duration_ratio_to_toppra_median"],
            "corpus_loop_request_ms_median": result["corpus_loop_request_ms_median"],
        }
    )
    if paired:
        seqspa_same = summarize(paired, "seqspa_same")
        result["corpus_seqspa_same_requests_success"] = seqspa_same["seqspa_same_request_success"]
        result["corpus_seqspa_same_requests_call_ms_median"] = seqspa_same["seqspa_same_call_ms_median"]
        result["corpus_ompl_call_ratio"] = (
            result["corpus_ompl_call_ms_median"] / seqspa_same["seqspa_same_call_ms_median"]
        )
    return result


def _by_condition(requests: list, outcomes: list) -> dict[str, float]:
    by: dict[int, list[bool]] = {}
    for request, outcome in zip(requests, outcomes, strict=True):
        by.setdefault(request.condition, []).append(outcome.success)
    return {str(c): sum(v) / len(v) for c, v in sorted(by.items())}


def format_corpus_table(r: dict) -> str:
    def row(label: str, prefix: str) -> str:
        if not r.get(f"{prefix}_requests"):
            return f"{label:<34} (not run)"
        return (
            f"{label:<34} {r[f'{prefix}_requests']:>6} {100 * r[f'{prefix}_request_success']:>8.1f} % "
            f"{r[f'{prefix}_call_ms_median']:>9.2f} {r[f'{prefix}_call_ms_p90']:>9.2f} "
            f"{r[f'{prefix}_loop_request_ms_median']:>9.2f} {r[f'{prefix}_false_feasible']:>6}"
        )

    info = r["corpus_info"]
    lines = [
        f"request corpus {r['corpus_file']}: {info.get('method')} episodes, seed {info.get('seed')}, "
        f"conditions {info.get('conditions')}, {info.get('trials')} trial(s) per object",
        f"{'planner (same requests)':<34} {'reqs':>6} {'success':>10} {'call med':>9} {'call p90':>9} "
        f"{'loop med':>9} {'false':>6}   (ms; loop = filter + plan + grasp-stage check)",
        row("seqspa (the loop's setting)", "corpus"),
        row("seqspa 20 iterations + restarts", "corpus_slow"),
        row("OMPL RRT-Connect + toppra", "corpus_ompl"),
    ]
    if "corpus_ompl_call_ratio" in r:
        lines.append(
            f"  on OMPL's {r['corpus_ompl_requests']} requests: seqspa "
            f"{100 * r['corpus_seqspa_same_requests_success']:.1f} % in "
            f"{r['corpus_seqspa_same_requests_call_ms_median']:.2f} ms median; OMPL + toppra / seqspa call "
            f"time = {r['corpus_ompl_call_ratio']:.0f}x (both lazy: stop at the first feasible)"
        )
    lines += [
        f"seqspa per condition: {r['corpus_request_success_by_condition']}",
        f"slow per condition:   {r['corpus_slow_request_success_by_condition']}",
        f"seqspa candidate statuses: {r['corpus_candidate_statuses']}",
        f"slow candidate statuses:   {r['corpus_slow_candidate_statuses']}",
        f"seqspa filter {r['corpus_filter_ms_median']:.2f} ms, grasp-stage check median "
        f"{r['corpus_select_ms_median']:.2f} / p90 {r['corpus_select_ms_p90']:.2f} ms; chosen duration "
        f"median {r['corpus_duration_s_median']:.2f} s = {r['duration_ratio_to_toppra_median']:.2f} x "
        f"TOPP-RA of the same path; filter re-ranked differently on {r['corpus_filter_mismatches']} requests",
    ]
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--corpus",
        default=None,
        help="replay a request corpus (a file of python -m seqspa.bench.corpus, or 'default') as the "
        "main table; the synthetic scenes follow as the second",
    )
    parser.add_argument(
        "--ompl-every", type=int, default=1, help="corpus: OMPL + toppra on every n-th request (0: none)"
    )
    parser.add_argument("--corpus-limit", type=int, default=None, help="corpus: only the first n requests")
    parser.add_argument("--scenes", type=int, default=200)
    parser.add_argument("--seed", type=int, default=0, help="first scene number")
    parser.add_argument(
        "--reference-scenes", type=int, default=3, help="scenes also solved by the numpy reference"
    )
    parser.add_argument(
        "--ompl-scenes",
        type=int,
        default=None,
        help="first scenes also planned by the OMPL RRT-Connect + toppra baseline (default all; 0 = none; "
        "~0.5 s each)",
    )
    parser.add_argument("--json", type=Path, default=None, help="also write the results as JSON")
    args = parser.parse_args(argv)
    if args.scenes < 0:
        parser.error("--scenes must be >= 0 (0: the corpus only)")
    if args.ompl_scenes is None:
        args.ompl_scenes = args.scenes
    if args.ompl_scenes < 0:
        parser.error("--ompl-scenes must be >= 0")
    corpus = {}
    if args.corpus is not None:
        from seqspa.bench.corpus import default_corpus

        path = default_corpus() if args.corpus == "default" else Path(args.corpus)
        corpus = run_corpus(path, args.ompl_every, args.corpus_limit)
        print(format_corpus_table(corpus))
        print()
    result = run(args.scenes, args.seed, args.reference_scenes, args.ompl_scenes) if args.scenes else {}
    if result:
        print(format_table(result))
    merged = {**corpus, **result}
    # seqspa's false feasible trajectories over everything this run verified
    merged["false_feasible"] = (
        corpus.get("false_feasible_corpus", 0)
        + result.get("false_feasible", 0)
        + result.get("one_pregrasp_false_feasible", 0)
    )
    result = merged
    if args.json:
        args.json.write_text(json.dumps(result, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
