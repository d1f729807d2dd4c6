"""Is an episode physically solvable? A reachability argument, no planner.

An episode is *reachable* when, at some time t while it runs, the target on its nominal (slip-free)
path has a pregrasp of the object's database that

- survives the loop's own pregrasp filter (:class:`~seqspa.grasping.PregraspFilter`: the object's
  hull, the belt or table surface, the static boxes grown by its margin) and has an IK solution
  (analytic UR5 IK within the joint limits, away from the wrist singularity);
- keeps an IK solution for its grasp pose ``approach + close`` seconds later (the Cartesian stages
  follow the target from the pregrasp); and
- can be reached in time: t >= ``SEEN_AFTER_S`` + max_j |q_j - q_home,j| / v_max,j, every joint at its
  speed limit from HOME (a lower bound on any trajectory's duration).

That is necessary for a success (moving obstacles, slip and the planner's limits aside), not
sufficient: a reachable episode may still be lost. The episode runs until its time limit or, on the
linear belt, until the target passes the belt's end.

``python -m seqspa.bench.solvability --conditions 8-10 --seed 23 --trials 5`` prints the share of
unreachable episodes per condition for the campaign's episode seeds (:func:`episode_seed`).
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from dataclasses import dataclass
from functools import cache

import numpy as np
from numpy.typing import NDArray

from seqspa.objects import OBJECT_NAMES
from seqspa.sim.conditions import EpisodeSpec

__all__ = ["SEEN_AFTER_S", "Reachability", "reachability", "unreachable_share"]

SEEN_AFTER_S = 0.1  # the loop has a target observation (and a prediction) this long after the start, s
STEP_S = 0.1  # the target's path is sampled every this many seconds, s
GRASP_DELAY_S = 1.0  # approach (0.5 s) + close (0.5 s): the grasp pose is tested this much later, s


@dataclass(frozen=True)
class Reachability:
    """The verdict on one episode.

    Attributes:
        reachable: whether some sampled time passes all three tests.
        first_time_s: the first such time, s (None: none).
        window_s: how long the target is in reach (sampled times that pass, times the step), s.
        end_s: when the episode ends for the target (time limit or belt end), s.
    """

    reachable: bool
    first_time_s: float | None
    window_s: float
    end_s: float


@cache
def _tools(object_name: str):
    from seqspa.grasping import PregraspFilter, load_object, load_pregrasps
    from seqspa.robot import Robot

    model = load_object(object_name)
    return PregraspFilter(load_pregrasps(object_name), obj=model), Robot(), model


def _target_pose(spec: EpisodeSpec, t: float, rest_z: float) -> NDArray[np.float64]:
    """T_WO (4, 4) of the target at t (s) on its nominal path, upright (the ring turns it)."""
    from seqspa.se3 import rot_z

    xy = spec.target_nominal_xy(t)
    yaw = spec.target_yaw_rad
    if spec.path == "circular":
        yaw += spec.profile.distance(t) / spec.belt_radius_m
    pose = np.eye(4)
    pose[:3, :3] = rot_z(yaw)
    pose[:3, 3] = [xy[0], xy[1], rest_z]
    return pose


def _end_time(spec: EpisodeSpec) -> float:
    """When the episode ends for the target: its time limit or (linear) the belt's end, s."""
    if spec.path != "linear":
        return spec.time_limit_s
    for t in np.arange(0.0, spec.time_limit_s + 1e-9, STEP_S):
        if abs(spec.target_nominal_xy(float(t))[0]) > spec.belt_end_x_m:
            return float(t)
    return spec.time_limit_s


def reachability(spec: EpisodeSpec) -> Reachability:
    """Whether the episode ``spec`` is reachable (see the module docstring)."""
    from seqspa.robot import HOME_Q, OrientedBoxes
    from seqspa.se3 import rot_z

    pregrasp_filter, robot, model = _tools(spec.object_name)
    static = spec.obstacles_of("static")
    boxes = None
    if static:
        boxes = OrientedBoxes(
            np.array([o.start for o in static]),
            np.array([rot_z(o.yaw) for o in static]),
            np.array([o.half_extents for o in static]),
            tuple(o.name for o in static),
        )
    speed = np.asarray(robot.spec.velocity_limit, dtype=np.float64)
    rest_z = -model.bottom_z
    end = _end_time(spec)
    first, passed = None, 0
    for t in np.arange(0.0, end + 1e-9, STEP_S):
        t = float(t)
        T_WO = _target_pose(spec, t, rest_z)
        ranked = pregrasp_filter.filter_and_rank(T_WO, boxes, None, HOME_Q, robot)
        later = _target_pose(spec, t + GRASP_DELAY_S, rest_z)
        for candidate in ranked.ranked:
            assert candidate.q is not None
            travel = SEEN_AFTER_S + float(np.max(np.abs(candidate.q - HOME_Q) / speed))
            if t < travel:
                continue
            T_WG = later @ np.linalg.solve(T_WO, candidate.T_WG)  # the same grasp on the later pose
            if robot.ik_nearest(T_WG, candidate.q) is not None:
                passed += 1
                first = t if first is None else first
                break
    return Reachability(first is not None, first, passed * STEP_S, end)


def unreachable_share(
    conditions: Sequence[int], objects: Sequence[str], trials: int, seed: int
) -> dict[int, tuple[int, int]]:
    """Per condition: (unreachable episodes, episodes) over the campaign's episode seeds of
    ``trials`` trials per object (campaign seed ``seed``)."""
    from seqspa.bench.campaign import episode_seed
    from seqspa.sim.conditions import make_episode

    out = {}
    for condition in conditions:
        bad = total = 0
        for object_name in objects:
            for trial in range(trials):
                spec = make_episode(condition, object_name, episode_seed(seed, condition, object_name, trial))
                bad += not reachability(spec).reachable
                total += 1
        out[int(condition)] = (bad, total)
    return out


def main(argv: list[str] | None = None) -> int:
    from seqspa.cli_bench import parse_conditions

    parser = argparse.ArgumentParser(prog="python -m seqspa.bench.solvability", description=__doc__)
    parser.add_argument("--conditions", default="1-10", help="working conditions: 1-10, 8,9 or a mix")
    parser.add_argument("--objects", default="all", help="comma-separated object names, or all")
    parser.add_argument("--trials", type=int, default=5, help="episodes per condition and object")
    parser.add_argument("--seed", type=int, default=23, help="campaign seed (episode seeds derive from it)")
    args = parser.parse_args(argv)
    objects = list(OBJECT_NAMES) if args.objects == "all" else args.objects.split(",")
    shares = unreachable_share(parse_conditions(args.conditions), objects, args.trials, args.seed)
    print("| condition | unreachable | episodes | share |\n|---|---|---|---|")
    for condition, (bad, total) in shares.items():
        print(f"| {condition} | {bad} | {total} | {100.0 * bad / max(total, 1):.1f} % |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
