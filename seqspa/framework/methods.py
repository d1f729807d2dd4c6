"""The four methods of METHOD.md 12.3 as configurations of one loop (METHOD 10)."""

from __future__ import annotations

from dataclasses import dataclass

__all__ = [
    "BASELINE_METHODS",
    "CONTROLLERS",
    "METHODS",
    "PLANNERS",
    "PAPER_METHODS",
    "MethodConfig",
    "get_method",
    "planner_settings",
]

PLANNERS = ("seqspa", "ompl_toppra")
"""Trajectory planners a method can use (``ompl_toppra``: :class:`baselines.OmplToppraPlanner`)."""
CONTROLLERS = ("ruckig", "pbvs")
"""Reactive baselines (:class:`baselines.RuckigReactive`, :class:`baselines.Pbvs`)."""


@dataclass(frozen=True)
class MethodConfig:
    """How the SeqSPA loop plans and replans.

    With prediction, a plan is made once and replaced only on a trigger (METHOD 10.1); without it,
    the planner runs as a controller at ``control_rate_hz`` on static current poses (METHOD 10.2).
    """

    name: str = "full"
    use_prediction: bool = True  # Bezier predictions of the target and moving obstacles (else static)
    all_pregrasps: bool = True  # plan to every surviving pregrasp (else the best-f one only)
    control_rate_hz: float | None = None  # fixed replanning rate, Hz (no-prediction modes); None: triggers
    prediction_error_threshold_m: float = 0.02  # epsilon_p of the prediction-error trigger, m
    prediction_error_ticks: int = 2  # consecutive perception ticks above the threshold to replan
    min_replan_interval_s: float = 0.1  # least time between two trigger replans, s
    # a trigger replan meets the target no later than the plan it replaces + this (the planner's
    # latest_arrival; else each replan of a curving target pushes the arrival back), s; None: off
    keep_arrival_slack_s: float | None = 0.1
    collision_check_step_s: float = 0.02  # step of the predicted-collision check of the plan, s
    collision_check_margin_m: float = 0.01  # link OBB inflation of that check, m
    replan_on_target_hit: bool = True  # replan when the target's refitted prediction hits the trajectory
    target_check_margin_m: float = 0.0  # link OBB inflation of that check, m
    evade_obstacles: bool = True  # LIFT, HOLD, RETREAT and rest: move the TCP off a predicted hit
    evasion_margin_m: float = 0.03  # link OBB inflation an evasive move must keep from every box, m
    approach_tolerance_m: float = 0.01  # no-prediction: switch to APPROACH within this distance, m
    approach_tolerance_rad: float = 0.0524  # ... and this angle (3 deg), rad
    approach_speed_tolerance_mps: float = 0.05  # ... moving at the target's velocity within this, m/s
    max_tracking_error_m: float = 0.03  # abort APPROACH/TRACK back to PREGRASP above this error, m
    planner: str = "seqspa"  # "seqspa" (the B-spline optimizer) or "ompl_toppra" (baselines/)
    controller: str | None = None  # "ruckig" or "pbvs": a reactive baseline drives PREGRASP, no planner

    def __post_init__(self) -> None:
        if self.planner not in PLANNERS:
            raise ValueError(f"MethodConfig.planner must be one of {PLANNERS}, got {self.planner!r}")
        if self.controller is not None and self.controller not in CONTROLLERS:
            raise ValueError(
                f"MethodConfig.controller must be one of {CONTROLLERS} or None, got {self.controller!r}"
            )
        if self.control_rate_hz is not None and not self.control_rate_hz > 0.0:
            raise ValueError(f"MethodConfig.control_rate_hz must be > 0 or None, got {self.control_rate_hz}")
        if not self.prediction_error_threshold_m > 0.0:
            raise ValueError("MethodConfig.prediction_error_threshold_m must be > 0")
        if not self.target_check_margin_m >= 0.0:
            raise ValueError("MethodConfig.target_check_margin_m must be >= 0")
        if not self.evasion_margin_m >= 0.0:
            raise ValueError("MethodConfig.evasion_margin_m must be >= 0")
        if self.keep_arrival_slack_s is not None and not self.keep_arrival_slack_s >= 0.0:
            raise ValueError("MethodConfig.keep_arrival_slack_s must be >= 0 or None")


METHODS: dict[str, MethodConfig] = {
    # every method plans with the same PlannerSettings (planner_settings below): a comparison of
    # methods compares prediction and pregrasp choice, not optimizer budgets
    "full": MethodConfig("full", use_prediction=True, all_pregrasps=True),
    "one_grasp": MethodConfig("one_grasp", use_prediction=True, all_pregrasps=False),
    "no_prediction": MethodConfig(
        "no_prediction", use_prediction=False, all_pregrasps=True, control_rate_hz=50.0
    ),
    "no_prediction_one_grasp": MethodConfig(
        "no_prediction_one_grasp", use_prediction=False, all_pregrasps=False, control_rate_hz=100.0
    ),
    # Baselines: the same loop, perception, grasp ranking and stages; only PREGRASP differs.
    # OMPL RRT-Connect + toppra to the best-ranked pregrasp (the next on failure), replanned on the
    # same triggers as ``full``.
    "ompl_toppra": MethodConfig(
        "ompl_toppra", use_prediction=True, all_pregrasps=False, planner="ompl_toppra"
    ),
    # Reactive: every physics step toward the best-ranked pregrasp's moving pose (re-ranked at each
    # camera frame, latest observation moved on at its measured velocity); no obstacle model.
    "ruckig": MethodConfig(
        "ruckig",
        use_prediction=False,
        all_pregrasps=False,
        control_rate_hz=20.0,
        controller="ruckig",
        evade_obstacles=False,
    ),
    "pbvs": MethodConfig(
        "pbvs",
        use_prediction=False,
        all_pregrasps=False,
        control_rate_hz=20.0,
        controller="pbvs",
        evade_obstacles=False,
    ),
}
"""The named methods: METHOD 12.3's four (OUR = ``full``) and the baselines of issue 7."""


PAPER_METHODS = ("full", "one_grasp", "no_prediction", "no_prediction_one_grasp")
"""The four methods of the paper's Table 1."""
BASELINE_METHODS = ("ompl_toppra", "ruckig", "pbvs")
"""The classical baselines (``baselines/``)."""


def get_method(method: str | MethodConfig) -> MethodConfig:
    """A MethodConfig by name (:data:`PAPER_METHODS`, :data:`BASELINE_METHODS`)."""
    if isinstance(method, MethodConfig):
        return method
    try:
        return METHODS[method]
    except KeyError:
        raise ValueError(f"method must be one of {sorted(METHODS)}, got {method!r}") from None


def planner_settings(time_budget_s: float):
    """The :class:`~seqspa.planning.PlannerSettings` every method plans with (one setting, so that a
    comparison of methods is not one of optimizer budgets): the planner's defaults with a wall-clock
    budget per trajectory (s; 0: none, the deterministic mode)."""
    from seqspa.planning.settings import PlannerSettings

    return PlannerSettings(time_budget_s=time_budget_s)
