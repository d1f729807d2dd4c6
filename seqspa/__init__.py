"""seqspa: real-time dynamic grasping with the sequential Sense-Plan-Act framework.

Public API (see the README): :class:`Robot` and its :class:`RobotSpec`; the motion predictors
(:class:`BezierPredictor`, :class:`KalmanPredictor`) and their :class:`Motion` value. Grasping,
planning, the framework and the simulator build on these.
"""

from __future__ import annotations

import logging
import sysconfig
from pathlib import Path


def _use_installed_core() -> None:
    """In a source checkout (``python -m seqspa...`` from its root puts the checkout first on
    sys.path), the package has no built extension: take ``_core`` from the installed seqspa of this
    interpreter (``make setup`` installs it from the same sources)."""
    here = Path(__file__).resolve().parent
    if any(here.glob("_core*.so")) or any(here.glob("_core*.pyd")):
        return
    for key in ("platlib", "purelib"):
        installed = Path(sysconfig.get_paths()[key]) / "seqspa"
        if installed.resolve() != here and any(installed.glob("_core*")):
            __path__.append(str(installed))  # noqa: F821 (the package's own search path)
            return


_use_installed_core()

from seqspa._core import SeqspaError  # noqa: E402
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
]

logging.getLogger("seqspa").addHandler(logging.NullHandler())
