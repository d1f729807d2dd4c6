"""What one episode's loop works with and never changes: the episode, the method, the settings, the
robot model, the planners, the pregrasp filter, the perception and the two interfaces of the seam.

Models and planners are cached per process (one per settings or object entry), so that consecutive
episodes of a campaign do not rebuild them; the reactive baselines keep state and are made fresh.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass
from functools import cache
from typing import Any

import numpy as np
from numpy.typing import NDArray

from seqspa.framework.grasp_stages import StageTiming
from seqspa.framework.interfaces import ObservationSource, RobotInterface
from seqspa.framework.methods import MethodConfig, planner_settings
from seqspa.framework.perception import Perception
from seqspa.framework.settings import EpisodeSettings
from seqspa.framework.stage import Stage
from seqspa.framework.state import LoopState
from seqspa.object_registry import object_entry

_LOG = logging.getLogger("seqspa")

__all__ = ["LoopContext", "make_context", "robot_model", "set_stage"]


@cache
def robot_model():
    """The arm model every episode of this process uses (:class:`seqspa.Robot`)."""
    from seqspa.robot import Robot

    return Robot()


@cache
def _planner(settings):
    """The seqspa planner of these PlannerSettings (one per settings, kept)."""
    from seqspa.planning.planner import Planner

    return Planner(robot_model(), settings)


@cache
def _baseline_planner(name: str):
    """A baseline trajectory planner by the name of :data:`~seqspa.framework.methods.PLANNERS`."""
    from seqspa.registry import baseline_planner

    return baseline_planner(name, robot_model())


def _reactive_controller(name: str):
    """A fresh reactive baseline (it keeps state over an episode)."""
    from seqspa.registry import reactive_controller

    return reactive_controller(name, robot_model())


@cache
def _pregrasp_filter(entry):
    """The pregrasp filter of a registered object's entry (one per entry, kept)."""
    from seqspa.grasping import PregraspFilter, load_pregrasps
    from seqspa.object_registry import object_model

    return PregraspFilter(load_pregrasps(entry), obj=object_model(entry))


@cache
def _target_box_rotation(entry) -> NDArray[np.float64]:
    """The axes (3, 3) in O of a registered object's planning box (one per entry, kept)."""
    from seqspa.object_registry import object_model

    return object_model(entry).planning_box[1]


@dataclass(frozen=True)
class LoopContext:
    """The fixed inputs of one episode's loop.

    Attributes:
        spec: the episode (:class:`~seqspa.sim.conditions.EpisodeSpec`); config: the method;
            settings: the harness settings; seed: the camera-noise seed.
        robot: the arm model (FK, IK, Jacobian, limits).
        arm: the robot interface; observations: the observation source (the seam).
        planner: the seqspa planner (also the collision checks'); trajectory_planner: the one that
            plans (a baseline's for ``ompl_toppra``); controller: a reactive baseline, or None.
        pregrasp_filter: the object's :class:`~seqspa.grasping.PregraspFilter`.
        perception: the predictors fed by the observations.
        timing: the Cartesian stages' timing; h: the control period, s; time_limit: s.
        acceleration_limit: (6,) the joints' acceleration limits (an emergency stop's), rad/s^2.
        deterministic: plans are charged a fixed time (and the planner has no wall-clock budget).
        has_boxes: the episode has obstacle boxes.
        target_box_rotation: (3, 3) the axes, in the object frame, of the target's observed box
            (:attr:`~seqspa.objects.ObjectModel.planning_box`; identity: axis-aligned).
        requests: a list every planning request is appended to, or None.
    """

    spec: Any
    config: MethodConfig
    settings: EpisodeSettings
    seed: int
    robot: Any
    arm: RobotInterface
    observations: ObservationSource
    planner: Any
    trajectory_planner: Any
    controller: Any
    pregrasp_filter: Any
    perception: Perception
    timing: StageTiming
    h: float
    time_limit: float
    acceleration_limit: NDArray[np.float64]
    deterministic: bool
    has_boxes: bool
    target_box_rotation: NDArray[np.float64]
    requests: list | None


def make_context(
    spec,
    config: MethodConfig,
    settings: EpisodeSettings,
    arm: RobotInterface,
    observations: ObservationSource,
    seed: int,
    requests: list | None = None,
) -> LoopContext:
    """The context of one episode (planners and filter from the per-process caches)."""
    deterministic = settings.charge_planning_time == "fixed"
    planner = _planner(planner_settings(0.0 if deterministic else settings.planner_time_budget_s))
    trajectory_planner = planner if config.planner == "seqspa" else _baseline_planner(config.planner)
    if settings.faults.active:  # injected faults sit in the seam: a faulty camera, a faulty planner
        from seqspa.framework.faults import FaultyObservations, FaultyPlanner

        observations = FaultyObservations(observations, settings.faults, seed)
        trajectory_planner = FaultyPlanner(trajectory_planner, settings.faults, seed)
    return LoopContext(
        spec=spec,
        config=config,
        settings=settings,
        seed=seed,
        robot=robot_model(),
        arm=arm,
        observations=observations,
        planner=planner,
        trajectory_planner=trajectory_planner,
        controller=None if config.controller is None else _reactive_controller(config.controller),
        pregrasp_filter=_pregrasp_filter(object_entry(spec.object_name)),
        perception=Perception(config.prediction, config.predictor),
        timing=StageTiming.of(settings),
        h=arm.control_period_s,
        time_limit=settings.time_limit_s if settings.time_limit_s is not None else spec.time_limit_s,
        acceleration_limit=np.asarray(robot_model().spec.acceleration_limit, dtype=np.float64),
        deterministic=deterministic,
        has_boxes=bool(spec.obstacles),
        target_box_rotation=_target_box_rotation(object_entry(spec.object_name)),
        requests=requests,
    )


def set_stage(ctx: LoopContext, st: LoopState, stage: Stage, t: float) -> None:
    """Enter ``stage`` at t (s)."""
    _LOG.debug("episode %s seed %d: %s -> %s at t=%.3f", ctx.spec.condition, ctx.seed, st.stage, stage, t)
    st.stage, st.stage_start = stage, t
    note_stage = getattr(ctx.observations, "note_stage", None)  # a source that can be occluded
    if note_stage is not None:
        note_stage(stage, t)
