"""What the loop knows about the world: the camera's observations and the predictions made from them.

One predictor per moving body (the target, belt and external boxes): a
:class:`~seqspa.prediction.BezierPredictor`, or a :class:`~seqspa.prediction.MultiModelPredictor` with
``predictor="multi_model"`` (:data:`PREDICTORS`; :data:`DEFAULT_PREDICTOR` is the loop's default);
static boxes at their latest observed pose. What the planner is given for the target depends on the
method's ``prediction`` (:data:`PREDICTIONS`):

- ``"bezier"``: the Bezier prediction (METHOD 6), also for the moving obstacles;
- ``"constant_velocity"``: the latest observation moved on at its low-passed finite-difference
  velocity (a constant-velocity predictor; obstacles static);
- ``"none"``: the paper's *no prediction* (METHOD 7.3's static case, 10.2): the target at rest at its
  latest observed pose, obstacles static.

The Cartesian stages and the reactive baselines track :meth:`Perception.tracked_pose`: without Bezier
prediction that is the latest observation moved on at its finite-difference velocity (METHOD 11.2),
whatever the planner was given.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from seqspa.prediction.observations import ObservationGate, ObservationGateSettings
from seqspa.se3 import rot_z, yaw_of

__all__ = [
    "DEFAULT_PREDICTOR",
    "PREDICTIONS",
    "PREDICTORS",
    "Perception",
    "predicted_pose",
    "predicted_poses",
]

PREDICTIONS = ("bezier", "constant_velocity", "none")
"""The target models a method can plan to (see the module docstring)."""

PREDICTORS = ("bezier", "multi_model")
"""The predictors behind ``prediction="bezier"``: the Bezier QP predictor (METHOD 6) or the
multi-model predictor (issue 19: online selection among Bezier, a segmented line and two turn models)."""

DEFAULT_PREDICTOR = "multi_model"
"""The loop's predictor (``MethodConfig.predictor``'s default). [R] "multi_model" since issue 19: on
seed 1 (conditions 1-7, 4 trials per object, deterministic) 139 / 140 like "bezier", with shorter grasps
(condition 7 4.32 vs 4.73 s); reported on seed 31 (conditions 4, 5, 7, 10 per object): 148 vs 149 of
150, condition 7 50 / 50 in 4.29 vs 4.78 s."""


def predicted_poses(motion, observed_rotation: NDArray[np.float64], times) -> NDArray[np.float64]:
    """A body's poses (k, 4, 4) at times (k,) s: the Motion's position and yaw (the observed yaw when
    it has none), with the tilt of the observed rotation (3, 3) kept."""
    ts = np.atleast_1d(np.asarray(times, dtype=np.float64))
    observed_yaw = yaw_of(observed_rotation)
    tilt = rot_z(-observed_yaw) @ observed_rotation
    yaw = motion.yaw(ts) if motion.yaw_ref is not None else np.full(ts.shape, observed_yaw)
    c, s = np.cos(yaw), np.sin(yaw)
    yaw_rotations = np.zeros((len(ts), 3, 3))
    yaw_rotations[:, 0, 0], yaw_rotations[:, 0, 1], yaw_rotations[:, 2, 2] = c, -s, 1.0
    yaw_rotations[:, 1, 0], yaw_rotations[:, 1, 1] = s, c
    poses = np.zeros((len(ts), 4, 4))
    poses[:, :3, :3] = yaw_rotations @ tilt
    poses[:, :3, 3] = np.asarray(motion.position(ts)).reshape(-1, 3)
    poses[:, 3, 3] = 1.0
    return poses


def predicted_pose(motion, observed_rotation: NDArray[np.float64], t: float) -> NDArray[np.float64]:
    """A body's pose (4, 4) at t (s) (:func:`predicted_poses` at one time)."""
    return predicted_poses(motion, observed_rotation, [float(t)])[0]


def planning_motion(motion, min_observations: int, min_yaw_rate_radps: float):
    """The target's motion as the planner is given it: its yaw rate kept only when fitted to at least
    ``min_observations`` observations and at least ``min_yaw_rate_radps`` (rad/s) in size; else 0, the
    rotation held (a noisy rate times a meeting seconds ahead would turn every pregrasp)."""
    if motion.yaw_ref is None or motion.yaw_rate == 0.0:
        return motion
    if motion.n_observations >= min_observations and abs(motion.yaw_rate) >= min_yaw_rate_radps:
        return motion
    return dataclasses.replace(motion, yaw_rate=0.0)


class Perception:
    """Predictors fed by the camera: the target and every moving obstacle; static boxes as observed."""

    def __init__(self, prediction: str = "bezier", predictor: str = DEFAULT_PREDICTOR) -> None:
        from seqspa import prediction as pred

        if prediction not in PREDICTIONS:
            raise ValueError(f"Perception prediction must be one of {PREDICTIONS}, got {prediction!r}")
        if predictor not in PREDICTORS:
            raise ValueError(f"Perception predictor must be one of {PREDICTORS}, got {predictor!r}")
        self._make: Any = pred.BezierPredictor if predictor == "bezier" else pred.MultiModelPredictor
        self._update_all: Any = (
            pred.update_bezier_predictors if predictor == "bezier" else pred.update_multi_model_predictors
        )
        self.prediction = prediction
        self.predictor = predictor
        self.predictors: dict[str, Any] = {}
        self.latest: dict[str, Any] = {}  # name -> newest Observation
        self.previous: dict[str, Any] = {}  # name -> the one before
        self.velocity: dict[str, NDArray[np.float64]] = {}  # low-passed finite-difference velocity, m/s
        self.gates: dict[str, Any] = {}  # name -> its ObservationGate (jumps, repeated stamps)
        self.rejected = 0  # observations the gates kept out

    def update(self, observations: Sequence[Any]) -> list:
        """Feed new observations; returns the target's (stamp, position) pairs among them."""
        target_updates = []
        moving: list[tuple[Any, Any]] = []  # (predictor, observation) of the moving bodies
        for obs in observations:
            if not self._passes_gate(obs):
                continue
            if obs.name in self.latest:
                prev = self.previous[obs.name] = self.latest[obs.name]
                dt = obs.stamp_s - prev.stamp_s
                if dt > 0.0:
                    v = (obs.position - prev.position) / dt
                    v[2] = 0.0
                    old = self.velocity.get(obs.name)
                    self.velocity[obs.name] = v if old is None else 0.5 * v + 0.5 * old
            self.latest[obs.name] = obs
            if obs.kind in ("target", "belt", "external"):
                predictor = self.predictors.get(obs.name)
                if predictor is None:
                    predictor = self.predictors[obs.name] = self._make()
                moving.append((predictor, obs))
            if obs.name == "target":
                target_updates.append((obs.stamp_s, obs.position))
        if moving:  # every moving body's predictor in one C++ call
            self._update_all(
                [predictor for predictor, _ in moving],
                [obs.stamp_s for _, obs in moving],
                [obs.position for _, obs in moving],
                [yaw_of(obs.rotation) for _, obs in moving],
            )
        return target_updates

    def _passes_gate(self, obs: Any) -> bool:
        """Whether an observation enters: not a jump faster than the gate's outlier speed from the
        body's last accepted one (unless several in a row: the body moved), not a repeated stamp.
        Static boxes are taken as last observed, so without it one far-off frame would move a box
        the planner avoids."""
        gate = self.gates.get(obs.name)
        if gate is None:
            gate = self.gates[obs.name] = ObservationGate(ObservationGateSettings())
        rejected, _ = gate.check(obs.stamp_s, np.asarray(obs.position, dtype=np.float64), 0.0, False)
        self.rejected += rejected is not None
        return rejected is None

    @property
    def use_prediction(self) -> bool:
        """Whether the Bezier predictors feed the plans (``prediction == "bezier"``)."""
        return self.prediction == "bezier"

    def motion(self, name: str, t: float):
        """The body's Motion for planning: its Bezier prediction, the target moved on at constant
        velocity, a moving box not predicted (yet, or again) moved on at its measured velocity, or
        (no prediction, static boxes, the target not predicted yet) at rest where last seen."""
        from seqspa.prediction import Motion

        obs = self.latest[name]
        predictor = self.predictors.get(name)
        if self.use_prediction and predictor is not None and predictor.motion is not None:
            return predictor.motion
        if self.prediction == "constant_velocity" and name == "target":
            return self._moved_on(name)
        if self.use_prediction and obs.kind in ("belt", "external"):
            # a moving box whose predictor (re)starts, after a gap in its frames: moved on at its
            # measured velocity, not at rest where last seen (it would drive into a resting arm)
            return self._moved_on(name)
        # "none" (METHOD 7.3's static case): zero velocity, so the planner's end velocity is zero too
        return Motion.static(obs.position, obs.stamp_s, yaw=yaw_of(obs.rotation))

    def _moved_on(self, name: str):
        """The latest observation moved on at the measured (finite-difference, low-passed) velocity;
        at rest before a second observation. The planner takes its end velocity from the Motion, so
        the pose moves on at that velocity too."""
        from seqspa.prediction import Motion

        obs = self.latest[name]
        velocity = self.velocity.get(name)
        if velocity is None:
            return Motion.static(obs.position, obs.stamp_s, yaw=yaw_of(obs.rotation))
        horizon = 2.0
        points = np.array([obs.position, obs.position + velocity * horizon])
        return Motion(
            points,
            obs.stamp_s,
            horizon,
            obs.stamp_s,
            yaw_ref=yaw_of(obs.rotation),
            source="constant_velocity",
        )

    def target_ready(self) -> bool:
        if "target" not in self.latest:
            return False
        if not self.use_prediction:
            return True
        predictor = self.predictors.get("target")
        return predictor is not None and predictor.motion is not None

    def target_pose(self, t: float) -> NDArray[np.float64]:
        """X_O(t) (4, 4) as planned to: :meth:`motion`'s position and yaw (upright tilt from the latest
        observation)."""
        return predicted_pose(self.motion("target", t), self.latest["target"].rotation, t)

    def meeting_velocity(self) -> NDArray[np.float64] | None:
        """The velocity (3,) m/s the planner meets the target with in place of its Motion's: with
        ``prediction == "none"`` (METHOD 7.3: the target at rest at its current pose, met with its
        measured velocity) the low-passed finite-difference velocity (zero before a second
        observation); None otherwise (the Motion's own)."""
        if self.prediction != "none":
            return None
        velocity = self.velocity.get("target")
        return np.zeros(3) if velocity is None else np.array(velocity, dtype=np.float64)

    def tracked_pose(self, t: float) -> NDArray[np.float64]:
        """X_O(t) (4, 4) as the Cartesian stages and reactive baselines follow it (METHOD 11.2): the
        Bezier prediction, else the latest observation moved on at its finite-difference velocity."""
        motion = self.motion("target", t) if self.use_prediction else self._moved_on("target")
        return predicted_pose(motion, self.latest["target"].rotation, t)

    def target_poses(self, times) -> NDArray[np.float64]:
        """X_O (k, 4, 4) at times (k,) s: :meth:`target_pose` at many times at once."""
        ts = np.atleast_1d(np.asarray(times, dtype=np.float64))
        return predicted_poses(self.motion("target", float(ts[0])), self.latest["target"].rotation, ts)

    def target_twist(self, t: float) -> NDArray[np.float64]:
        """(v; w) (6,) of :meth:`tracked_pose` at t: m/s, rad/s (no Bezier prediction: the
        finite-difference velocity)."""
        twist = np.zeros(6)
        if self.use_prediction:
            motion = self.motion("target", t)
            twist[:3] = motion.velocity(t)
            twist[5] = motion.yaw_rate
        elif "target" in self.velocity:
            twist[:3] = self.velocity["target"]
        return twist

    def obstacles(self, t: float, kinds: tuple[str, ...] = ("static", "belt", "external")):
        """(name, kind, half_extents, rotation, Motion) of every observed obstacle box."""
        from seqspa.prediction import Motion

        out = []
        for name, obs in sorted(self.latest.items()):
            if obs.kind not in kinds or obs.kind == "target":
                continue
            motion = (
                Motion.static(obs.position, obs.stamp_s) if obs.kind == "static" else self.motion(name, t)
            )
            out.append((name, obs.kind, obs.half_extents, obs.rotation, motion))
        return out
