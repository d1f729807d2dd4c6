"""seqspa: real-time dynamic grasping with the sequential Sense-Plan-Act framework.

Public API (see the README): :class:`Robot` and its :class:`RobotSpec`; the motion predictors
(:class:`BezierPredictor`, :class:`KalmanPredictor`) and their :class:`Motion` value;
:func:`register_object` (user objects for episodes, :mod:`seqspa.object_registry`). Grasping,
planning, the framework and the simulator build on these.
"""

from __future__ import annotations

import logging

import seqspa._checkout  # noqa: F401 (first: in a source checkout, finds the built _core)
from seqspa._core import SeqspaError
from seqspa.object_registry import register_object
from seqspa.prediction import (
    BezierPredictor,
    BezierPredictorSettings,
    KalmanPredictor,
    KalmanPredictorSettings,
    Motion,
    PredictionStatus,
)
from seqspa.robot import (
    HOME_Q,
    ControlSpheres,
    JointLimits,
    OrientedBoxes,
    Robot,
    RobotSpec,
    SphereLayout,
)

__version__ = "0.1.0"
__all__ = [
    "HOME_Q",
    "BezierPredictor",
    "BezierPredictorSettings",
    "KalmanPredictor",
    "KalmanPredictorSettings",
    "Motion",
    "PredictionStatus",
    "ControlSpheres",
    "JointLimits",
    "OrientedBoxes",
    "Robot",
    "RobotSpec",
    "SeqspaError",
    "SphereLayout",
    "__version__",
    "register_object",
]

logging.getLogger("seqspa").addHandler(logging.NullHandler())
