"""A body's pose, frame after frame, from its segmented depth points (:class:`PoseTracker`).

Each frame the body's points are registered to its surface model (:func:`seqspa.perception.icp.register`,
point-to-plane, four degrees of freedom):

- **seeded** by the previous estimate moved on at the estimated velocity (low-passed finite
  differences) while the body was found within ``reacquire_after_s``;
- otherwise (the first frame, after a long loss, or when the seeded fit fails) from **hypotheses**:
  the points' centroid pushed away from the camera by the model's half depth, at the centroid's height
  and with the model's top at the highest point, at ``yaw_hypotheses`` yaws spread over the shape's
  symmetry period (a cylinder: one), the best fit kept.

The body is **lost** that frame (no estimate) when it has fewer than ``min_points`` points (occluded by
the gripper or arm, out of view), the best fit is bad (an inlier share below ``min_inlier_fraction``
or a residual above ``max_rms_m``), or a seeded fit turned faster than ``max_yaw_rate_radps`` from its
seed: with part of a box hidden, point-to-plane ICP can slide its yaw to another good fit of the
visible faces (a sugar box turned 57 deg in one frame, then was tracked 85 deg off, and the grasp
missed); the next frame is seeded from the last estimate again. The tilt of the estimate is the seed's
(upright by default: ``initial_rotation``).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from seqspa.perception.icp import IcpFit, IcpSettings, register
from seqspa.perception.surface_model import SurfaceModel

__all__ = ["PoseEstimate", "PoseEstimatorSettings", "PoseTracker"]


@dataclass(frozen=True)
class PoseEstimatorSettings:
    """When a fit counts, how a body is found again (units on every field)."""

    min_points: int = 40  # fewer valid points than this: lost (occluded or out of view)
    min_inlier_fraction: float = 0.7  # a fit with fewer points near the model: lost (0..1)
    max_rms_m: float = 0.006  # a fit with a larger point-to-plane residual: lost, m
    max_points: int = 600  # at most this many points (an evenly strided subset) are registered
    yaw_hypotheses: int = 8  # initial yaws tried over the shape's symmetry period (first frame)
    reacquire_after_s: float = 0.5  # lost this long: start again from hypotheses, s
    max_yaw_rate_radps: float = 3.0  # a seeded fit turning faster than this from its seed: lost, rad/s
    velocity_smoothing: float = 0.5  # weight of the newest finite-difference velocity (0..1]
    icp: IcpSettings = field(default_factory=IcpSettings)  # the registration

    def __post_init__(self) -> None:
        if not (self.min_points >= 4 and self.max_points >= self.min_points and self.yaw_hypotheses >= 1):
            raise ValueError(
                "PoseEstimatorSettings: min_points must be >= 4, max_points >= min_points, "
                f"yaw_hypotheses >= 1; got {self.min_points}, {self.max_points}, {self.yaw_hypotheses}"
            )
        if not 0.0 <= self.min_inlier_fraction <= 1.0:
            raise ValueError("PoseEstimatorSettings.min_inlier_fraction must be in [0, 1]")
        if not (math.isfinite(self.max_rms_m) and self.max_rms_m > 0.0):
            raise ValueError("PoseEstimatorSettings.max_rms_m must be finite and > 0")
        if not self.max_yaw_rate_radps > 0.0:
            raise ValueError("PoseEstimatorSettings.max_yaw_rate_radps must be > 0")
        if not self.reacquire_after_s >= 0.0:
            raise ValueError("PoseEstimatorSettings.reacquire_after_s must be >= 0")
        if not 0.0 < self.velocity_smoothing <= 1.0:
            raise ValueError("PoseEstimatorSettings.velocity_smoothing must be in (0, 1]")


@dataclass(frozen=True)
class PoseEstimate:
    """One frame's estimate of one body.

    Attributes:
        pose: (4, 4) world_T_body.  stamp_s: the frame's capture time, s.
        fit: the registration's quality (:class:`~seqspa.perception.icp.IcpFit`).
        seeded: whether it was seeded by the previous estimate (False: from hypotheses).
    """

    pose: NDArray[np.float64]
    stamp_s: float
    fit: IcpFit
    seeded: bool


def _rot_z(angle: float) -> NDArray[np.float64]:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


class PoseTracker:
    """Tracks one body from its depth points.

    Args:
        model: the body's surface (in its own frame).
        settings: the estimator.
        initial_rotation: (3, 3) the tilt hypotheses start from (identity: upright).
    """

    def __init__(
        self,
        model: SurfaceModel,
        settings: PoseEstimatorSettings | None = None,
        initial_rotation: ArrayLike | None = None,
    ) -> None:
        self.model = model
        self.settings = settings or PoseEstimatorSettings()
        self.initial_rotation = np.eye(3) if initial_rotation is None else np.asarray(initial_rotation, float)
        self.last: PoseEstimate | None = None
        self.velocity = np.zeros(3)  # m/s
        self.yaw_rate = 0.0  # rad/s
        self.lost_frames = 0  # frames lost in a row

    @staticmethod
    def _good(fit: IcpFit, s: PoseEstimatorSettings) -> bool:
        return fit.inlier_fraction >= s.min_inlier_fraction and fit.rms_m <= s.max_rms_m

    def update(
        self, points: ArrayLike, stamp_s: float, view_point: ArrayLike, noise_m: float = 0.0
    ) -> PoseEstimate | None:
        """The estimate from this frame's points (n, 3) m captured at stamp_s (s) by a camera at
        view_point (3,) m whose depth noise there is noise_m (m, standard deviation); None when the
        body is lost this frame.

        The gates scale with the noise: the inlier distance and the fine gate are at least 3
        noise_m, the largest residual accepted at least 1.5 noise_m (a far body's points scatter
        more; a near one keeps the settings' values)."""
        s = self.settings
        if noise_m > 0.0:
            icp = dataclasses.replace(
                s.icp,
                inlier_m=max(s.icp.inlier_m, 3.0 * noise_m),
                fine_gate_m=max(s.icp.fine_gate_m, 3.0 * noise_m),
                coarse_gate_m=max(s.icp.coarse_gate_m, 3.0 * noise_m),
                huber_m=max(s.icp.huber_m, noise_m),
            )
            s = dataclasses.replace(s, icp=icp, max_rms_m=max(s.max_rms_m, 1.5 * noise_m))
        p = np.asarray(points, dtype=np.float64).reshape(-1, 3)
        if len(p) < s.min_points:
            self.lost_frames += 1
            return None
        if len(p) > s.max_points:
            p = p[:: int(math.ceil(len(p) / s.max_points))]
        eye = np.asarray(view_point, dtype=np.float64).reshape(3)
        best: IcpFit | None = None
        seeded = False
        last = self.last
        if last is not None and stamp_s - last.stamp_s <= s.reacquire_after_s:
            dt = stamp_s - last.stamp_s
            seed = last.pose.copy()
            seed[:3, 3] += self.velocity * dt
            seed[:3, :3] = _rot_z(self.yaw_rate * dt) @ seed[:3, :3]
            best = register(p, self.model, seed, eye, s.icp)
            seeded = self._good(best, s)
            if seeded and abs(_turn(best.pose, seed)) > s.max_yaw_rate_radps * max(dt, 1e-3):
                self.lost_frames += 1  # implausibly fast: slid to another fit of the visible faces
                return None
        if not seeded:
            for fit in self._hypotheses(p, eye, s):
                if best is None or _score(fit) > _score(best):
                    best = fit
        assert best is not None
        if not self._good(best, s):
            self.lost_frames += 1
            return None
        return self._accept(PoseEstimate(best.pose, float(stamp_s), best, seeded))

    def _hypotheses(
        self, p: NDArray[np.float64], eye: NDArray[np.float64], s: PoseEstimatorSettings
    ) -> list[IcpFit]:
        """Fits from the points' centroid pushed back from the camera, at its height and at the
        height that puts the model's top at the highest point (a tall box seen over an occluder shows
        its top only), each at yaws over the symmetry period."""
        centroid = p.mean(axis=0)
        away = centroid - eye
        away[2] = 0.0
        norm = float(np.linalg.norm(away))
        if norm > 1e-9:
            centroid = centroid + away / norm * 0.5 * float(np.median(np.abs(self.model.points[:, :2])))
        top = float(np.max(p[:, 2]) - np.max(self.model.points @ self.initial_rotation.T[:, 2]))
        symmetry = self.model.symmetry
        count = 1 if symmetry == 0 else s.yaw_hypotheses
        period = 2.0 * math.pi / max(1, symmetry)
        fits = []
        for height in (float(centroid[2]), top):
            for k in range(count):
                seed = np.eye(4)
                seed[:3, :3] = _rot_z(period * k / count) @ self.initial_rotation
                seed[:3, 3] = [centroid[0], centroid[1], height]
                fits.append(register(p, self.model, seed, eye, s.icp))
            if abs(top - float(centroid[2])) < 0.5 * s.icp.coarse_gate_m:
                break  # the same start
        return fits

    def _accept(self, estimate: PoseEstimate) -> PoseEstimate:
        last, a = self.last, self.settings.velocity_smoothing
        if last is not None and estimate.seeded:
            dt = estimate.stamp_s - last.stamp_s
            if dt > 0.0:
                v = (estimate.pose[:3, 3] - last.pose[:3, 3]) / dt
                v[2] = 0.0
                self.velocity = a * v + (1.0 - a) * self.velocity
                turn = _turn(estimate.pose, last.pose)
                self.yaw_rate = a * turn / dt + (1.0 - a) * self.yaw_rate
        else:
            self.velocity, self.yaw_rate = np.zeros(3), 0.0
        self.last, self.lost_frames = estimate, 0
        return estimate


def _yaw(pose: NDArray[np.float64]) -> float:
    return math.atan2(float(pose[1, 0]), float(pose[0, 0]))


def _turn(pose: NDArray[np.float64], seed: NDArray[np.float64]) -> float:
    """The yaw (rad, in [-pi, pi)) by which pose is turned from seed."""
    return (_yaw(pose) - _yaw(seed) + math.pi) % (2.0 * math.pi) - math.pi


def _score(fit: IcpFit) -> float:
    """Higher is better: the smaller truncated mean square residual (:attr:`IcpFit.cost_m2`)."""
    return -fit.cost_m2
