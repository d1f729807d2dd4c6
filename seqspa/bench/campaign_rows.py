"""A campaign's rows as JSON: plain values, and the row of an episode that raised (failure "error")."""

from __future__ import annotations

import dataclasses
import json
import math
from typing import Any

import numpy as np

__all__ = ["ERROR_FAILURE", "CampaignError", "error_line", "error_row", "jsonable"]

ERROR_FAILURE = "error"
"""The failure of an episode that raised (a harness error; its message is the row's ``detail``)."""


class CampaignError(ValueError):
    """Bad campaign parameters, a folder that does not match them, or an unreadable results file."""


def jsonable(value: Any) -> Any:
    """``value`` as plain JSON (dataclasses as dicts, tuples as lists, non-finite floats as None)."""
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return jsonable(dataclasses.asdict(value))
    if isinstance(value, dict):
        return {str(k): jsonable(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [jsonable(v) for v in value]
    if isinstance(value, np.generic):
        return jsonable(value.item())
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if value is None or isinstance(value, bool | int | float | str):
        return value
    return repr(value)


def error_row(task: dict[str, Any], message: str, trace: str = "") -> dict[str, Any]:
    row: dict[str, Any] = {
        "condition": task["condition"],
        "object_name": task["object_name"],
        "seed": task["episode_seed"],
        "method": task["method"],
        "success": False,
        "failure": ERROR_FAILURE,
        "grasp_time_s": None,
        "detail": message,
    }
    if trace:
        row["error_traceback"] = trace
    row.update(trial=task["trial"], episode_seed=task["episode_seed"], wall_time_s=None, cpu_time_s=None)
    return row


def error_line(task: dict[str, Any], error: BaseException) -> str:
    return json.dumps(jsonable(error_row(task, f"{type(error).__name__}: {error}")), allow_nan=False)
