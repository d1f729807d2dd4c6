"""Classical baselines (OMPL RRT-Connect + toppra, ruckig, PBVS) behind seqspa's interfaces (issue 7).

Two interfaces:

- **Planner** (:class:`OmplToppraPlanner`): the same call as :meth:`seqspa.planning.Planner.plan`
  (q, t_now, target motion, rotation, pregrasps, obstacles, qd, qdd) returning the same
  :class:`~seqspa.planning.PlanResult` / :class:`~seqspa.planning.Candidate`; its trajectories are
  :class:`PathTrajectory` objects with the :class:`~seqspa.planning.Trajectory` sampling interface
  (``sample(t) -> (q, qd, qdd)``, ``t_start``, ``t_end``, ``duration``), accepted by
  :class:`~seqspa.planning.verify.TrajectoryVerifier`.
- **Reactive controller** (:class:`ReactiveController`: :class:`RuckigReactive`, :class:`Pbvs`),
  independent of the episode loop, which owns the clock:

  - ``reset(q, qd)``: start from the arm's joint state (rad, rad/s);
  - ``command(t, q_meas, qd_meas, X_goal, twist_goal, dt) -> (q_cmd, qd_cmd)``: every control period
    dt (s), from the measured joints and the current goal TCP pose X_goal (4, 4) world_T_tcp with its
    twist (6,) (v m/s; w rad/s, world-aligned at the TCP), the joint position and velocity command
    (6,) each for the period [t, t + dt];
  - ``at_goal(q, qd, X_goal, twist_goal) -> bool``: the TCP is within 1 cm, 3 deg and 0.05 m/s of the
    moving goal (:class:`GoalTolerance`), the cue to switch stage.

Heavy packages (ompl, toppra, ruckig) are imported only when a baseline is built.
"""

from __future__ import annotations

from .common import GoalTolerance, ReactiveController
from .ompl_toppra import OMPL_TOPPRA_STATUSES, OmplToppraPlanner, OmplToppraSettings, PathTrajectory
from .pbvs import Pbvs, PbvsSettings
from .ruckig_reactive import RuckigReactive, RuckigReactiveSettings

__all__ = [
    "OMPL_TOPPRA_STATUSES",
    "GoalTolerance",
    "OmplToppraPlanner",
    "OmplToppraSettings",
    "PathTrajectory",
    "Pbvs",
    "PbvsSettings",
    "ReactiveController",
    "RuckigReactive",
    "RuckigReactiveSettings",
]
