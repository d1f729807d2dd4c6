"""One episode of the SeqSPA loop in the pybullet world (METHOD.md sections 1, 10, 11, 12.4).

The loop, once per physics step (240 Hz, which is also the control rate of every stage):

1. **observe**: poll the camera (20 Hz, 50 ms latency, noise; :mod:`seqspa.sim.observations`) and feed
   one :class:`~seqspa.prediction.BezierPredictor` for the target and one per moving obstacle (belt and
   external boxes); static boxes become :meth:`Obstacle.box` at their latest observed pose. The loop
   never reads the simulator's true state except for the harness's own checks (success, failure,
   clearance), which never feed back into decisions.
2. **plan** (PREGRASP stage) when needed: no trajectory yet, the target's prediction error against the
   motion the plan used exceeds 0.02 m on 2 perception ticks in a row, or a moving obstacle's refitted
   prediction hits the rest of the plan (at least 0.1 s between replans); in the no-prediction methods
   at a fixed rate instead (METHOD 10.2). Pregrasps are filtered and ranked
   (:class:`~seqspa.grasping.PregraspFilter`) on the target's pose now, then planned
   (:class:`~seqspa.planning.Planner`): all survivors (``full``), or one at a time in rank order until
   one succeeds (``one_grasp`` methods).
3. **planning costs time**: a plan made from the information at time t is *delivered* at
   t + t_plan, with t_plan the measured wall time of filter + planner (``charge_planning_time =
   "measured"``) or a fixed nominal time (``"fixed"``, deterministic: the planner's wall-clock L-BFGS
   budget is then switched off too, so a seeded episode is reproducible). t_plan is rounded up to whole
   physics steps. In "measured" mode the L-BFGS wall-clock cap is ``planner_time_budget_s`` = 10 ms
   per trajectory (the planner's 2 ms default left most trajectories short of feasible once the
   gripper must keep 5 mm off the target's box; measured on conditions 1-5). Until delivery the arm
   keeps executing its previous command. The plan starts from the commanded state at the predicted
   delivery time (the previous trajectory sampled there), so q, qd and qdd stay continuous; a plan
   that arrives later than predicted is entered where it stands then.
4. **execute**: PREGRASP follows q(t), qd(t) of the trajectory with position control; at its end
   APPROACH tracks X_O(t) T_OP Trans(0, 0, backoff sigma(s)) for 0.5 s with the Cartesian controller
   (:mod:`seqspa.control`), then TRACK + CLOSE holds X_O(t) T_OG for 0.5 s while the fingers close, then
   LIFT raises the TCP 0.2 m in 1.0 s (x, y held) and HOLD keeps it there. X_O(t) is the target's
   predicted pose (the no-prediction methods: the latest observation moved on at its finite-difference
   velocity). A tracking error above 0.03 m in APPROACH or CLOSE aborts: the gripper reopens, the TCP
   rises 8 cm in 0.5 s (RETREAT), and the loop replans from there (at most 3 aborts, then "missed").
   The no-prediction methods switch to APPROACH when the TCP is within 1 cm and 3 deg of the current
   pregrasp and moving with the target within 0.05 m/s (METHOD 10.2); the others at the trajectory's end.
5. **evade** (not in the paper; off for the reactive baselines, which have no obstacle model): in LIFT,
   HOLD and RETREAT, and in WAIT (resting, or braking after an emergency stop), a moving obstacle
   predicted to hit the arm makes the TCP move to the nearest clear place instead
   (:mod:`seqspa.framework.evasion`), also while no frame comes (on the predictions, every
   :data:`BLIND_GUARD_PERIOD_S`); an abort's retreat goes straight up unless that is in the way. In
   PREGRASP, besides the triggers of step 2, the target's refitted prediction hitting the rest of the
   trajectory (2 ticks in a row) replans too.

The pieces: the stages (:mod:`seqspa.framework.stage`) and one unit per stage
(:mod:`seqspa.framework.stages`), the replan triggers (:mod:`~seqspa.framework.triggers`), a planning
request from ask to delivery (:mod:`~seqspa.framework.planning_cycle`), the predicted-collision and
after-trajectory checks (:mod:`~seqspa.framework.checks`, :mod:`~seqspa.framework.grasp_stages`), the
evasion guard (:mod:`~seqspa.framework.evasion_guard`) and the outcome judge
(:mod:`~seqspa.framework.judge`, which also lists the outcomes). The loop reaches the world only
through a :class:`~seqspa.framework.interfaces.RobotInterface` and an
:class:`~seqspa.framework.interfaces.ObservationSource` (:func:`run_loop`); :func:`run_episode` puts the
pybullet world behind both.

The dynamic grasping time (METHOD 12.4) runs from the first commanded motion (the delivery of the first
trajectory) to the end of gripper closing, successful trials only.
"""

from __future__ import annotations

from seqspa.framework.checks import plan_in_collision
from seqspa.framework.context import LoopContext, make_context, robot_model
from seqspa.framework.evasion_guard import GUARDED, guard_cartesian_hold
from seqspa.framework.interfaces import ObservationSource, RobotInterface
from seqspa.framework.judge import GroundTruth, OutcomeJudge
from seqspa.framework.methods import MethodConfig, get_method
from seqspa.framework.planning_cycle import deliver, due, request_plan
from seqspa.framework.result import FAILURE_CAUSES, EpisodeResult
from seqspa.framework.settings import EpisodeSettings
from seqspa.framework.stage import STAGES, TRACKING, Stage
from seqspa.framework.stages import UNITS, abort
from seqspa.framework.staleness import guard_stale
from seqspa.framework.state import Command, LoopState
from seqspa.framework.trace import EpisodeTrace
from seqspa.framework.triggers import needs_plan, update_replan_triggers
from seqspa.sim.conditions import EpisodeSpec

BLIND_GUARD_PERIOD_S = 0.05
"""While no frame comes (all lost, or held back), the evasion guard still runs on the predictions at
this period, s (the camera's frame interval)."""

__all__ = [
    "BLIND_GUARD_PERIOD_S",
    "FAILURE_CAUSES",
    "STAGES",
    "EpisodeResult",
    "EpisodeSettings",
    "run_episode",
    "run_loop",
]


def run_episode(
    spec: EpisodeSpec,
    method: str | MethodConfig = "full",
    seed: int | None = None,
    settings: EpisodeSettings | None = None,
    trace: EpisodeTrace | None = None,
    requests: list | None = None,
) -> EpisodeResult:
    """Run one episode of ``method`` on ``spec`` in a headless pybullet world.

    Args:
        spec: the episode (:func:`seqspa.sim.conditions.make_episode`).
        method: a name of :data:`seqspa.framework.methods.METHODS` or a :class:`MethodConfig`.
        seed: the camera-noise seed (default: ``spec.seed``; common random numbers across methods).
        settings: harness settings (``charge_planning_time="fixed"`` for reproducible runs).
        trace: an :class:`~seqspa.framework.trace.EpisodeTrace` to fill (samples, plans, pictures).
        requests: a list to which every planner request is appended as a
            :class:`~seqspa.framework.requests.PlanningRequest` (the request corpus).

    Returns:
        The :class:`EpisodeResult`.
    """
    from seqspa.sim.arm import PybulletArm
    from seqspa.sim.depth_observations import DepthObservations
    from seqspa.sim.observations import Camera
    from seqspa.sim.world import World

    seed = spec.seed if seed is None else int(seed)
    pictures = trace is not None and trace.frame_size is not None  # only pictures need visual meshes
    with World(spec, robot=robot_model(), visual_shapes=pictures) as world:
        camera: Camera | DepthObservations = Camera(seed=seed)
        if settings is not None and settings.perception == "depth":
            camera = DepthObservations(world, settings.depth_camera, seed)
        world.attach_camera(camera)
        arm: RobotInterface = PybulletArm(world)
        observations: ObservationSource = camera
        truth: GroundTruth = world
        if trace is not None and trace.record_inputs:
            from seqspa.framework.replay import (
                LoopInputs,
                RecordingArm,
                RecordingObservations,
                RecordingTruth,
            )

            trace.inputs = inputs = LoopInputs(arm.control_period_s)
            arm = RecordingArm(arm, inputs)
            observations = RecordingObservations(camera, inputs)
            truth = RecordingTruth(world, inputs)
        return run_loop(spec, method, arm, observations, truth, seed, settings, trace, requests)


def run_loop(
    spec: EpisodeSpec,
    method: str | MethodConfig,
    arm: RobotInterface,
    observations: ObservationSource,
    truth: GroundTruth,
    seed: int,
    settings: EpisodeSettings | None = None,
    trace: EpisodeTrace | None = None,
    requests: list | None = None,
) -> EpisodeResult:
    """Run the loop of one episode on any world: ``arm`` and ``observations`` are all it decides
    from; ``truth`` (the world's true state) is read by the outcome judge and the trace only.

    Args: as :func:`run_episode`; seed: the episode's camera-noise seed (reported in the result).
    """
    ctx = make_context(
        spec, get_method(method), settings or EpisodeSettings(), arm, observations, seed, requests
    )
    return _Loop(ctx, OutcomeJudge(truth), trace).run()


class _Loop:
    """The scheduler of one episode: once per control period, judge, perceive, plan, command."""

    def __init__(self, ctx: LoopContext, judge: OutcomeJudge, trace: EpisodeTrace | None = None) -> None:
        self.ctx, self.judge, self.trace = ctx, judge, trace
        s = ctx.settings
        self.state = LoopState(command=Command(ctx.arm.read().q.copy()))
        self._guarded_s = -float("inf")  # when the evasion guard last ran, s
        self.state.replanning.estimate_s = (
            s.fixed_planning_time_s if ctx.deterministic else s.initial_planning_estimate_s
        )

    # what the trace reads (:meth:`EpisodeTrace.record`)
    @property
    def stage(self) -> str:
        """The current stage's name."""
        return self.state.stage.value

    @property
    def plan(self):
        """The plan being followed, or None."""
        return self.state.plan

    @property
    def q_cmd(self):
        """The last joint command (6,), rad."""
        return self.state.command.q

    @property
    def perception(self):
        """The loop's perception (predictions of the target and the obstacles)."""
        return self.ctx.perception

    @property
    def world(self) -> GroundTruth:
        """The world's true state (the judge's and the trace's; never the loop's)."""
        return self.judge.truth

    def run(self) -> EpisodeResult:
        """Run until the judge's verdict."""
        ctx, st = self.ctx, self.state
        while True:
            t = ctx.arm.read().stamp_s
            result = self.judge.verdict(ctx, st, t)
            if result is not None:
                return result
            self.judge.note_target_contact(st, t)
            self._perceive(t)
            if due(st, t):
                deliver(ctx, st, t)
            if needs_plan(ctx, st, t):
                request_plan(ctx, st, t)
                if due(st, t):
                    deliver(ctx, st, t)
            guard_stale(ctx, st, t)  # information missing: no trajectory is followed on it
            UNITS[st.stage].command(ctx, st, t)
            UNITS[st.stage].advance(ctx, st, t)
            st.tally.stage_times[st.stage.value] += ctx.h
            ctx.arm.wait_for_next_cycle()
            if self.trace is not None:
                self.trace.record(self, ctx.arm.read().stamp_s)

    def _perceive(self, t: float) -> None:
        """A perception tick at t (s): new observations update the predictions, then the guards of
        the current stage and the replan triggers run."""
        ctx, st = self.ctx, self.state
        observations = ctx.observations.poll(t)
        updates = ctx.perception.update(observations)  # the target's
        guarded = ctx.has_boxes and ctx.config.evade_obstacles and st.stage in GUARDED
        if not observations:  # (with the target lost, the obstacles' still drive the checks)
            if guarded and t >= self._guarded_s + BLIND_GUARD_PERIOD_S - 1e-9:  # no frame: on the predictions
                self._guarded_s = t
                guard_cartesian_hold(ctx, st, t, self.judge.success_since)
            return
        if ctx.has_boxes:
            self.judge.note_clearance(st)
        if st.stage in TRACKING and ctx.has_boxes and plan_in_collision(ctx, st, t):
            st.tally.obstacle_aborts += 1
            abort(ctx, st, t, "an obstacle's prediction hits the rest of the grasp")
            return
        if guarded:
            self._guarded_s = t
            guard_cartesian_hold(ctx, st, t, self.judge.success_since)
            if st.stage is not Stage.WAIT:
                return
        update_replan_triggers(ctx, st, t, updates)
