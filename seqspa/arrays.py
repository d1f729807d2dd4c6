"""Array arguments at the public boundary: real numbers only, with clear errors.

``np.asarray(value, dtype=float)`` would turn ``"0.5"`` into 0.5 and ``None`` into NaN, and drop an
imaginary part with a warning; these helpers refuse all three with a TypeError that names the argument.
"""

from __future__ import annotations

import numbers

import numpy as np
from numpy.typing import ArrayLike, NDArray


def real_array(value: ArrayLike, name: str) -> NDArray[np.float64]:
    """value as a float64 array; TypeError unless it holds bool, int or float values (any layout)."""
    array = np.asarray(value)
    kind = array.dtype.kind
    if kind == "O" and all(isinstance(item, numbers.Real) for item in array.flat):
        kind = "f"
    if kind not in "biuf":
        raise TypeError(f"{name} must hold real numbers, got dtype {array.dtype}")
    return array.astype(np.float64)


def real_vector(value: ArrayLike, name: str, size: int) -> NDArray[np.float64]:
    """value as a finite float64 vector of shape (size,) (a copy); TypeError or ValueError otherwise."""
    if type(value) is np.ndarray and value.dtype == np.float64 and value.shape == (size,):
        if np.isfinite(value).all():  # the common case, checked in a few microseconds
            return value.copy()
    array = real_array(value, name)
    if array.shape != (size,):
        raise ValueError(f"{name} must have shape ({size},), got {array.shape}")
    if not np.all(np.isfinite(array)):
        raise ValueError(f"{name} must be finite, got {array}")
    return array


def joint_vector(value: ArrayLike, name: str) -> NDArray[np.float64]:
    """value as a finite float64 vector of the arm's 6 joints (rad, rad/s, ...); TypeError or
    ValueError naming the argument otherwise."""
    return real_vector(value, name, 6)


def pose_matrix(value: ArrayLike, name: str = "pose") -> NDArray[np.float64]:
    """value as a float64 4x4 homogeneous matrix; TypeError or ValueError naming the argument
    otherwise."""
    array = real_array(value, name)
    if array.shape != (4, 4):
        raise ValueError(f"{name} must be a 4x4 homogeneous matrix, got shape {array.shape}")
    return array
