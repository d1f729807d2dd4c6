"""The four methods of METHOD.md 12.3 as configurations of one loop (METHOD 10)."""

from __future__ import annotations

from dataclasses import dataclass

from seqspa.framework.perception import DEFAULT_PREDICTOR, PREDICTIONS, PREDICTORS

__all__ = [
    "ABLATION_METHODS",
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

    With Bezier prediction, a plan is made once and replaced only on a trigger (METHOD 10.1);
    without it, the planner runs as a controller at ``control_rate_hz`` (METHOD 10.2) on the current
    poses (``"none"``) or on the target moved on at its measured velocity (``"constant_velocity"``).
    """

    name: str = "full"
    # the target model planned to (seqspa.framework.perception.PREDICTIONS): "bezier" (Bezier
    # predictions of the target and the moving obstacles), "constant_velocity" (the latest observation
    # moved on at its finite-difference velocity) or "none" (at rest at the latest observation, METHOD
    # 7.3's static case); obstacles are static unless "bezier"
    prediction: str = "bezier"
    # the predictor behind prediction="bezier" (seqspa.framework.perception.PREDICTORS): "bezier" (the
    # Bezier QP predictor) or "multi_model" (issue 19's online model selection); the default is
    # perception.DEFAULT_PREDICTOR
    predictor: str = DEFAULT_PREDICTOR
    all_pregrasps: bool = True  # plan to every surviving pregrasp (else the best-f one only)
    control_rate_hz: float | None = None  # fixed replanning rate, Hz (no-prediction modes); None: triggers
    prediction_error_threshold_m: float = 0.02  # epsilon_p of the prediction-error trigger, m
    # the planner turns the pregrasps with the target's predicted yaw rate only when the rate was fitted
    # to at least this many observations and is at least this large (else the rotation is held): a
    # 10-observation fit of a still target's yaw (1 deg noise) has a rate std of 0.04 rad/s, 22 of
    # them 0.0125 (p99 0.033), and a meeting 3 s ahead multiplies it [R] (seed 1, conditions 1-7)
    planning_yaw_min_observations: int = 20
    planning_yaw_rate_min_radps: float = 0.04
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

    @property
    def use_prediction(self) -> bool:
        """Whether the method plans on Bezier predictions and replans on triggers (METHOD 10.1)."""
        return self.prediction == "bezier"

    def __post_init__(self) -> None:
        if self.prediction not in PREDICTIONS:
            raise ValueError(f"MethodConfig.prediction must be one of {PREDICTIONS}, got {self.prediction!r}")
        if self.predictor not in PREDICTORS:
            raise ValueError(f"MethodConfig.predictor must be one of {PREDICTORS}, got {self.predictor!r}")
        if not self.use_prediction and self.control_rate_hz is None:
            raise ValueError(
                f"MethodConfig.control_rate_hz must be set with prediction={self.prediction!r}: without "
                "Bezier prediction there are no replanning triggers, the planner runs as a controller"
            )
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
        if self.planning_yaw_min_observations < 0 or not self.planning_yaw_rate_min_radps >= 0.0:
            raise ValueError(
                "MethodConfig.planning_yaw_min_observations and planning_yaw_rate_min_radps must be >= 0"
            )
        if not self.target_check_margin_m >= 0.0:
            raise ValueError("MethodConfig.target_check_margin_m must be >= 0")
        if not self.evasion_margin_m >= 0.0:
            raise ValueError("MethodConfig.evasion_margin_m must be >= 0")
        if self.keep_arrival_slack_s is not None and not self.keep_arrival_slack_s >= 0.0:
            raise ValueError("MethodConfig.keep_arrival_slack_s must be >= 0 or None")


METHODS: dict[str, MethodConfig] = {
    # every method plans with the same PlannerSettings (planner_settings below): a comparison of
    # methods compares prediction and pregrasp choice, not optimizer budgets
    "full": MethodConfig("full", prediction="bezier", all_pregrasps=True),
    "one_grasp": MethodConfig("one_grasp", prediction="bezier", all_pregrasps=False),
    # the paper's ablation: the planner as a controller on the target's current pose, at rest
    "no_prediction": MethodConfig(
        "no_prediction", prediction="none", all_pregrasps=True, control_rate_hz=50.0
    ),
    "no_prediction_one_grasp": MethodConfig(
        "no_prediction_one_grasp", prediction="none", all_pregrasps=False, control_rate_hz=100.0
    ),
    # The same controllers on a constant-velocity prediction (the latest observation moved on at its
    # measured velocity; what no_prediction planned to before issue 16): Bezier against constant
    # velocity, where the two no_prediction methods measure Bezier against none.
    "constant_velocity": MethodConfig(
        "constant_velocity", prediction="constant_velocity", all_pregrasps=True, control_rate_hz=50.0
    ),
    "constant_velocity_one_grasp": MethodConfig(
        "constant_velocity_one_grasp",
        prediction="constant_velocity",
        all_pregrasps=False,
        control_rate_hz=100.0,
    ),
    # Baselines: the same loop, perception, grasp ranking and stages; only PREGRASP differs.
    # OMPL RRT-Connect + toppra to the best-ranked pregrasp (the next on failure), replanned on the
    # same triggers as ``full``.
    "ompl_toppra": MethodConfig(
        "ompl_toppra", prediction="bezier", all_pregrasps=False, planner="ompl_toppra"
    ),
    # Reactive: every physics step toward the best-ranked pregrasp's moving pose (re-ranked at each
    # camera frame, latest observation moved on at its measured velocity); no obstacle model.
    "ruckig": MethodConfig(
        "ruckig",
        prediction="constant_velocity",
        all_pregrasps=False,
        control_rate_hz=20.0,
        controller="ruckig",
        evade_obstacles=False,
    ),
    "pbvs": MethodConfig(
        "pbvs",
        prediction="constant_velocity",
        all_pregrasps=False,
        control_rate_hz=20.0,
        controller="pbvs",
        evade_obstacles=False,
    ),
}
"""The named methods: METHOD 12.3's four (OUR = ``full``), the constant-velocity variants of the
no-prediction two, and the baselines of issue 7."""


PAPER_METHODS = ("full", "one_grasp", "no_prediction", "no_prediction_one_grasp")
"""The four methods of the paper's Table 1."""
ABLATION_METHODS = ("constant_velocity", "constant_velocity_one_grasp")
"""The no-prediction controllers on a constant-velocity prediction (not in the paper)."""
BASELINE_METHODS = ("ompl_toppra", "ruckig", "pbvs")
"""The classical baselines (``baselines/``)."""


def get_method(method: str | MethodConfig) -> MethodConfig:
    """A MethodConfig by name (:data:`PAPER_METHODS`, :data:`ABLATION_METHODS`,
    :data:`BASELINE_METHODS`)."""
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
