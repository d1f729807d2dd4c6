"""Motion prediction for the target and every moving obstacle (METHOD.md section 6).

One predictor instance runs per moving body. Each perception tick calls ``update(t, position, yaw)``
with the observation's own time stamp (s, the simulator's clock); the predictor returns an
:class:`UpdateResult` and keeps the latest :class:`Motion`.

- :class:`BezierPredictor`: the Fast-Tracker predictor. A sliding queue of the last N = 30
  observations; per update a degree-5 Bezier curve over the queue span T_h plus a 1.5 s horizon is
  fitted by a constrained QP (time-varying confidence weights, acceleration smoothness, the curve
  through the newest observation, velocity and acceleration bounds on the control-point
  differences); beyond the horizon a straight-line tail from the curve's end velocity.
- :class:`KalmanPredictor`: a constant-velocity (or constant-acceleration) Kalman filter baseline
  with the same interface.
- :class:`MultiModelPredictor` (issue 19): the Bezier predictor, Kalman CV / CA and two constant-turn
  models side by side, the Motion taken from the one whose recent predictions scored best against the
  newest observations; same interface, C++ update (:func:`update_multi_model_predictors` for many).

Both return the same :class:`Motion` value: a Bezier curve on [t_start, t_start + duration] with a
straight-line tail, so the planner evaluates one representation (``Motion.to_arrays()``). A
polynomial of degree <= 2 (the Kalman extrapolation) is a Bezier curve of degree 5 exactly.

The Bezier predictor's update runs in C++ (``seqspa._core.BezierPredictor``: the gate, the queue,
three 6-variable QPs, one per axis, solved exactly by a primal active-set method from the always
feasible start "every control point at the newest observation", and the yaw fit);
:func:`update_bezier_predictors` updates every tracked body in one call. ProxQP (``proxsuite``) is the
reference the tests compare the solver with.

Yaw (rad, about world z) is optional. When observations carry yaw, the Motion carries a yaw at the
newest observation and a constant yaw rate from a weighted line fit over the queue (``yaw_model =
"rate"``), or the latest yaw held (``yaw_model = "hold"``). Yaw has no horizon: it stays linear.

Bad observations never raise and never produce NaN: non-finite values, time stamps that do not
increase, and jumps faster than ``outlier_speed_mps`` are rejected (the status says which) and the
previous Motion is kept. A wrong argument *shape* is a programming error and raises ``ValueError``.
"""

from __future__ import annotations

from seqspa.prediction.bernstein import (
    bernstein_basis,
    bernstein_gram,
    confidence_weights,
    difference_matrix,
    polynomial_to_bezier,
)
from seqspa.prediction.bezier import (
    BezierPredictor,
    BezierPredictorSettings,
    BezierQP,
    build_bezier_qp,
    update_bezier_predictors,
)
from seqspa.prediction.kalman import KalmanPredictor, KalmanPredictorSettings
from seqspa.prediction.motion import Motion, prediction_error
from seqspa.prediction.multi_model import (
    MULTI_MODEL_NAMES,
    MultiModelPredictor,
    MultiModelPredictorSettings,
    update_multi_model_predictors,
)
from seqspa.prediction.observations import ObservationGateSettings, PredictionStatus, UpdateResult

__all__ = [
    "MULTI_MODEL_NAMES",
    "BezierPredictor",
    "BezierPredictorSettings",
    "BezierQP",
    "KalmanPredictor",
    "KalmanPredictorSettings",
    "Motion",
    "MultiModelPredictor",
    "MultiModelPredictorSettings",
    "ObservationGateSettings",
    "PredictionStatus",
    "UpdateResult",
    "bernstein_basis",
    "bernstein_gram",
    "build_bezier_qp",
    "confidence_weights",
    "difference_matrix",
    "polynomial_to_bezier",
    "prediction_error",
    "update_bezier_predictors",
    "update_multi_model_predictors",
]
