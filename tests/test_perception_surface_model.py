"""Surface models for registration (seqspa.perception.surface_model): samples, normals, yaw symmetry."""

from __future__ import annotations

import math

import numpy as np
import pytest

from seqspa.object_registry import object_model
from seqspa.perception import SurfaceModel, yaw_error


def test_box_samples_lie_on_its_faces_with_outward_normals():
    half = np.array([0.03, 0.05, 0.1])
    model = SurfaceModel.box(half, n_samples=800, seed=1)
    assert model.points.shape == model.normals.shape == (800, 3)
    assert np.allclose(np.max(np.abs(model.points) / half, axis=1), 1.0)
    assert np.allclose(np.linalg.norm(model.normals, axis=1), 1.0)
    assert np.all(np.einsum("ij,ij->i", model.points, model.normals) > 0.0)  # outward
    again = SurfaceModel.box(half, n_samples=800, seed=1)
    assert np.array_equal(again.points, model.points)  # seeded


@pytest.mark.parametrize(("half", "symmetry"), [((0.03, 0.03, 0.2), 4), ((0.03, 0.05, 0.2), 2)])
def test_a_box_is_four_fold_symmetric_about_z_when_square_else_two_fold(half, symmetry):
    assert SurfaceModel.box(half).symmetry == symmetry


@pytest.mark.parametrize(("name", "symmetry"), [("tomato_soup_can", 0), ("sugar_box", 2), ("mug", 1)])
def test_the_shipped_objects_symmetry(name, symmetry):
    obj = object_model(name)
    assert SurfaceModel.from_mesh(obj.vertices, obj.faces).symmetry == symmetry


def test_yaw_error_is_taken_modulo_the_symmetry():
    assert yaw_error(0.1, -0.1, 1) == pytest.approx(0.2)
    assert yaw_error(math.pi + 0.05, 0.0, 2) == pytest.approx(0.05)
    assert yaw_error(math.pi + 0.05, 0.0, 1) == pytest.approx(math.pi - 0.05)
    assert yaw_error(1.0, 0.0, 0) is None


def test_bad_inputs_raise_value_errors():
    with pytest.raises(ValueError, match="half_extents"):
        SurfaceModel.box((0.1, 0.0, 0.1))
    with pytest.raises(ValueError, match="n_samples"):
        SurfaceModel.box((0.1, 0.1, 0.1), n_samples=10)
