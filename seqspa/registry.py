"""Where seqspa finds the classical baselines (``baselines/`` in the repository), looked up lazily.

The repository's ``baselines/`` folder installs as the subpackage ``seqspa.baselines`` (not as a
top-level ``baselines``, a name other libraries use); in a source checkout the same folder is
importable as ``baselines`` from the checkout's root. Nothing in ``seqspa`` imports either at
module level: a method names its planner or controller (:data:`PLANNERS`, :data:`CONTROLLERS`) and
the loop builds it here, so importing seqspa never imports ompl, toppra or ruckig, and the baselines
(which use seqspa) are not part of an import cycle. Code that needs a baseline class imports it
from here, lazily (``from seqspa.registry import OmplToppraPlanner`` inside a function;
:data:`EXPORTS`).
"""

from __future__ import annotations

import importlib
from pathlib import Path
from types import ModuleType
from typing import Any

__all__ = [
    "BASELINE_PACKAGES",
    "CONTROLLERS",
    "PLANNERS",
    "baseline",
    "baseline_planner",
    "reactive_controller",
]

BASELINE_PACKAGES = ("seqspa.baselines", "baselines")
"""The baselines' package names: installed, then the source checkout's folder."""

PLANNERS = {"ompl_toppra": "ompl_toppra.OmplToppraPlanner"}
"""Baseline trajectory planner name -> module.class within the baselines' package."""
CONTROLLERS = {"ruckig": "ruckig_reactive.RuckigReactive", "pbvs": "pbvs.Pbvs"}
"""Reactive baseline name -> module.class within the baselines' package."""


EXPORTS = {
    "OmplToppraPlanner": "ompl_toppra",
    "OmplToppraSettings": "ompl_toppra",
    "PathTrajectory": "ompl_toppra",
    "direction_and_speed": "ompl_toppra",
    "RuckigReactive": "ruckig_reactive",
    "Pbvs": "pbvs",
}
"""Baseline names importable from this module (name -> module of the baselines' package)."""


def __getattr__(name: str) -> Any:
    if name in EXPORTS:
        return baseline(f"{EXPORTS[name]}.{name}")
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def _package_names() -> tuple[str, ...]:
    """The checkout's ``baselines`` first when this seqspa is a source checkout with that folder."""
    checkout = Path(__file__).resolve().parent.parent / "baselines" / "__init__.py"
    return tuple(reversed(BASELINE_PACKAGES)) if checkout.is_file() else BASELINE_PACKAGES


def _package() -> ModuleType:
    errors = []
    for name in _package_names():
        try:
            return importlib.import_module(name)
        except ModuleNotFoundError as error:
            if error.name != name:  # the package is there but one of its imports is missing
                raise
            errors.append(name)
    raise ModuleNotFoundError(
        f"seqspa's baselines are not importable (tried {', '.join(errors)}): install seqspa with "
        "`pip install .` from the repository, or run from its root"
    )


def baseline(path: str) -> Any:
    """An object of the baselines by ``module.name`` (e.g. ``"ompl_toppra.OmplToppraPlanner"``)."""
    module, _, name = path.rpartition(".")
    package = _package()
    return getattr(importlib.import_module(f"{package.__name__}.{module}"), name)


def baseline_planner(name: str, robot) -> Any:
    """A new baseline trajectory planner (:data:`PLANNERS`) for ``robot``."""
    if name not in PLANNERS:
        raise ValueError(f"baseline planner must be one of {sorted(PLANNERS)}, got {name!r}")
    return baseline(PLANNERS[name])(robot)


def reactive_controller(name: str, robot) -> Any:
    """A new reactive baseline (:data:`CONTROLLERS`) for ``robot``."""
    if name not in CONTROLLERS:
        raise ValueError(f"reactive controller must be one of {sorted(CONTROLLERS)}, got {name!r}")
    return baseline(CONTROLLERS[name])(robot)
