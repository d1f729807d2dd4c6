"""The simulated RGB-D camera (seqspa.sim.depth_camera): depth of a known box, back-projection, settings."""

from __future__ import annotations

import math

import numpy as np
import pytest

from seqspa.sim.depth_camera import DepthCamera, DepthCameraSettings
from seqspa.sim.pybullet_utils import connect_direct, import_pybullet

NO_NOISE = {"noise_base_m": 0.0, "noise_quadratic_m": 0.0, "disparity_step_per_m": 0.0}
DOWN = {"eye": (0.0, 0.0, 1.5), "look_at": (0.0, 0.0, 0.0), "up": (0.0, 1.0, 0.0)}
HALF = 0.1  # the box's half size, m (its top face at z = 0.2 m: 1.3 m from the camera)


@pytest.fixture(scope="module")
def box_scene():
    """A bare client with one 0.2 m cube standing on z = 0 at the origin: (client, body id)."""
    p = import_pybullet()
    client = connect_direct()
    shape = p.createCollisionShape(p.GEOM_BOX, halfExtents=[HALF] * 3, physicsClientId=client)
    body = p.createMultiBody(0.0, shape, -1, [0.0, 0.0, HALF], physicsClientId=client)
    yield client, body
    p.disconnect(client)


def test_the_depth_of_a_box_seen_from_above_is_its_distance_and_its_points_lie_on_its_top(box_scene):
    client, body = box_scene
    frame = DepthCamera(DepthCameraSettings(**DOWN, **NO_NOISE)).render(client)
    on_box = frame.segmentation == body
    assert np.allclose(frame.depth_m[on_box], 1.5 - 2 * HALF, atol=1e-4)
    assert np.all(np.isnan(frame.depth_m[frame.segmentation < 0]))  # nothing behind: no return
    points, ids = frame.points(body)
    assert np.all(ids == body)
    assert np.allclose(points[:, 2], 2 * HALF, atol=1e-4)
    assert np.max(np.abs(points[:, :2])) <= HALF + 1e-3
    assert np.min(np.max(np.abs(points[:, :2]), axis=0)) >= HALF - 6e-3  # reaches the edges (1 px)
    fx, fy, _, _ = frame.settings.intrinsics()
    side_px = 2 * HALF * fx / (1.5 - 2 * HALF)
    assert np.count_nonzero(on_box) == pytest.approx(side_px**2, rel=0.05)


def test_the_noisy_depth_of_the_box_is_unbiased_to_its_noise(box_scene):
    client, body = box_scene
    settings = DepthCameraSettings(**DOWN)
    frame = DepthCamera(settings, seed=3).render(client, frame=7)
    depth = frame.depth_m[frame.segmentation == body]
    z = 1.5 - 2 * HALF
    sigma = float(settings.depth_sigma_m(np.array(z)))
    step = settings.disparity_step_per_m * z**2  # the quantisation near z, m
    assert abs(float(np.mean(depth)) - z) < 3.0 * math.hypot(sigma, step) / math.sqrt(len(depth)) + 2e-4
    assert 0.5 * sigma < float(np.std(depth)) < 2.0 * math.hypot(sigma, step)
    again = DepthCamera(settings, seed=3).render(client, frame=7)
    assert np.array_equal(np.nan_to_num(again.depth_m), np.nan_to_num(frame.depth_m))  # seeded
    other = DepthCamera(settings, seed=4).render(client, frame=7)
    assert not np.array_equal(np.nan_to_num(other.depth_m), np.nan_to_num(frame.depth_m))


def test_an_off_centre_principal_point_and_a_tilted_view_still_back_project_onto_the_box(box_scene):
    client, body = box_scene
    settings = DepthCameraSettings(
        eye=(0.6, -0.5, 0.9), look_at=(0.0, 0.0, 0.1), fx_px=300.0, fy_px=310.0, cx_px=150.0, cy_px=130.0,
        **NO_NOISE,
    )  # fmt: skip
    points, _ = DepthCamera(settings).render(client).points(body)
    assert len(points) > 500
    offset = np.abs(points - [0.0, 0.0, HALF])  # from the cube's centre, m
    assert np.all(offset <= HALF + 1e-3)  # none outside the cube
    assert np.all(np.max(offset, axis=1) >= HALF - 1e-3)  # each on one of its faces


@pytest.mark.parametrize(
    ("field", "value"),
    [
        ("width_px", 0),
        ("height_px", -240),
        ("width_px", 320.5),
        ("fov_y_deg", 0.0),
        ("fov_y_deg", 179.0),
        ("fx_px", -1.0),
        ("cy_px", math.nan),
        ("near_m", 0.0),
        ("far_m", 0.3),
        ("eye", (0.0, math.nan, 1.0)),
        ("look_at", (0.0, 0.0, math.inf)),
        ("eye", (0.0, 1.0)),
        ("look_at", (0.0, 2.1, 1.4)),
        ("up", (0.0, -1.9, -1.2)),
        ("rate_hz", 0.0),
        ("latency_s", -0.01),
        ("noise_base_m", math.nan),
    ],
)
def test_bad_settings_raise_a_value_error_naming_the_field(field, value):
    with pytest.raises(ValueError, match=field.split("_")[0]):
        DepthCameraSettings(**{field: value})


def test_the_default_intrinsics_are_the_field_of_view_with_square_pixels():
    s = DepthCameraSettings()
    fx, fy, cx, cy = s.intrinsics()
    assert fx == fy == pytest.approx(120.0 / math.tan(math.radians(21.5)))
    assert (cx, cy) == (160.0, 120.0)
    rotation = s.rotation()
    assert np.allclose(rotation.T @ rotation, np.eye(3))
    assert np.linalg.det(rotation) == pytest.approx(1.0)
