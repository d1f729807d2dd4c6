"""Harness and execution settings of one episode (:func:`seqspa.framework.run_episode`)."""

from __future__ import annotations

from dataclasses import dataclass, field

from seqspa.control.tracking import TrackingSettings
from seqspa.framework.faults import FaultSettings
from seqspa.sim.depth_camera import DepthCameraSettings

__all__ = ["PERCEPTIONS", "EpisodeSettings"]

PERCEPTIONS = ("noisy_truth", "depth")
"""The observation sources an episode can use (:attr:`EpisodeSettings.perception`)."""


@dataclass(frozen=True)
class EpisodeSettings:
    """Harness and execution settings of one episode (units on every field)."""

    charge_planning_time: str = "measured"  # "measured" wall time, or "fixed" (deterministic)
    fixed_planning_time_s: float = 0.005  # nominal time charged per plan in "fixed" mode, s
    planner_time_budget_s: float = 0.01  # L-BFGS wall-clock cap per trajectory ("measured" mode), s
    initial_planning_estimate_s: float = 0.05  # delivery-time guess before the first measured plan, s
    approach_time_s: float = 0.5  # T_app, s (METHOD 11)
    close_time_s: float = 0.5  # T_close, s
    # lift distance, m: 0.2 as in the grasp database's physics test, which accepts a grasp that lets
    # the object slip <= 5 cm ([R]; METHOD 11's 0.15 m left no margin for that slip above 0.10 m)
    lift_height_m: float = 0.2
    lift_time_s: float = 1.0  # lift duration, s
    success_height_m: float = 0.10  # the target's lowest point above the belt for success, m
    success_hold_s: float = 1.0  # ... held this long, s
    knocked_over_tilt_rad: float = 0.5  # tilt that counts as knocked over, rad
    belt_clearance_m: float = 0.02  # arm clearance kept from the belt slab by the planner, m
    target_clearance_m: float = 0.03  # arm-link clearance from the target, m
    target_gripper_clearance_m: float | None = (
        0.005  # gripper clearance from the target box, m (None: ignore)
    )
    obstacle_clearance_m: float = 0.05  # arm clearance from the obstacles, m
    max_aborts: int = 3  # tracking aborts back to PREGRASP before the episode stops trying
    retreat_height_m: float = 0.08  # after an abort the TCP rises this much before replanning, m
    retreat_time_s: float = 0.5  # ... in this time, s
    post_check_step_s: float = 0.05  # time step of the obstacle check of APPROACH..LIFT after a trajectory, s
    rest_horizon_s: float = 1.0  # RETREAT / WAIT at rest: how far ahead a resting pose must stay clear, s
    time_limit_s: float | None = None  # None: the spec's (30 s)
    tracking: TrackingSettings = field(default_factory=TrackingSettings)
    # the newest observation of the target or a moving obstacle older than this is stale: the loop
    # neither plans nor follows a trajectory on it (it brakes and waits), s (normal: <= 0.1 s); [R]
    # tuned on fault-campaign seed 23: 0.5 s lost fewer latency episodes but let two collide
    stale_observation_s: float = 0.25
    faults: FaultSettings = field(
        default_factory=FaultSettings
    )  # injected faults (off), seqspa.framework.faults
    # the observation source: "noisy_truth" (true poses + Gaussian noise, seqspa.sim.observations) or
    # "depth" (the RGB-D camera + ICP pose estimates, seqspa.sim.depth_observations)
    perception: str = "noisy_truth"
    depth_camera: DepthCameraSettings = field(
        default_factory=DepthCameraSettings
    )  # the depth source's camera (used with perception="depth")

    def __post_init__(self) -> None:
        if self.charge_planning_time not in ("measured", "fixed"):
            raise ValueError(
                "EpisodeSettings.charge_planning_time must be 'measured' or 'fixed', "
                f"got {self.charge_planning_time!r}"
            )
        if not self.fixed_planning_time_s >= 0.0:
            raise ValueError("EpisodeSettings.fixed_planning_time_s must be >= 0")
        if not 1e-3 <= self.post_check_step_s <= 1.0:
            raise ValueError("EpisodeSettings.post_check_step_s must be in [0.001, 1] s")
        if self.perception not in PERCEPTIONS:
            raise ValueError(
                f"EpisodeSettings.perception must be one of {PERCEPTIONS}, got {self.perception!r}"
            )
        if not self.stale_observation_s > 0.0:
            raise ValueError("EpisodeSettings.stale_observation_s must be > 0")
