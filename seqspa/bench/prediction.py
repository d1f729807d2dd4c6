"""Benchmark of the motion predictors: Bezier QP (Fast-Tracker) vs Kalman baselines.

Usage::

    python -m seqspa.bench.prediction --json FILE [--trials N] [--seed S]

For each synthetic motion family (METHOD.md section 12.2; observations at 20 Hz with N(0, (2 mm)^2)
position noise per axis and 1 deg yaw noise, section 6.6) every predictor sees the same observation
stream. From the tick where the queue is full (N = 30, t >= 1.45 s) on, at every tick the prediction
for 0.5 s and 1.5 s ahead is compared with the noise-free truth: error = ||P(t + h) - p_true(t + h)||.
Predictors: ``multi_model`` (the benchmark's default predictor: online selection among five models,
:class:`~seqspa.prediction.MultiModelPredictor`), ``bezier`` (seqspa defaults), ``kalman`` (constant
velocity), ``kalman_ca`` (constant acceleration), ``bezier_ft`` (Fast-Tracker's settings: N = 30,
newest-point equality, kappa 1.2 s, for comparison). Reported: mean and p90 per family and horizon, the
Bezier:Kalman ratio of the means measured in this run, the default predictor's mean divided by the best
mean of bezier / kalman / kalman_ca (same run; ``worst_error_ratio_to_best`` is the largest over
families and horizons), and the wall-clock time of ``update`` (median, p90) per predictor
(``default_update_ms_median``: the default predictor's). Timing is reported, never asserted.

Families:

- ``linear``: condition 1, uniform straight motion along the belt, |v| in U[0.05, 0.10] m/s.
- ``varying``: condition 6, 3-5 sharp speed changes within 0.05-0.10 m/s, direction kept, at
  intervals of U[1, 3] s.
- ``circular``: condition 7, uniform motion around the base, r in U[0.40, 0.60] m, |v| in
  U[0.05, 0.10] m/s; the body turns with its path (yaw rate v / r).
- ``external``: condition 4's external obstacle: 0.05-0.15 m/s along the belt at 0.2-0.8 m height,
  1-3 sharp speed steps, each reversing with probability 0.3.
- ``wander``: condition 10's path (:mod:`seqspa.sim.wander`, sampled by the condition's own generator):
  a random smooth closed planar curve at a varying speed (0.05-0.20 m/s), 0.05 m above the table; the
  target slides with the table, so its yaw stays.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from seqspa.prediction import (
    BezierPredictor,
    BezierPredictorSettings,
    KalmanPredictor,
    KalmanPredictorSettings,
    MultiModelPredictor,
    PredictionStatus,
)
from seqspa.sim.wander import WanderPath

FAMILIES = ("linear", "varying", "circular", "external", "wander")
HORIZONS_S = (0.5, 1.5)
RATE_HZ = 20.0
POSITION_NOISE_M = 0.002
YAW_NOISE_RAD = math.radians(1.0)
QUEUE_FULL_TICK = 29  # index of the 30th observation
WANDER_HEIGHT_M = 0.05  # the wander family's body centre above its table, m
PREDICTORS = ("multi_model", "bezier", "kalman", "kalman_ca", "bezier_ft")
DEFAULT_PREDICTOR = "multi_model"  # the predictor the benchmark's targets are about
BASELINES = ("bezier", "kalman", "kalman_ca")  # its error is compared with the best of these


@dataclass(frozen=True)
class Truth:
    """A noise-free synthetic motion: piecewise-constant velocity segments, or a circle.

    Attributes:
        family: the motion family name.
        duration_s: length of the observation stream, s (truth is defined beyond it).
        p0: (3,) position at t = 0, m (linear / piecewise families).
        breaks: (k,) start times of the velocity segments, s (breaks[0] = 0).
        velocities: (k, 3) velocity of each segment, m/s.
        circle: (radius m, angular rate rad/s, start angle rad, height m) or None.
        yaw0: yaw at t = 0, rad.
        wander: condition 10's path (the ``wander`` family), else None.
    """

    family: str
    duration_s: float
    p0: NDArray[np.float64]
    breaks: NDArray[np.float64]
    velocities: NDArray[np.float64]
    circle: tuple[float, float, float, float] | None
    yaw0: float
    wander: WanderPath | None = None

    def position(self, t: NDArray[np.float64]) -> NDArray[np.float64]:
        """(k, 3) true positions at (k,) times, m."""
        t = np.atleast_1d(np.asarray(t, dtype=np.float64))
        if self.wander is not None:
            xy = np.array([self.wander.position(float(ti)) for ti in t]).reshape(-1, 2)
            return np.column_stack([xy, np.full(t.size, WANDER_HEIGHT_M)])
        if self.circle is not None:
            r, w, a0, h = self.circle
            a = a0 + w * t
            return np.column_stack([r * np.cos(a), r * np.sin(a), np.full_like(t, h)])
        seg = np.searchsorted(self.breaks, t, side="right") - 1
        seg = np.clip(seg, 0, len(self.breaks) - 1)
        starts = np.vstack(
            [self.p0, self.p0 + np.cumsum(np.diff(self.breaks)[:, None] * self.velocities[:-1], 0)]
        )
        return starts[seg] + (t - self.breaks[seg])[:, None] * self.velocities[seg]

    def yaw(self, t: NDArray[np.float64]) -> NDArray[np.float64]:
        """(k,) true yaw, rad (unwrapped)."""
        t = np.atleast_1d(np.asarray(t, dtype=np.float64))
        rate = 0.0 if self.circle is None else self.circle[1]
        return self.yaw0 + rate * t


def make_truth(family: str, rng: np.random.Generator) -> Truth:
    """Sample one synthetic motion of ``family`` (see the module docstring)."""
    yaw0 = float(rng.uniform(-math.pi, math.pi))
    if family == "wander":
        from seqspa.sim.conditions import _wander_path

        return Truth(family, 8.0, np.zeros(3), np.zeros(1), np.zeros((1, 3)), None, yaw0, _wander_path(rng))
    if family == "circular":
        r = rng.uniform(0.40, 0.60)
        w = rng.uniform(0.05, 0.10) / r * rng.choice([-1.0, 1.0])
        return Truth(
            family,
            8.0,
            np.zeros(3),
            np.zeros(1),
            np.zeros((1, 3)),
            (float(r), float(w), float(rng.uniform(-math.pi, math.pi)), 0.05),
            yaw0,
        )
    sign = float(rng.choice([-1.0, 1.0]))
    if family == "linear":
        y, x0 = rng.uniform(0.35, 0.55), -sign * rng.uniform(0.30, 0.50)
        speeds, breaks, duration = [rng.uniform(0.05, 0.10)], [0.0], 8.0
        p0, height = np.array([x0, y, 0.05]), None
    elif family == "varying":
        y, x0 = rng.uniform(0.35, 0.55), -sign * rng.uniform(0.30, 0.50)
        n_changes = int(rng.integers(3, 6))
        breaks = [0.0]
        for _ in range(n_changes):
            breaks.append(breaks[-1] + rng.uniform(1.0, 3.0))
        speeds = [rng.uniform(0.05, 0.10) for _ in breaks]
        duration = breaks[-1] + rng.uniform(1.0, 3.0)
        p0, height = np.array([x0, y, 0.05]), None
    elif family == "external":
        y, x0 = rng.uniform(0.35, 0.55) + rng.uniform(-0.1, 0.1), rng.uniform(-0.3, 0.3)
        height = rng.uniform(0.2, 0.8)
        n_changes = int(rng.integers(1, 4))
        breaks = [0.0]
        for _ in range(n_changes):
            breaks.append(breaks[-1] + rng.uniform(1.0, 3.0))
        speeds = [rng.uniform(0.05, 0.15)]
        for _ in range(n_changes):
            speeds.append(
                rng.uniform(0.05, 0.15) * (-1.0 if rng.random() < 0.3 else 1.0) * np.sign(speeds[-1])
            )
        duration = breaks[-1] + rng.uniform(1.0, 3.0)
        p0 = np.array([x0, y, height])
    else:
        raise ValueError(f"unknown motion family {family!r}; known: {FAMILIES}")
    velocities = np.zeros((len(speeds), 3))
    velocities[:, 0] = sign * np.asarray(speeds)
    duration = max(duration, 1.5 + QUEUE_FULL_TICK / RATE_HZ + 1.0)
    return Truth(family, float(duration), p0, np.asarray(breaks), velocities, None, yaw0)


def observe(
    truth: Truth, rng: np.random.Generator
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """20 Hz noisy observations of ``truth``: times (k,) s, positions (k, 3) m, yaws (k,) rad (wrapped)."""
    times = np.arange(0.0, truth.duration_s + 1e-9, 1.0 / RATE_HZ)
    positions = truth.position(times) + rng.normal(0.0, POSITION_NOISE_M, (times.size, 3))
    yaws = truth.yaw(times) + rng.normal(0.0, YAW_NOISE_RAD, times.size)
    return times, positions, np.angle(np.exp(1j * yaws))


def _predictors() -> dict[str, Callable[[], Any]]:
    return {
        "multi_model": lambda: MultiModelPredictor(),
        "bezier": lambda: BezierPredictor(BezierPredictorSettings()),
        "kalman": lambda: KalmanPredictor(KalmanPredictorSettings(model="cv")),
        "kalman_ca": lambda: KalmanPredictor(KalmanPredictorSettings(model="ca")),
        "bezier_ft": lambda: BezierPredictor(
            BezierPredictorSettings(queue_size=30, pass_through_newest=True, confidence_kappa_s=1.2)
        ),
    }


def run(trials: int, seed: int) -> dict[str, Any]:
    """Run the benchmark; returns the JSON-ready result dict (see the module docstring)."""
    makers = _predictors()
    errors: dict[tuple[str, str, float], list[float]] = {}
    yaw_errors: dict[tuple[str, str], list[float]] = {}
    update_ms: dict[str, list[float]] = {name: [] for name in makers}
    statuses: dict[str, dict[str, int]] = {name: {} for name in makers}
    for f_index, family in enumerate(FAMILIES):
        for trial in range(trials):
            rng = np.random.default_rng([seed, f_index, trial])
            truth = make_truth(family, rng)
            times, positions, yaws = observe(truth, rng)
            for name, make in makers.items():
                predictor = make()
                for k in range(times.size):
                    t0 = time.perf_counter()
                    result = predictor.update(float(times[k]), positions[k], float(yaws[k]))
                    elapsed = time.perf_counter() - t0
                    statuses[name][result.status.value] = statuses[name].get(result.status.value, 0) + 1
                    if result.status is PredictionStatus.UPDATED:
                        update_ms[name].append(1e3 * elapsed)
                    if k < QUEUE_FULL_TICK or result.motion is None:
                        continue
                    ahead = times[k] + np.asarray(HORIZONS_S)
                    err = np.linalg.norm(result.motion.position(ahead) - truth.position(ahead), axis=1)
                    for h, e in zip(HORIZONS_S, err, strict=True):
                        errors.setdefault((name, family, h), []).append(float(e))
                    if result.motion.has_yaw:
                        yaw_err = float(result.motion.yaw(float(ahead[-1]))) - float(truth.yaw(ahead[-1:])[0])
                        yaw_err = abs((yaw_err + math.pi) % (2 * math.pi) - math.pi)
                        yaw_errors.setdefault((name, family), []).append(yaw_err)
    out: dict[str, Any] = {
        "trials_per_family": trials,
        "seed": seed,
        "families": list(FAMILIES),
        "horizons_s": list(HORIZONS_S),
        "position_noise_m": POSITION_NOISE_M,
        "yaw_noise_rad": YAW_NOISE_RAD,
        "rate_hz": RATE_HZ,
    }
    for (name, family, h), values in errors.items():
        tag = _horizon_tag(h)
        arr = np.asarray(values)
        out[f"{name}_err_{tag}_{family}_m"] = float(arr.mean())
        out[f"{name}_err_{tag}_{family}_p90_m"] = float(np.percentile(arr, 90))
        out[f"{name}_err_{tag}_{family}_max_m"] = float(arr.max())
        out[f"{name}_err_{tag}_{family}_n"] = int(arr.size)
    for (name, family), values in yaw_errors.items():
        arr = np.asarray(values)
        out[f"{name}_yaw_err_1p5s_{family}_rad"] = float(arr.mean())
    for family in FAMILIES:
        for h in HORIZONS_S:
            tag = _horizon_tag(h)
            out[f"ratio_bezier_kalman_err_{tag}_{family}"] = (
                out[f"bezier_err_{tag}_{family}_m"] / out[f"kalman_err_{tag}_{family}_m"]
            )
    worst, worst_at = 0.0, ""
    for family in FAMILIES:
        for h in HORIZONS_S:
            tag = _horizon_tag(h)
            best = min(out[f"{name}_err_{tag}_{family}_m"] for name in BASELINES)
            ratio = out[f"{DEFAULT_PREDICTOR}_err_{tag}_{family}_m"] / best
            out[f"ratio_default_best_err_{tag}_{family}"] = ratio
            if ratio > worst:
                worst, worst_at = ratio, f"{family} {h:g}s"
    out["default_predictor"] = DEFAULT_PREDICTOR
    out["worst_error_ratio_to_best"] = worst
    out["worst_error_ratio_to_best_at"] = worst_at
    for name, values in update_ms.items():
        arr = np.asarray(values)
        out[f"{name}_update_ms_median"] = float(np.median(arr))
        out[f"{name}_update_ms_p90"] = float(np.percentile(arr, 90))
        out[f"{name}_updates"] = int(arr.size)
        out[f"{name}_status_counts"] = statuses[name]
    out["default_update_ms_median"] = out[f"{DEFAULT_PREDICTOR}_update_ms_median"]
    return out


def _horizon_tag(h: float) -> str:
    return f"{h:g}s".replace(".", "p")


def format_table(result: dict[str, Any]) -> str:
    """The human-readable table of a :func:`run` result."""
    lines = [
        f"prediction benchmark: {result['trials_per_family']} trials per family, seed {result['seed']}, "
        f"noise {1e3 * result['position_noise_m']:.0f} mm, {result['rate_hz']:.0f} Hz",
        "errors in mm: mean / p90 (ratio = Bezier mean : Kalman-CV mean; mm:best = multi_model mean : best",
        "mean of bezier / kalman_cv / kalman_ca; same run); bezier_ft = Bezier with Fast-Tracker's settings",
        "(N = 30, newest-point equality, kappa 1.2 s)",
        f"{'family':<10}{'ahead':>6} {'multi_model':>15} {'bezier':>15} {'kalman_cv':>15} {'kalman_ca':>15}"
        f" {'bezier_ft':>15} {'ratio':>7} {'mm:best':>7}",
    ]
    for family in result["families"]:
        for h in result["horizons_s"]:
            tag = _horizon_tag(h)
            cells = []
            for name in PREDICTORS:
                mean = 1e3 * result[f"{name}_err_{tag}_{family}_m"]
                p90 = 1e3 * result[f"{name}_err_{tag}_{family}_p90_m"]
                cells.append(f"{mean:6.1f} / {p90:6.1f}")
            ratio = result[f"ratio_bezier_kalman_err_{tag}_{family}"]
            to_best = result[f"ratio_default_best_err_{tag}_{family}"]
            lines.append(
                f"{family:<10}{h:>5.1f}s "
                + " ".join(f"{c:>15}" for c in cells)
                + f" {ratio:>7.2f} {to_best:>7.2f}"
            )
    lines.append(
        f"worst {result['default_predictor']} : best-of-three mean ratio "
        f"{result['worst_error_ratio_to_best']:.3f} ({result['worst_error_ratio_to_best_at']})"
    )
    lines.append("update time, ms: median / p90")
    for name in PREDICTORS:
        lines.append(
            f"  {name:<12} {result[f'{name}_update_ms_median']:.3f} / {result[f'{name}_update_ms_p90']:.3f}"
            f"   ({result[f'{name}_updates']} updates)"
        )
    ratio_t = result["bezier_update_ms_median"] / result["kalman_update_ms_median"]
    lines.append(f"  bezier:kalman median update time ratio {ratio_t:.1f}")
    lines.append(
        f"  default ({result['default_predictor']}) median update {result['default_update_ms_median']:.3f} ms"
    )
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    """CLI entry point."""
    parser = argparse.ArgumentParser(
        prog="python -m seqspa.bench.prediction", description=__doc__.split("\n")[0]
    )
    parser.add_argument("--json", type=Path, required=True, help="write the results to this JSON file")
    parser.add_argument("--trials", type=int, default=20, help="trials per motion family (default 20)")
    parser.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    args = parser.parse_args(argv)
    if args.trials < 1:
        parser.error("--trials must be >= 1")
    result = run(args.trials, args.seed)
    args.json.parent.mkdir(parents=True, exist_ok=True)
    args.json.write_text(json.dumps(result, indent=2, sort_keys=True) + "\n")
    print(format_table(result))
    print(f"wrote {args.json}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
