"""A simulated RGB-D camera: pybullet's CPU renderer, pinhole intrinsics, a Kinect-like depth noise.

:class:`DepthCamera` renders one frame of a pybullet client (:meth:`DepthCamera.render`: depth in m
and the segmentation mask, as a detector's instance masks would give) and back-projects pixels to
world points (:meth:`DepthFrame.points`). The defaults (:class:`DepthCameraSettings`) are a
Kinect-class sensor (Kinect v1: 57 x 43 deg field of view, 0.4-4 m) across the belt from the robot,
2.2 m from the belt's centre line (r = 0.45 m), 1.4 m up, looking down at about 45 deg, at 320 x 240
pixels and 15 Hz.

- **Pose**: measured on conditions 2, 4, 5 (18 episodes, 3 instants each): from (0, 2.1, 1.4) m the
  camera sees the target, the belt boxes, the external boxes and the static boxes (also those behind
  the robot) with >= 40 pixels in every sample; from 1.4 m away and 0.9 m up (a closer, sharper view)
  the external boxes were out of view in half of them (heights up to 0.8 m, |x| up to 0.8 m) and the
  loop then brakes on a stale moving obstacle.
- **Resolution and rate**: 640 x 480 costs ~130 ms a frame with ``ER_TINY_RENDERER`` on one core,
  320 x 240 35-65 ms (load-dependent; the collision-shape world the episodes use), which still puts
  ~250 pixels on the target; at 15 Hz (the noisy-truth camera: 20) an episode with the depth source
  takes 2-4 times the wall time of one with the noisy-truth camera.

Depth noise (Nguyen, Izadi & Lovell 2012; Khoshelham & Elberink 2012): the true depth z (m, along the
optical axis) gets N(0, sigma(z)^2) with sigma(z) = ``noise_base_m`` + ``noise_quadratic_m`` (z -
0.4)^2, then is quantised in disparity: 1/z is rounded to steps of ``disparity_step_per_m`` (1/m),
so the depth resolution is about that step times z^2 (2.85 mm at 1 m). Pixels are independent;
the seed, the frame index and nothing else set the noise.

Frames: the camera frame is OpenCV's (x right, y down, z forward); world = robot base frame, m.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from seqspa.sim.pybullet_utils import import_pybullet

__all__ = ["DepthCamera", "DepthCameraSettings", "DepthFrame"]

_SEED_SALT = 21_1_2026  # keeps the depth noise apart from the other seeded streams of an episode


@dataclass(frozen=True)
class DepthCameraSettings:
    """The RGB-D camera: intrinsics, pose, rate and depth noise (defaults: a Kinect-class sensor)."""

    width_px: int = 320  # image width, pixels
    height_px: int = 240  # image height, pixels
    fov_y_deg: float = 43.0  # vertical field of view, deg (used when fx_px ... cy_px are None)
    fx_px: float | None = None  # focal length along x, pixels (None: from fov_y_deg, square pixels)
    fy_px: float | None = None  # focal length along y, pixels (None: as fx_px / from fov_y_deg)
    cx_px: float | None = None  # principal point x, pixels from the left edge (None: width / 2)
    cy_px: float | None = None  # principal point y, pixels from the top edge (None: height / 2)
    near_m: float = 0.4  # nearest measured depth, m (closer: no return)
    far_m: float = 4.0  # farthest measured depth, m (farther: no return)
    eye: tuple[float, float, float] = (0.0, 2.1, 1.4)  # camera centre in the world, m
    look_at: tuple[float, float, float] = (0.0, 0.2, 0.2)  # a point on the optical axis, world, m
    up: tuple[float, float, float] = (0.0, 0.0, 1.0)  # the world direction shown as image up
    rate_hz: float = 15.0  # frames per second, Hz
    latency_s: float = 0.05  # capture to availability (exposure, transfer, estimation), s
    noise_base_m: float = 0.0012  # depth noise standard deviation at 0.4 m, m
    noise_quadratic_m: float = 0.0019  # its growth: sigma += this x (z - 0.4 m)^2 / m^2, m
    disparity_step_per_m: float = 2.85e-3  # quantisation step of 1/z, 1/m (0: none)
    seed: int | None = None  # noise seed (None: the episode seed)
    # a moving box (belt, external) lost where it is predicted to be leaving the image is reported
    # moved on at its last estimated velocity until it is seen again (False: not reported; the loop
    # then brakes on it as stale), seqspa.sim.depth_observations
    coast_out_of_view: bool = True
    # an obstacle box whose footprint half sides differ by less than this is reported with a square
    # footprint of the larger side: its yaw modulo 90 deg is not observable at the camera's noise
    # (measured: a 5.8 x 7.6 cm belt box at 2.2 m fit as well turned 90 deg), so the box that the
    # planner avoids covers both readings, m (0: never)
    square_ambiguous_boxes_m: float = 0.01

    def __post_init__(self) -> None:
        for name in ("width_px", "height_px"):
            value = getattr(self, name)
            if not (isinstance(value, int) and value > 0):
                raise ValueError(f"DepthCameraSettings.{name} must be a positive integer, got {value!r}")
        if not 1.0 <= self.fov_y_deg <= 170.0:
            raise ValueError(f"DepthCameraSettings.fov_y_deg must be in [1, 170] deg, got {self.fov_y_deg}")
        for name in ("fx_px", "fy_px"):
            value = getattr(self, name)
            if value is not None and not (math.isfinite(value) and value > 0.0):
                raise ValueError(f"DepthCameraSettings.{name} must be > 0 (or None), got {value}")
        for name in ("cx_px", "cy_px"):
            value = getattr(self, name)
            if value is not None and not math.isfinite(value):
                raise ValueError(f"DepthCameraSettings.{name} must be finite (or None), got {value}")
        if not (math.isfinite(self.near_m) and math.isfinite(self.far_m) and 0.0 < self.near_m < self.far_m):
            raise ValueError(
                "DepthCameraSettings.near_m and far_m must be 0 < near < far, "
                f"got {self.near_m}, {self.far_m}"
            )
        for name in ("eye", "look_at", "up"):
            value = np.asarray(getattr(self, name), dtype=np.float64)
            if value.shape != (3,) or not np.all(np.isfinite(value)):
                raise ValueError(
                    f"DepthCameraSettings.{name} must be 3 finite numbers, got {getattr(self, name)}"
                )
        forward = np.subtract(self.look_at, self.eye)
        if np.linalg.norm(forward) < 1e-6:
            raise ValueError("DepthCameraSettings.look_at must differ from eye")
        if np.linalg.norm(np.cross(forward, self.up)) < 1e-6 * np.linalg.norm(forward) * np.linalg.norm(
            self.up
        ):
            raise ValueError(
                "DepthCameraSettings.up must not be parallel to the optical axis (look_at - eye)"
            )
        if not (math.isfinite(self.rate_hz) and self.rate_hz > 0.0):
            raise ValueError(f"DepthCameraSettings.rate_hz must be > 0, got {self.rate_hz}")
        for name in (
            "latency_s",
            "noise_base_m",
            "noise_quadratic_m",
            "disparity_step_per_m",
            "square_ambiguous_boxes_m",
        ):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0.0):
                raise ValueError(f"DepthCameraSettings.{name} must be finite and >= 0, got {value}")

    def intrinsics(self) -> tuple[float, float, float, float]:
        """(fx, fy, cx, cy), pixels: the given ones, or the field of view's with square pixels."""
        f_from_fov = 0.5 * self.height_px / math.tan(math.radians(0.5 * self.fov_y_deg))
        fx = self.fx_px if self.fx_px is not None else (self.fy_px if self.fy_px is not None else f_from_fov)
        fy = self.fy_px if self.fy_px is not None else fx
        cx = self.cx_px if self.cx_px is not None else 0.5 * self.width_px
        cy = self.cy_px if self.cy_px is not None else 0.5 * self.height_px
        return float(fx), float(fy), float(cx), float(cy)

    def rotation(self) -> NDArray[np.float64]:
        """world_R_camera (3, 3): columns x right, y down, z forward (OpenCV)."""
        forward = np.subtract(self.look_at, self.eye).astype(np.float64)
        forward /= np.linalg.norm(forward)
        right = np.cross(forward, np.asarray(self.up, dtype=np.float64))
        right /= np.linalg.norm(right)
        down = np.cross(forward, right)
        return np.column_stack([right, down, forward])

    def project(self, point: NDArray[np.float64]) -> tuple[float, float, float]:
        """Image coordinates (u, v) in pixels and depth z (m) of a world point (3,) m."""
        fx, fy, cx, cy = self.intrinsics()
        x, y, z = self.rotation().T @ (np.asarray(point, dtype=np.float64) - np.asarray(self.eye))
        if z <= 1e-9:
            return math.nan, math.nan, float(z)
        return float(fx * x / z + cx), float(fy * y / z + cy), float(z)

    def in_view(self, point: NDArray[np.float64], radius_m: float = 0.0) -> bool:
        """Whether a ball of radius_m (m) about a world point (3,) m lies wholly in the image and
        the depth range."""
        u, v, z = self.project(point)
        if not (self.near_m <= z - radius_m and z + radius_m <= self.far_m):
            return False
        fx, fy, _, _ = self.intrinsics()
        ru, rv = fx * radius_m / z, fy * radius_m / z
        return ru <= u <= self.width_px - ru and rv <= v <= self.height_px - rv

    def depth_sigma_m(self, z: NDArray[np.float64]) -> NDArray[np.float64]:
        """The depth noise's standard deviation (same shape as z) at depths z, m."""
        return self.noise_base_m + self.noise_quadratic_m * (np.asarray(z) - 0.4) ** 2

    def depth_error_m(self, z: float) -> float:
        """The measured depth's total standard deviation at depth z (m): the Gaussian noise and the
        quantisation (uniform over a step of ~ disparity_step z^2, so step / sqrt(12)), m."""
        step = self.disparity_step_per_m * z * z
        return float(math.hypot(float(self.depth_sigma_m(np.asarray(z))), step / math.sqrt(12.0)))


@dataclass(frozen=True)
class DepthFrame:
    """One rendered frame.

    Attributes:
        frame: the frame index k; stamp_s: capture time, s.
        depth_m: (height, width) depth along the optical axis with noise, m (NaN: no return).
        segmentation: (height, width) pybullet body id seen at each pixel (-1: nothing).
        settings: the camera that took it.
    """

    frame: int
    stamp_s: float
    depth_m: NDArray[np.float64]
    segmentation: NDArray[np.int64]
    settings: DepthCameraSettings

    def points(
        self, body_ids: int | Sequence[int] | None = None
    ) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
        """World points (n, 3), m, of the valid pixels showing one of ``body_ids`` (None: every valid
        pixel), and the body id (n,) of each.

        TinyRenderer samples pixel (row, col) at image coordinates (u, v) = (col, row + 1) (v from the
        top edge: its rows are flipped OpenGL rows, sampled at integer coordinates; measured: the
        half-pixel centres put points 0.45 px off)."""
        mask = np.isfinite(self.depth_m)
        if body_ids is not None:
            mask &= np.isin(self.segmentation, np.atleast_1d(np.asarray(body_ids, dtype=np.int64)))
        rows, cols = np.nonzero(mask)
        z = self.depth_m[rows, cols]
        fx, fy, cx, cy = self.settings.intrinsics()
        camera = np.column_stack([(cols - cx) * z / fx, (rows + 1.0 - cy) * z / fy, z])
        world = camera @ self.settings.rotation().T + np.asarray(self.settings.eye, dtype=np.float64)
        return world, self.segmentation[rows, cols]

    def pixel_counts(self) -> dict[int, int]:
        """Valid pixels per body id."""
        ids, counts = np.unique(self.segmentation[np.isfinite(self.depth_m)], return_counts=True)
        return {int(i): int(n) for i, n in zip(ids, counts, strict=True)}


class DepthCamera:
    """A seeded depth camera rendering pybullet clients (headless ``ER_TINY_RENDERER``).

    Args:
        settings: the camera; seed: noise seed when ``settings.seed`` is None.
    """

    def __init__(self, settings: DepthCameraSettings | None = None, seed: int = 0) -> None:
        self.settings = s = settings or DepthCameraSettings()
        self.seed = int(s.seed if s.seed is not None else seed)
        self._view = self._view_matrix()
        self._projection = self._projection_matrix()

    def _view_matrix(self) -> list[float]:
        """OpenGL's world-to-eye matrix (x right, y up, z backward), column-major (16,)."""
        rotation = self.settings.rotation() * np.array([1.0, -1.0, -1.0])  # OpenCV to OpenGL axes
        view = np.eye(4)
        view[:3, :3] = rotation.T
        view[:3, 3] = -rotation.T @ np.asarray(self.settings.eye, dtype=np.float64)
        return [float(v) for v in view.flatten(order="F")]

    def _projection_matrix(self) -> list[float]:
        """OpenGL's projection of the intrinsics, column-major (16,) (rows from the top)."""
        s = self.settings
        fx, fy, cx, cy = s.intrinsics()
        w, h, n, f = s.width_px, s.height_px, s.near_m, s.far_m
        projection = np.array(
            [
                [2.0 * fx / w, 0.0, 1.0 - 2.0 * cx / w, 0.0],
                [0.0, 2.0 * fy / h, 2.0 * cy / h - 1.0, 0.0],
                [0.0, 0.0, -(f + n) / (f - n), -2.0 * f * n / (f - n)],
                [0.0, 0.0, -1.0, 0.0],
            ]
        )
        return [float(v) for v in projection.flatten(order="F")]

    def render(self, client: int, frame: int = 0, stamp_s: float = 0.0) -> DepthFrame:
        """Render frame ``frame`` (its noise index) of pybullet client ``client``, captured at stamp_s (s)."""
        p = import_pybullet()
        s = self.settings
        _, _, _, depth_buffer, seg = p.getCameraImage(
            s.width_px,
            s.height_px,
            self._view,
            self._projection,
            renderer=p.ER_TINY_RENDERER,
            flags=p.ER_NO_SEGMENTATION_MASK * 0,  # the default mask: body ids
            physicsClientId=client,
        )
        shape = (s.height_px, s.width_px)
        d = np.reshape(np.asarray(depth_buffer, dtype=np.float64), shape)
        segmentation = np.reshape(np.asarray(seg, dtype=np.int64), shape)
        z = s.far_m * s.near_m / (s.far_m - (s.far_m - s.near_m) * d)
        valid = (d < 1.0 - 1e-7) & (segmentation >= 0)
        depth = self._noisy(z, frame)
        valid &= (depth >= s.near_m) & (depth <= s.far_m)
        return DepthFrame(int(frame), float(stamp_s), np.where(valid, depth, np.nan), segmentation, s)

    def _noisy(self, z: NDArray[np.float64], frame: int) -> NDArray[np.float64]:
        """True depths z (m) with the seeded noise of frame ``frame`` and the disparity quantisation."""
        s = self.settings
        rng = np.random.default_rng([_SEED_SALT, self.seed, int(frame)])
        noisy = z + s.depth_sigma_m(z) * rng.standard_normal(z.shape)
        if s.disparity_step_per_m > 0.0:
            step = s.disparity_step_per_m
            disparity = np.round(1.0 / np.maximum(noisy, 1e-6) / step) * step
            noisy = 1.0 / np.maximum(disparity, 1e-9)
        return noisy
