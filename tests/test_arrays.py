"""Array arguments at the boundary: real numbers pass in any layout and real dtype; strings, None,
complex values and objects that are not numbers are refused with a TypeError naming the argument,
in the public layer and in the private core alike."""

from __future__ import annotations

import numpy as np
import pytest

from seqspa import _core
from seqspa.arrays import real_array, real_vector
from seqspa.planning.obstacles import Obstacle
from seqspa.prediction import Motion

REAL = [
    [0.5, 0.25, 1.0],
    np.array([0.5, 0.25, 1.0], dtype=np.float32),
    np.array([1, 2, 3]),
    np.array([True, False, True]),
    np.array([0.5, 0.25, 1.0], dtype=object),
    np.array([0.5, 0, 0.25, 0, 1.0])[::2],
]
NOT_REAL = [
    np.array(["0.5", "0.25", "1.0"]),
    ["0.5", "0.25", "1.0"],
    np.array([0.5, None, 1.0], dtype=object),
    np.array(["0.5", "0.25", "1.0"], dtype=object),
    np.array([0.5, 0.25, 1.0]) + 0j,
    [b"0.5", b"0.25", b"1.0"],
]


@pytest.mark.parametrize("value", REAL)
def test_real_values_pass_as_float64(value):
    out = real_vector(value, "v", 3)
    assert out.dtype == np.float64 and out.shape == (3,)
    np.testing.assert_array_equal(out, np.asarray(value).astype(np.float64))
    assert _core.BodyMotion.fixed(value).position(0.0).tolist() == out.tolist()


@pytest.mark.parametrize("value", NOT_REAL)
def test_strings_none_and_complex_are_refused_everywhere(value):
    with pytest.raises(TypeError, match="half_extents must hold real numbers"):
        Obstacle.box([0.5, 0.0, 0.3], value)
    with pytest.raises(TypeError):
        _core.Obstacle(value, np.eye(3), _core.BodyMotion.fixed([0.5, 0.0, 0.3]))
    with pytest.raises(TypeError):
        _core.BodyMotion.fixed(value)


def test_the_core_wants_the_dimensions_of_its_argument():
    motion = _core.BodyMotion.fixed([0.5, 0.0, 0.3])
    with pytest.raises(TypeError):  # a column is not a vector
        _core.Obstacle(np.full((3, 1), 0.1), np.eye(3), motion)
    with pytest.raises(TypeError):  # nor is a scalar
        _core.Obstacle(0.1, np.eye(3), motion)
    with pytest.raises(TypeError):  # a vector is not a one-row curve
        _core.BodyMotion(np.array([0.5, 0.0, 0.3]), 0.0, 1.0)
    box = _core.Obstacle(np.array([0.1, 0.2, 0.3]), np.asfortranarray(np.eye(3)), motion)
    np.testing.assert_array_equal(box.half_extents, [0.1, 0.2, 0.3])


def test_a_motion_refuses_string_control_points():
    with pytest.raises(TypeError, match="Motion.control_points must hold real numbers"):
        Motion(np.array([["0", "0", "0"], ["1", "0", "0"]]), 0.0, 1.0, 0.0)
    with pytest.raises(TypeError, match="position must hold real numbers"):
        Motion.static(["0", "0", "0"], 0.0)


def test_real_array_keeps_the_shape_and_copies():
    source = np.asfortranarray(np.arange(6.0).reshape(2, 3))
    out = real_array(source, "x")
    out[0, 0] = 99.0
    assert source[0, 0] == 0.0 and out.shape == (2, 3)
