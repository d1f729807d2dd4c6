"""The SeqSPA loop (METHOD.md sections 1 and 10): observe, predict, rank, plan, execute, replan."""

from __future__ import annotations

from seqspa.framework.episode import FAILURE_CAUSES, STAGES, EpisodeResult, EpisodeSettings, run_episode
from seqspa.framework.methods import METHODS, MethodConfig, get_method
from seqspa.framework.trace import EpisodeTrace, PlanRecord, TraceSample

__all__ = [
    "FAILURE_CAUSES",
    "METHODS",
    "STAGES",
    "EpisodeResult",
    "EpisodeSettings",
    "EpisodeTrace",
    "MethodConfig",
    "PlanRecord",
    "TraceSample",
    "get_method",
    "run_episode",
]
