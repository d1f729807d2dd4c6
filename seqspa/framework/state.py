"""What one episode's loop remembers from one control period to the next, grouped by concern.

:class:`LoopState` is the whole of it: the stage, the plan being followed, the arm's command
(:class:`Command`), the replanning bookkeeping (:class:`Replanning`), the Cartesian stages' move
(:class:`CartesianMotion`) and the counts that become the :class:`~seqspa.framework.result.EpisodeResult`
(:class:`Tally`). The stage units, triggers and checks read and write it; nothing else is kept between
periods (the perception's predictors aside).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from seqspa.framework.stage import STAGES, Stage
from seqspa.se3 import SYMMETRY_POSE

__all__ = [
    "CartesianMotion",
    "Command",
    "LoopState",
    "Plan",
    "Replanning",
    "Tally",
    "plan_for",
]


@dataclass
class Plan:
    """A plan the loop follows: the trajectory (None: a reactive baseline's goal only), the target
    Motion it was made for, the pregrasp T_OP and grasp T_OG (4, 4) object frame, the approach's
    backoff (m) and the pregrasp's index."""

    trajectory: Any
    target_motion: Any
    T_OP: NDArray[np.float64]
    T_OG: NDArray[np.float64]
    backoff_m: float
    pregrasp_index: int


def plan_for(ranked_pregrasp, trajectory, motion) -> Plan:
    """The plan to a ranked pregrasp (turned half a turn about z_G when the filter flipped it)."""
    pregrasp = ranked_pregrasp.pregrasp
    symmetry = SYMMETRY_POSE if ranked_pregrasp.flipped else np.eye(4)
    return Plan(
        trajectory=trajectory,
        target_motion=motion,
        T_OP=pregrasp.T_OP @ symmetry,
        T_OG=pregrasp.T_OG @ symmetry,
        backoff_m=pregrasp.backoff_m,
        pregrasp_index=ranked_pregrasp.index,
    )


@dataclass
class Command:
    """The arm's last joint command (6,) each: q rad, qd rad/s, qdd rad/s^2; and the emergency stop
    under way, if any: (start time s, q0 (6,) rad, qd0 (6,) rad/s)."""

    q: NDArray[np.float64]
    qd: NDArray[np.float64] = field(default_factory=lambda: np.zeros(6))
    qdd: NDArray[np.float64] = field(default_factory=lambda: np.zeros(6))
    brake: tuple[float, NDArray[np.float64], NDArray[np.float64]] | None = None

    def braking_state(self, t: float, acceleration_limit: NDArray[np.float64]):
        """(q, qd, qdd) (6,) each at t (s) of the stop that began at brake[0]: every joint decelerates
        at its acceleration limit (6,) rad/s^2 until it rests."""
        assert self.brake is not None, "no stop under way"
        t0, q0, qd0 = self.brake
        a = acceleration_limit
        t_stop = np.abs(qd0) / a
        tau = np.minimum(max(t - t0, 0.0), t_stop)
        decel = -np.sign(qd0) * a
        q = q0 + qd0 * tau + 0.5 * decel * tau**2
        moving = tau < t_stop
        return q, np.where(moving, qd0 + decel * tau, 0.0), np.where(moving, decel, 0.0)


@dataclass
class Replanning:
    """When to plan next and what is on its way."""

    pending: tuple[float, Plan | None] | None = None  # (delivery time s, plan or None: none found)
    replan_flag: bool = False  # a trigger fired: plan at the next chance
    last_request_s: float = -math.inf  # time of the last request, s
    error_ticks: int = 0  # consecutive perception ticks with the target's prediction error too large
    target_hit_ticks: int = 0  # consecutive perception ticks the target's prediction hit the plan
    collision_predicted: bool = False  # the next request is made because the plan would collide
    pending_for_collision: bool = False  # ... and the pending one was
    next_due_s: float = 0.0  # controller mode: when the next cycle is due, s
    estimate_s: float = 0.0  # predicted planning time of the next request, s
    call_start: int = 0  # index of the first planner call of the current request


@dataclass
class CartesianMotion:
    """The Cartesian stages' controller and move: the tracker (APPROACH .. RETREAT), the TCP pose
    (4, 4) at the start of LIFT / RETREAT, and the TCP position's move in LIFT, HOLD and RETREAT."""

    tracker: Any = None
    start_pose: NDArray[np.float64] | None = None
    move: Any = None


@dataclass
class Tally:
    """What the :class:`~seqspa.framework.result.EpisodeResult` reports (see its fields)."""

    planning_times: list[float] = field(default_factory=list)  # wall time of every planner call, s
    charged_times: list[float] = field(default_factory=list)  # simulated time charged per call, s
    n_feasible: int = 0
    n_requests: int = 0
    request_times: list[float] = field(default_factory=list)  # s
    last_failure: str | None = None  # "no_ik" / "no_plan" of the last failed request
    failures: dict[str, int] = field(default_factory=lambda: {"no_ik": 0, "no_plan": 0})
    first_motion_s: float | None = None  # the first delivery, s
    close_end_s: float | None = None  # the end of gripper closing, s
    aborts: int = 0
    obstacle_aborts: int = 0
    emergency_stops: int = 0
    rejected_after_trajectory: int = 0
    evasions: int = 0
    planner_errors: int = 0  # planner calls that raised (taken as no plan)
    stale_stops: int = 0  # emergency stops because an observation went stale (also in emergency_stops)
    min_clearance: float = 0.3  # m
    first_target_contact: tuple[str, float] | None = None
    stage_times: dict[str, float] = field(default_factory=lambda: dict.fromkeys(STAGES, 0.0))


@dataclass
class LoopState:
    """The loop's whole memory (see the module docstring)."""

    command: Command
    stage: Stage = Stage.WAIT
    stage_start: float = 0.0  # when the stage began, s
    plan: Plan | None = None
    replanning: Replanning = field(default_factory=Replanning)
    cartesian: CartesianMotion = field(default_factory=CartesianMotion)
    tally: Tally = field(default_factory=Tally)
