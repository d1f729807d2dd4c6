"""The optional full trace of one episode: what happened, sampled at a fixed rate, replayable.

Pass an :class:`EpisodeTrace` to :func:`seqspa.framework.run_episode`; the loop calls
:meth:`EpisodeTrace.record` after every physics step and the trace keeps a sample every
``1 / rate_hz`` s of simulated time: the stage, the measured and commanded joints, the TCP, the
target's true and predicted positions and every obstacle's true position. Each delivered plan is kept
as a :class:`PlanRecord` (its trajectory sampled at the same rate and the target path it was planned
for). With ``frame_size`` set, a headless camera picture of the world is taken at ``frame_rate_hz``
(pybullet's CPU TinyRenderer), for the demo's animation.

Samples are plain numbers, so :meth:`EpisodeTrace.to_dict` is JSON-ready and a trace can be replayed
(robot joints and body positions over time) without the simulator. With ``record_inputs`` the trace
also keeps everything the loop read from the world (``inputs``, a
:class:`~seqspa.framework.replay.LoopInputs`), from which :func:`~seqspa.framework.replay.replay_episode`
runs the loop again without the simulator.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from seqspa.se3 import quaternion_xyzw

__all__ = ["EpisodeTrace", "PlanRecord", "TraceSample"]


@dataclass(frozen=True)
class TraceSample:
    """The world and the loop at one instant (SI units, world frame).

    Attributes:
        t: simulated time, s.
        stage: the execution stage (:data:`seqspa.framework.stage.STAGES`).
        q: (6,) measured arm joints, rad.  q_cmd: (6,) commanded joints, rad.
        tcp: (3,) TCP position, m.
        target: (3,) the target's true position, m.
        target_predicted: (3,) where the loop believes the target is at t (its prediction or latest
            observation moved on), m; None before the first observation.
        obstacles: name -> (3,) true box-centre position, m.
        target_xyzw: (4,) the target's true orientation, quaternion (x, y, z, w); None in traces
            made before it was recorded.
        obstacles_xyzw: name -> (4,) each obstacle's true orientation, quaternion (x, y, z, w).
        gripper_opening_m: the distance between the fingers' zero positions, m (0 closed, 0.085
            open); None in traces made before it was recorded.
    """

    t: float
    stage: str
    q: NDArray[np.float64]
    q_cmd: NDArray[np.float64]
    tcp: NDArray[np.float64]
    target: NDArray[np.float64]
    target_predicted: NDArray[np.float64] | None
    obstacles: dict[str, NDArray[np.float64]]
    target_xyzw: NDArray[np.float64] | None = None
    obstacles_xyzw: dict[str, NDArray[np.float64]] = field(default_factory=dict)
    gripper_opening_m: float | None = None


@dataclass(frozen=True)
class PlanRecord:
    """One delivered plan.

    Attributes:
        delivered_s: when the arm started following it, s.
        pregrasp_index: the chosen pregrasp (index into the object's pregrasps).
        times_s: (k,) sample times of the trajectory, s.  q: (k, 6) its joints there, rad.
        predicted_target: (k, 3) the target path the plan was made for, at times_s, m.
        trajectory_type: the trajectory's class (``Trajectory``: seqspa's B-spline;
            ``PathTrajectory``: the OMPL + toppra baseline).
    """

    delivered_s: float
    pregrasp_index: int
    times_s: NDArray[np.float64]
    q: NDArray[np.float64]
    predicted_target: NDArray[np.float64]
    trajectory_type: str = "Trajectory"


@dataclass
class EpisodeTrace:
    """A recorder for :func:`~seqspa.framework.run_episode` (see the module docstring).

    Args:
        rate_hz: sample rate of :attr:`samples` and of the plans' trajectories, Hz.
        frame_size: (width, height) of camera pictures in pixels, or None for no pictures.
        frame_rate_hz: picture rate, Hz.
        eye, look_at: camera position and look-at point, m, world frame.
        record_inputs: also record the loop's inputs into :attr:`inputs` (for a replay).
    """

    rate_hz: float = 30.0
    frame_size: tuple[int, int] | None = None
    frame_rate_hz: float = 10.0
    eye: tuple[float, float, float] = (0.15, 1.75, 1.05)
    look_at: tuple[float, float, float] = (-0.15, 0.3, 0.15)
    record_inputs: bool = False
    inputs: Any = None  # a LoopInputs, filled by run_episode when record_inputs
    samples: list[TraceSample] = field(default_factory=list)
    plans: list[PlanRecord] = field(default_factory=list)
    frames: list[NDArray[np.uint8]] = field(default_factory=list)
    frame_times_s: list[float] = field(default_factory=list)
    _next_sample_s: float = 0.0
    _next_frame_s: float = 0.0
    _last_plan: Any = None

    def __post_init__(self) -> None:
        if not self.rate_hz > 0.0 or not self.frame_rate_hz > 0.0:
            raise ValueError("EpisodeTrace rates must be > 0 Hz")
        if self.frame_size is not None and (min(self.frame_size) < 16 or max(self.frame_size) > 4096):
            raise ValueError(f"EpisodeTrace.frame_size must be 16..4096 pixels, got {self.frame_size}")

    def record(self, loop: Any, t: float) -> None:
        """Called by the episode loop after the step at t (s); samples when due."""
        if loop.plan is not None and loop.plan is not self._last_plan:
            self._last_plan = loop.plan
            if loop.plan.trajectory is not None:  # reactive baselines have goals, not trajectories
                self.plans.append(self._plan_record(loop.plan, t))
        if t >= self._next_sample_s - 1e-9:
            self._next_sample_s = t + 1.0 / self.rate_hz
            self.samples.append(self._sample(loop, t))
        if self.frame_size is not None and t >= self._next_frame_s - 1e-9:
            from seqspa.sim.render import render_view

            self._next_frame_s = t + 1.0 / self.frame_rate_hz
            self.frames.append(render_view(loop.world.client, self.frame_size, self.eye, self.look_at))
            self.frame_times_s.append(t)

    def _plan_record(self, plan: Any, t: float) -> PlanRecord:
        trajectory = plan.trajectory
        times = np.arange(
            max(t, trajectory.t_end - trajectory.duration), trajectory.t_end, 1.0 / self.rate_hz
        )
        times = np.append(times, trajectory.t_end)
        q = np.array([trajectory.sample(float(s))[0] for s in times])
        predicted = np.asarray(plan.target_motion.position(times), dtype=np.float64).reshape(-1, 3)
        return PlanRecord(t, int(plan.pregrasp_index), times, q, predicted, type(trajectory).__name__)

    def _sample(self, loop: Any, t: float) -> TraceSample:
        world, perception = loop.world, loop.perception
        q, _ = world.arm_state()
        predicted = None
        if "target" in perception.latest:
            predicted = np.asarray(perception.target_pose(t)[:3, 3], dtype=np.float64)
        states = world.true_states()
        opening = getattr(world, "gripper_opening", None)  # (robot interfaces without fingers: None)
        return TraceSample(
            t=t,
            stage=loop.stage,
            q=q,
            q_cmd=np.asarray(loop.q_cmd, dtype=np.float64).copy(),
            tcp=world.tcp_pose()[:3, 3].copy(),
            target=states["target"].position.copy(),
            target_predicted=predicted,
            obstacles={name: s.position.copy() for name, s in states.items() if name != "target"},
            target_xyzw=np.array(quaternion_xyzw(states["target"].rotation)),
            obstacles_xyzw={
                name: np.array(quaternion_xyzw(s.rotation)) for name, s in states.items() if name != "target"
            },
            gripper_opening_m=None if opening is None else float(opening()),
        )

    def times(self) -> NDArray[np.float64]:
        """(n,) sample times, s."""
        return np.array([s.t for s in self.samples])

    def joints(self) -> NDArray[np.float64]:
        """(n, 6) measured joints at the sample times, rad."""
        return np.array([s.q for s in self.samples]).reshape(-1, 6)

    def to_dict(self) -> dict[str, Any]:
        """A JSON-ready dict of the samples and plans (pictures are left out)."""

        def vec(a: NDArray[np.float64] | None) -> list[float] | None:
            return None if a is None else [float(x) for x in np.ravel(a)]

        return {
            "rate_hz": self.rate_hz,
            "samples": [
                {
                    "t": s.t,
                    "stage": s.stage,
                    "q": vec(s.q),
                    "q_cmd": vec(s.q_cmd),
                    "tcp": vec(s.tcp),
                    "target": vec(s.target),
                    "target_predicted": vec(s.target_predicted),
                    "obstacles": {k: vec(v) for k, v in s.obstacles.items()},
                    "target_xyzw": vec(s.target_xyzw),
                    "obstacles_xyzw": {k: vec(v) for k, v in s.obstacles_xyzw.items()},
                    "gripper_opening_m": s.gripper_opening_m,
                }
                for s in self.samples
            ],
            "plans": [
                {
                    "delivered_s": p.delivered_s,
                    "pregrasp_index": p.pregrasp_index,
                    "times_s": vec(p.times_s),
                    "q": [vec(row) for row in p.q],
                    "predicted_target": [vec(row) for row in p.predicted_target],
                    "trajectory_type": p.trajectory_type,
                }
                for p in self.plans
            ],
        }

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> EpisodeTrace:
        """The trace of a :meth:`to_dict` dict (samples and plans; no pictures, no loop inputs).

        Raises:
            ValueError: a missing field or one of the wrong shape, naming it (``samples[3].q``).
        """
        trace = cls(rate_hz=float(_field(data, "rate_hz", "trace")))
        for i, row in enumerate(_field(data, "samples", "trace")):
            where = f"samples[{i}]"
            predicted = _field(row, "target_predicted", where)
            xyzw = row.get("target_xyzw")
            opening = row.get("gripper_opening_m")
            trace.samples.append(
                TraceSample(
                    t=float(_field(row, "t", where)),
                    stage=str(_field(row, "stage", where)),
                    q=_array(_field(row, "q", where), (6,), f"{where}.q"),
                    q_cmd=_array(_field(row, "q_cmd", where), (6,), f"{where}.q_cmd"),
                    tcp=_array(_field(row, "tcp", where), (3,), f"{where}.tcp"),
                    target=_array(_field(row, "target", where), (3,), f"{where}.target"),
                    target_predicted=None
                    if predicted is None
                    else _array(predicted, (3,), f"{where}.target_predicted"),
                    obstacles={
                        k: _array(v, (3,), f"{where}.obstacles.{k}")
                        for k, v in _field(row, "obstacles", where).items()
                    },
                    target_xyzw=None if xyzw is None else _array(xyzw, (4,), f"{where}.target_xyzw"),
                    obstacles_xyzw={
                        k: _array(v, (4,), f"{where}.obstacles_xyzw.{k}")
                        for k, v in row.get("obstacles_xyzw", {}).items()
                    },
                    gripper_opening_m=None if opening is None else float(opening),
                )
            )
        for i, row in enumerate(_field(data, "plans", "trace")):
            where = f"plans[{i}]"
            times = _array(_field(row, "times_s", where), (-1,), f"{where}.times_s")
            trace.plans.append(
                PlanRecord(
                    delivered_s=float(_field(row, "delivered_s", where)),
                    pregrasp_index=int(_field(row, "pregrasp_index", where)),
                    times_s=times,
                    q=_array(_field(row, "q", where), (len(times), 6), f"{where}.q"),
                    predicted_target=_array(
                        _field(row, "predicted_target", where), (len(times), 3), f"{where}.predicted_target"
                    ),
                    trajectory_type=str(row.get("trajectory_type", "Trajectory")),
                )
            )
        return trace


def _field(row: Any, key: str, where: str) -> Any:
    """``row[key]``, or a ValueError naming ``where.key`` when row is no dict or lacks it."""
    if not isinstance(row, dict) or key not in row:
        raise ValueError(f"trace: {where}.{key} is missing")
    return row[key]


def _array(value: Any, shape: tuple[int, ...], where: str) -> NDArray[np.float64]:
    """value as a float array of ``shape`` (-1: any length), or a ValueError naming ``where``."""
    try:
        array = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise ValueError(f"trace: {where} is not an array of numbers") from None
    if array.ndim != len(shape) or any(n not in (-1, m) for n, m in zip(shape, array.shape, strict=True)):
        raise ValueError(f"trace: {where} has shape {array.shape}, expected {shape}")
    return array
