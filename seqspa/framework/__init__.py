"""The SeqSPA loop (METHOD.md sections 1 and 10): observe, predict, rank, plan, execute, replan."""

from __future__ import annotations

from seqspa.framework.episode import run_episode, run_loop
from seqspa.framework.interfaces import JointState, ObservationSource, RobotInterface
from seqspa.framework.methods import METHODS, MethodConfig, get_method
from seqspa.framework.result import FAILURE_CAUSES, EpisodeResult
from seqspa.framework.settings import EpisodeSettings
from seqspa.framework.stage import STAGES, Stage
from seqspa.framework.trace import EpisodeTrace, PlanRecord, TraceSample

__all__ = [
    "FAILURE_CAUSES",
    "METHODS",
    "STAGES",
    "EpisodeResult",
    "EpisodeSettings",
    "EpisodeTrace",
    "JointState",
    "MethodConfig",
    "ObservationSource",
    "PlanRecord",
    "RobotInterface",
    "Stage",
    "TraceSample",
    "get_method",
    "run_episode",
    "run_loop",
]
