"""An observation source from the simulated RGB-D camera: poses estimated from depth, not true ones.

:class:`DepthObservations` stands where :class:`seqspa.sim.observations.Camera` stands (the world
calls :meth:`~DepthObservations.capture` when a frame is due, the loop calls
:meth:`~DepthObservations.poll`). Each frame it renders the world (:mod:`seqspa.sim.depth_camera`),
splits the valid pixels by the segmentation mask (body ids: what an instance-segmenting detector
would hand over) and estimates every body's pose from its own points
(:class:`seqspa.perception.PoseTracker`): the target registered to its mesh, each obstacle box to a
box of its known size (an oriented box fit of known size, by the same point-to-plane ICP). A body
lost that frame (too few points, a bad fit) yields no observation: the loop sees a missing frame
(:mod:`seqspa.framework.staleness`). Found ones become :class:`~seqspa.sim.observations.Observation`
objects with the camera's latency; sizes are the known ones, as the noisy-truth camera reports them,
but for an obstacle box of a nearly square footprint (half sides within
``DepthCameraSettings.square_ambiguous_boxes_m``), reported with the square of its larger side: which
of its sides is which is not observable at the camera's noise, and the square covers both.

Out of view is not hidden: a moving box (belt, external) lost while its last estimate moved on at its
estimated velocity lies (with its model's radius) not wholly inside the image is reported at that
moved-on pose until it is seen again (``DepthCameraSettings.coast_out_of_view``). Without that, an
external box that drives out of the picture would be stale for ever, and the loop, which must not move
on a stale moving obstacle, would wait until the time limit (measured: condition 5, the soup can,
seed 0). The camera covers the belt and the arm's reach, so a box out of view is out of reach too; one
that turns back is found again when it comes back into view. A box hidden inside the view (by the arm)
is lost: the loop brakes on it as on any missing frame.

Every frame is logged (:attr:`DepthObservations.log`: truth, estimate, fit, the loop's stage) for the
error tables of :mod:`seqspa.bench.depth_perception`; the log never feeds the loop.
"""

from __future__ import annotations

import time
from collections.abc import Mapping
from dataclasses import dataclass
from functools import cache
from typing import Any

import numpy as np
from numpy.typing import NDArray

from seqspa.perception import PoseEstimatorSettings, PoseTracker, SurfaceModel
from seqspa.sim.depth_camera import DepthCamera, DepthCameraSettings
from seqspa.sim.observations import BodyState, DelayedObservations, Observation

__all__ = ["DepthObservations", "FrameRecord"]

_COASTED_KINDS = ("belt", "external")  # moving boxes, reported moved on once they leave the view


@dataclass(frozen=True)
class FrameRecord:
    """One body in one frame, for the error tables (never read by the loop).

    Attributes:
        frame: frame index; stamp_s: capture time, s; stage: the loop's stage then ("" before any).
        name, kind: the body's; true_pose: (4, 4) its true pose at capture.
        estimate: (4, 4) the estimated pose, or None (lost).
        n_points: its valid pixels; rms_m, inlier_fraction: the best fit's (nan without a fit).
    """

    frame: int
    stamp_s: float
    stage: str
    name: str
    kind: str
    true_pose: NDArray[np.float64]
    estimate: NDArray[np.float64] | None
    n_points: int
    rms_m: float
    inlier_fraction: float


@cache
def _mesh_surface(name: str, digest: str, vertices: bytes, faces: bytes) -> SurfaceModel:
    """An object's surface model (one per object and mesh, kept for the process)."""
    v = np.frombuffer(vertices, dtype=np.float64).reshape(-1, 3)
    f = np.frombuffer(faces, dtype=np.int64).reshape(-1, 3)
    return SurfaceModel.from_mesh(v, f)


class DepthObservations(DelayedObservations):
    """Poses of the target and the obstacles estimated from the world's rendered depth.

    Args:
        world: the episode's :class:`~seqspa.sim.world.World` (its client and body ids are rendered).
        settings: the camera (default: Kinect-class, :class:`DepthCameraSettings`).
        seed: depth-noise seed (the episode seed) when ``settings.seed`` is None.
        estimator: the pose estimator's settings.
    """

    def __init__(
        self,
        world: Any,
        settings: DepthCameraSettings | None = None,
        seed: int = 0,
        estimator: PoseEstimatorSettings | None = None,
    ) -> None:
        self.camera = DepthCamera(settings, seed)
        self.settings = self.camera.settings
        self._world = world
        model = world.object_model
        surface = _mesh_surface(
            model.name,
            model.digest,
            np.ascontiguousarray(model.vertices, dtype=np.float64).tobytes(),
            np.ascontiguousarray(model.faces, dtype=np.int64).tobytes(),
        )
        self._bodies = world.observed_bodies()  # name -> (body id, kind, half extents)
        self._trackers = {
            name: PoseTracker(surface if kind == "target" else SurfaceModel.box(half), estimator)
            for name, (_, kind, half) in self._bodies.items()
        }
        self._reported_half = {
            name: self._reported(kind, half) for name, (_, kind, half) in self._bodies.items()
        }
        self.symmetry = {  # the yaw symmetry of each body as reported (a squared box: 4-fold)
            name: 4
            if not np.array_equal(self._reported_half[name], half)
            else self._trackers[name].model.symmetry
            for name, (_, _, half) in self._bodies.items()
        }
        self._eye = np.asarray(self.settings.eye, dtype=np.float64)
        self._frame = 0
        self._stage = ""
        super().__init__()
        self.log: list[FrameRecord] = []
        self.coasted = 0  # observations of boxes moved on out of view so far
        self.render_s = 0.0  # wall time spent rendering so far, s (measured, never decides anything)
        self.estimate_s = 0.0  # wall time spent estimating poses so far, s (likewise)

    @property
    def next_capture_s(self) -> float:
        """Nominal time of the next frame, s."""
        return self._frame / self.settings.rate_hz

    def note_stage(self, stage: str, t: float) -> None:
        """The loop enters ``stage`` at t (s) (logged with the frames; never changes the estimates)."""
        self._stage = str(stage)

    def capture(self, t: float, states: Mapping[str, BodyState]) -> None:
        """Render frame k at time t (s) and estimate every body; ``states`` (the truth) is only logged."""
        started = time.perf_counter()
        frame = self.camera.render(self._world.client, self._frame, t)
        rendered = time.perf_counter()
        self.render_s += rendered - started
        points, ids = frame.points([body for body, _, _ in self._bodies.values()])
        for name in sorted(self._bodies):
            body, kind, half = self._bodies[name]
            body_points = points[ids == body]
            noise = 0.0
            if len(body_points):
                noise = self.settings.depth_error_m(
                    float(np.median(np.linalg.norm(body_points - self._eye, axis=1)))
                )
            estimate = self._trackers[name].update(body_points, t, self._eye, noise)
            fit = None if estimate is None else estimate.fit
            state = states.get(name)
            true_pose = np.eye(4)
            if state is not None:
                true_pose[:3, :3], true_pose[:3, 3] = state.rotation, state.position
            self.log.append(
                FrameRecord(
                    self._frame,
                    float(t),
                    self._stage,
                    name,
                    kind,
                    true_pose,
                    None if estimate is None else estimate.pose.copy(),
                    len(body_points),
                    float("nan") if fit is None else fit.rms_m,
                    float("nan") if fit is None else fit.inlier_fraction,
                )
            )
            pose = None if estimate is None else estimate.pose
            if pose is None and kind in _COASTED_KINDS and self.settings.coast_out_of_view:
                pose = self._coasted(name, t)
            if pose is None:
                continue
            self._pending.append(
                Observation(
                    name=name,
                    kind=kind,
                    frame=self._frame,
                    stamp_s=float(t),
                    available_s=float(t) + self.settings.latency_s,
                    position=pose[:3, 3].copy(),
                    rotation=pose[:3, :3].copy(),
                    half_extents=self._reported_half[name].copy(),
                )
            )
        self._frame += 1
        self.estimate_s += time.perf_counter() - rendered

    def _reported(self, kind: str, half: NDArray[np.float64]) -> NDArray[np.float64]:
        """The half sizes (3,) m an obstacle box is reported with: its own, or a square footprint of
        its larger side when the two differ by less than ``square_ambiguous_boxes_m``."""
        half = np.asarray(half, dtype=np.float64)
        if kind == "target" or abs(half[0] - half[1]) >= self.settings.square_ambiguous_boxes_m:
            return half.copy()
        side = max(half[0], half[1])
        return np.array([side, side, half[2]])

    @property
    def trackers(self) -> dict[str, PoseTracker]:
        """name -> the body's pose tracker (its surface model, last estimate, lost frames)."""
        return dict(self._trackers)

    @property
    def frames(self) -> int:
        """Frames captured so far."""
        return self._frame

    def _coasted(self, name: str, t: float) -> NDArray[np.float64] | None:
        """A lost moving box's last estimate moved on at its estimated velocity to t (s), when that
        puts it (a ball of its model's radius) not wholly in the image: it is leaving or has left the
        view, not hidden in it; None otherwise."""
        tracker = self._trackers[name]
        last = tracker.last
        if last is None:
            return None
        pose = last.pose.copy()
        pose[:3, 3] += tracker.velocity * (t - last.stamp_s)
        if self.settings.in_view(pose[:3, 3], tracker.model.radius_m):
            return None
        self.coasted += 1
        return pose
