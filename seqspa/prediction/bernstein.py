"""Bernstein / Bezier curve helpers of the motion predictors (METHOD.md section 6)."""

from __future__ import annotations

import functools
import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = [
    "bernstein_basis",
    "bernstein_gram",
    "confidence_weights",
    "difference_matrix",
    "polynomial_to_bezier",
]


# ---------------------------------------------------------------------------------------------------
# Bernstein / Bezier helpers
# ---------------------------------------------------------------------------------------------------


def bernstein_basis(degree: int, s: ArrayLike) -> NDArray[np.float64]:
    """Bernstein basis b_i^n(s) = C(n, i) s^i (1 - s)^(n - i), i = 0..n.

    Args:
        degree: n >= 0.
        s: (k,) curve parameters (any real value; [0, 1] is the curve's own interval).

    Returns:
        (k, n + 1) basis values.
    """
    s_arr = np.asarray(s, dtype=np.float64).reshape(-1, 1)
    i, binom = _powers_and_binomials(degree)
    return binom * s_arr**i * (1.0 - s_arr) ** (degree - i)


@functools.lru_cache(maxsize=32)
def _powers_and_binomials(degree: int) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """i = 0..n and C(n, i) as float arrays (read-only, shared)."""
    i = np.arange(degree + 1, dtype=np.float64)
    binom = np.array([math.comb(degree, k) for k in range(degree + 1)], dtype=np.float64)
    i.setflags(write=False)
    binom.setflags(write=False)
    return i, binom


def bernstein_gram(degree: int) -> NDArray[np.float64]:
    """Gram matrix G[i, k] = int_0^1 b_i^m b_k^m ds = C(m,i) C(m,k) / ((2m+1) C(2m, i+k)) (METHOD 6.4).

    Args:
        degree: m >= 0.

    Returns:
        (m + 1, m + 1) symmetric positive-definite matrix.
    """
    m = degree
    gram = np.empty((m + 1, m + 1))
    for i in range(m + 1):
        for k in range(m + 1):
            gram[i, k] = math.comb(m, i) * math.comb(m, k) / ((2 * m + 1) * math.comb(2 * m, i + k))
    return gram


def difference_matrix(n_points: int, order: int) -> NDArray[np.float64]:
    """Forward-difference matrix of the given order (no time scaling).

    Args:
        n_points: number of control points n + 1.
        order: 1 gives rows c_{i+1} - c_i; 2 gives c_{i+2} - 2 c_{i+1} + c_i.

    Returns:
        (n_points - order, n_points) matrix.
    """
    d = np.eye(n_points)
    for _ in range(order):
        d = d[1:] - d[:-1]
    return d


def polynomial_to_bezier(coefficients: ArrayLike, duration: float, degree: int) -> NDArray[np.float64]:
    """Control points of the polynomial p(tau) = sum_k a_k tau^k on tau in [0, duration].

    Exact for any polynomial of degree <= ``degree`` (degree elevation of the power basis).

    Args:
        coefficients: (m + 1, d) power-basis coefficients a_0..a_m (units m, m/s, m/s^2, ...), m <= degree.
        duration: curve duration T, s (> 0).
        degree: Bezier degree n.

    Returns:
        (n + 1, d) control points, m.
    """
    a = np.atleast_2d(np.asarray(coefficients, dtype=np.float64))
    m = a.shape[0] - 1
    if m > degree:
        raise ValueError(f"polynomial degree {m} exceeds the Bezier degree {degree}")
    # coefficients in s = tau / T, then power -> Bernstein: c_i = sum_{k<=i} C(i,k)/C(n,k) alpha_k
    alpha = a * (duration ** np.arange(m + 1, dtype=np.float64))[:, None]
    ctrl = np.zeros((degree + 1, a.shape[1]))
    for i in range(degree + 1):
        for k in range(min(i, m) + 1):
            ctrl[i] += math.comb(i, k) / math.comb(degree, k) * alpha[k]
    return ctrl


def confidence_weights(times: ArrayLike, kappa_s: float) -> NDArray[np.float64]:
    """Fast-Tracker's time-varying confidence w_j = tanh(kappa / (t_N - t_j)), w_N = 1 (METHOD 6.3).

    Args:
        times: (N,) strictly increasing observation times, s.
        kappa_s: confidence time constant kappa, s.

    Returns:
        (N,) weights in (0, 1].
    """
    t = np.asarray(times, dtype=np.float64)
    age = t[-1] - t
    w = np.ones_like(t)
    older = age > 0.0
    w[older] = np.tanh(kappa_s / age[older])
    return w
