"""Settings of the motion generator: the Python mirror of C++ ``seqspa::PlannerSettings``.

Field names, defaults and units are the C++ struct's (``cpp/include/seqspa/planner_settings.hpp``);
a test fails when the two drift.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

from seqspa import _core


@dataclass(frozen=True)
class PlannerSettings:
    """Intersection search, B-spline, cost weights, L-BFGS and validation settings (METHOD 7-9)."""

    # Intersection search (METHOD 7.3).
    intersection_t_min_s: float = 0.3  # earliest meeting time tried, s
    intersection_t_max_s: float = 6.0  # latest meeting time tried, s
    intersection_step_s: float = 0.05  # step between tried meeting times, s
    intersection_coarse_steps: int = 4  # coarse pass: every this many steps; fine: coarse_steps - 1 each side
    intersection_time_weight: float = 45.0  # rho in J(T) + rho T, (rad/s^3)^2 per s [R] (README)
    intersection_feasibility: float = 0.8  # primitives must stay within this fraction of the limits
    min_abs_sin_wrist: float = 0.05  # |sin q5| below this is too near the wrist singularity
    min_abs_sin_elbow: float = 0.05  # |sin q3| below this along the grasp stages blocks them [R] (README)
    intersection_ik_failures_to_stop: int = 5  # consecutive IK failures (after a success) end the search
    intersection_earliest: bool = False  # take the earliest feasible time instead of the best score
    intersection_patience_s: float = 0.5  # coarse pass stops this long after the best time (score rising), s
    dls_damping: float = 0.01  # mu of the damped least squares end velocity

    # B-spline (METHOD 7.4, 8.1).
    segment_duration_s: float = 0.1  # target knot span, s
    min_segments: int = 8  # at least this many segments

    # Cost weights and scales (METHOD 8.2-8.6).
    smoothness_weight: float = 1.0
    collision_weight: float = 10.0
    feasibility_weight: float = 1.0
    terminal_weight: float = 1.0
    joint_limit_weight: float = 1.0
    jerk_reference: float = 20.0  # j_ref of the smoothness term, rad/s^3
    max_velocity: float = 2.83  # planning velocity limit per joint, rad/s (0.9 x the UR5's pi)
    max_acceleration: float = 4.5  # planning acceleration limit per joint, rad/s^2 (0.9 x 5)
    exact_terminal: bool = True  # end state met exactly (else the penalty below)
    terminal_position_sigma: float = 0.01  # rad (penalty terminal only)
    terminal_velocity_sigma: float = 0.05  # rad/s (penalty terminal only)

    # L-BFGS (METHOD 8.7).
    lbfgs_memory: int = 16
    max_iterations: int = 6  # per L-BFGS run: short runs from two guesses beat long runs from one (README)
    gradient_tolerance: float = 1e-4  # stop when |grad|_inf falls below this
    relative_decrease_tolerance: float = 1e-6  # stop when an iteration lowers the cost less than this
    time_budget_s: float = 0.002  # wall-clock cap per trajectory; the best iterate is kept
    collision_restart: bool = False  # if the result collides, double collision_weight once
    feasibility_restart_factor: float = 1.0  # limits broken: rerun with this x feasibility_weight; 1: no
    lifted_guess: bool = True  # first guess failed: once more from a guess through a raised arm at mid-time
    lifted_elbow_rad: float = 1.0  # elbow |q3| of that raised arm (upper arm vertical), rad
    approach_guess: bool = True  # a guess with the tool held back along its approach axis before the end
    approach_guess_first: bool = False  # it is the first guess (else the last, after the lifted one)
    approach_guess_backoff_m: float = 0.1  # how far back along the pregrasp's approach axis, m
    approach_guess_lead_s: float = 1.0  # that far ahead of the end (at most mid-time), s
    # the rescue of a collision first descends from a guess along an RRT-Connect path around the
    # obstacles (each configuration checked at the time the trajectory would pass it); off: +0.1-0.2
    # points of success for +6 % p90 on the corpus (README) [R]
    sampled_guess: bool = False
    sampled_guess_inflation_m: float = 0.01  # its configurations keep the link OBBs this far away, m
    sampled_guess_spread_rad: float = 1.0  # it samples each joint this far beyond start and goal, rad
    sampled_guess_samples: int = 150  # random samples of one search
    sampled_guess_time_budget_s: float = 0.001  # wall-clock cap of one search, s
    sampled_guess_seed: int = 0  # of the samples (each search starts from it)
    accept_valid_initial: bool = True  # keep the initial spline if no collision/limit cost and it validates

    # Validation (METHOD 9).
    validation_margin_m: float = 0.005  # link OBBs grown by this much, m
    validation_min_gap_m: float = 0.001  # least certified gap beyond the margin (closer: a collision), m
    validation_max_step_s: float = 0.1  # longest time between two check samples, s
    self_collision_margin_m: float = 0.002  # least distance between two checked links (hulls/meshes), m
    self_collision_clearance_m: float = 0.02  # the self-collision field acts on pairs nearer than this, m
    limit_tolerance: float = 1.05  # velocity / acceleration may exceed the planning limit this much
    terminal_position_tolerance_m: float = 0.005
    terminal_angle_tolerance_rad: float = 0.0349  # 2 degrees
    terminal_velocity_tolerance_mps: float = 0.01

    # Multi-pregrasp planning.
    threads: int = 1  # worker threads for several pregrasps (1 = the calling thread only)
    plan_all: bool = False  # optimize every pregrasp (else skip those that cannot beat a valid one)
    # a meeting whose grasp stages are blocked is searched again this many times, each from
    # stage_retry_step_s (s) after the blocked one (0: the candidate is dropped)
    stage_retries: int = 8
    stage_retry_step_s: float = 0.5
    # no candidate valid: the first rescue_candidates (by arrival) of the optimized ones that failed
    # (collision, self-collision, limits) are optimized again with this many iterations per run, the
    # collision restart and this feasibility restart factor (0 iterations or candidates: no rescue)
    rescue_max_iterations: int = 20
    rescue_feasibility_restart_factor: float = 30.0
    rescue_candidates: int = 1

    def to_core(self) -> _core.PlannerSettings:
        """The C++ struct with the same values (the C++ planner validates ranges)."""
        core = _core.PlannerSettings()
        for item in dataclasses.fields(self):
            setattr(core, item.name, getattr(self, item.name))
        return core
