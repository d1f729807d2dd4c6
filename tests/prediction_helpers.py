"""Shared helpers of the prediction tests: noise-free and noisy linear streams, feeding, the KKT solve."""

from __future__ import annotations

import numpy as np

SIGMA = 0.002  # observation noise per axis, m (METHOD 6.6)
DT = 0.05  # observation period, s (20 Hz)


def kkt_solve(qp, axis: int) -> tuple[np.ndarray, np.ndarray]:
    """Equality-constrained minimiser of the QP (inequalities ignored): (control points, C x)."""
    n_var = qp.hessian.shape[0]
    n_eq = qp.eq_matrix.shape[0]
    kkt = np.block([[qp.hessian, qp.eq_matrix.T], [qp.eq_matrix, np.zeros((n_eq, n_eq))]])
    rhs = np.concatenate([-qp.gradient[:, axis], np.zeros(n_eq)])
    x = np.linalg.solve(kkt, rhs)[:n_var]
    return x + qp.origin[axis], qp.ineq_matrix @ x


def feed(predictor, times, positions, yaws=None):
    """Every observation k into ``predictor.update``; the list of UpdateResults."""
    results = []
    for k in range(len(times)):
        results.append(
            predictor.update(float(times[k]), positions[k], None if yaws is None else float(yaws[k]))
        )
    return results


def linear(speed=(0.08, 0.0, 0.0), start=(0.3, 0.4, 0.05), n=40, noise=0.0, seed=0):
    """n observations of uniform motion at 20 Hz (speed m/s from start m), with N(0, noise^2) per axis."""
    rng = np.random.default_rng(seed)
    times = DT * np.arange(n)
    positions = np.asarray(start) + times[:, None] * np.asarray(speed) + rng.normal(0.0, noise, (n, 3))
    return times, positions
