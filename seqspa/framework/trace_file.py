"""A saved episode trace: one JSON file (``seqspa demo`` writes ``demo/trace.json``).

Layout (version :data:`TRACE_FILE_VERSION`)::

    {"format": "seqspa-trace", "version": 1,
     "scene": TraceScene.to_dict(),      # shapes: object mesh, obstacle boxes, conveyor
     "trace": EpisodeTrace.to_dict()}    # samples and plans over simulated time

Plain JSON (no pickle, no NaN); :func:`load_trace` checks the format, the version and every field,
and raises :class:`TraceFileError` (a ValueError) naming what is wrong.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from seqspa.framework.trace import EpisodeTrace
from seqspa.framework.trace_scene import TraceScene

__all__ = ["TRACE_FILE_FORMAT", "TRACE_FILE_VERSION", "TraceFileError", "load_trace", "save_trace"]

TRACE_FILE_FORMAT = "seqspa-trace"
TRACE_FILE_VERSION = 1


class TraceFileError(ValueError):
    """A trace file that cannot be read: not JSON, another format or version, a malformed field."""


def save_trace(path: str | Path, trace: EpisodeTrace, scene: TraceScene) -> Path:
    """Write ``trace`` and its ``scene`` as one JSON file (parents created); return the path."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    document = {
        "format": TRACE_FILE_FORMAT,
        "version": TRACE_FILE_VERSION,
        "scene": scene.to_dict(),
        "trace": trace.to_dict(),
    }
    path.write_text(json.dumps(document, allow_nan=False, separators=(",", ":")))
    return path


def load_trace(path: str | Path) -> tuple[EpisodeTrace, TraceScene]:
    """Read a file of :func:`save_trace`: (the trace, its scene).

    Raises:
        FileNotFoundError: no such file.
        TraceFileError: not JSON, not a seqspa trace, another version, or a malformed field (named).
    """
    path = Path(path)
    try:
        document: Any = json.loads(path.read_text())
    except (UnicodeDecodeError, json.JSONDecodeError) as error:
        raise TraceFileError(f"{path}: not a JSON trace file ({error})") from None
    if not isinstance(document, dict) or document.get("format") != TRACE_FILE_FORMAT:
        found = document.get("format") if isinstance(document, dict) else type(document).__name__
        raise TraceFileError(
            f"{path}: not a seqspa trace file (format {found!r}, expected {TRACE_FILE_FORMAT!r}; "
            "`seqspa demo` writes one: demo/trace.json)"
        )
    version = document.get("version")
    if version != TRACE_FILE_VERSION:
        raise TraceFileError(
            f"{path}: trace file version {version!r} is not supported (this seqspa reads version "
            f"{TRACE_FILE_VERSION}); write it again with this seqspa (`seqspa demo`)"
        )
    for key in ("scene", "trace"):
        if not isinstance(document.get(key), dict):
            raise TraceFileError(f"{path}: the {key!r} block is missing")
    try:
        return EpisodeTrace.from_dict(document["trace"]), TraceScene.from_dict(document["scene"])
    except ValueError as error:
        raise TraceFileError(f"{path}: {error}") from None
