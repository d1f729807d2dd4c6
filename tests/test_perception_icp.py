"""Point-to-plane ICP in four degrees of freedom (seqspa.perception.icp) on synthetic points."""

from __future__ import annotations

import math

import numpy as np
import pytest

from seqspa.perception import IcpSettings, SurfaceModel, register
from seqspa.se3 import rot_z

EYE = np.array([0.0, 1.5, 1.0])


def _visible_points(model: SurfaceModel, pose: np.ndarray, noise_m: float, seed: int) -> np.ndarray:
    """The model's samples facing EYE, placed at pose (4, 4), with Gaussian noise, m."""
    rng = np.random.default_rng(seed)
    world = model.points @ pose[:3, :3].T + pose[:3, 3]
    normals = model.normals @ pose[:3, :3].T
    facing = np.einsum("ij,ij->i", normals, EYE - world) > 0.0
    return world[facing] + noise_m * rng.standard_normal((np.count_nonzero(facing), 3))


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_a_box_is_registered_from_an_offset_start(seed):
    model = SurfaceModel.box((0.03, 0.05, 0.08), seed=seed)
    truth = np.eye(4)
    truth[:3, :3], truth[:3, 3] = rot_z(0.4), [0.1, 0.45, 0.08]
    points = _visible_points(SurfaceModel.box((0.03, 0.05, 0.08), seed=seed + 10), truth, 0.002, seed)
    start = truth.copy()
    start[:3, :3] = rot_z(0.4 + math.radians(12.0))
    start[:3, 3] += [0.012, -0.01, 0.005]
    fit = register(points, model, start, EYE)
    assert np.linalg.norm(fit.pose[:3, 3] - truth[:3, 3]) < 1.5e-3
    yaw = math.atan2(fit.pose[1, 0], fit.pose[0, 0])
    assert abs(yaw - 0.4) < math.radians(1.0)
    assert fit.inlier_fraction > 0.95 and fit.rms_m < 3e-3 and fit.n_points == len(points)


def test_a_cylinder_is_found_whatever_its_unobservable_yaw_starts_at():
    from seqspa.object_registry import object_model

    can = object_model("tomato_soup_can")
    model = SurfaceModel.from_mesh(can.vertices, can.faces)
    truth = np.eye(4)
    truth[:3, 3] = [0.0, 0.4, 0.05]
    points = _visible_points(SurfaceModel.from_mesh(can.vertices, can.faces, seed=5), truth, 0.001, 0)
    start = truth.copy()
    start[:3, :3] = rot_z(1.0)
    start[:3, 3] += [0.008, 0.0, 0.0]
    fit = register(points, model, start, EYE)
    assert np.linalg.norm(fit.pose[:3, 3] - truth[:3, 3]) < 1e-3
    assert fit.inlier_fraction > 0.95


def test_bad_inputs_raise_value_errors():
    model = SurfaceModel.box((0.05, 0.05, 0.05))
    with pytest.raises(ValueError, match="points"):
        register(np.zeros((3, 3)), model, np.eye(4), EYE)
    with pytest.raises(ValueError, match="finite"):
        register(np.full((10, 3), np.nan), model, np.eye(4), EYE)
    with pytest.raises(ValueError, match="fine_gate_m"):
        IcpSettings(fine_gate_m=0.0)
