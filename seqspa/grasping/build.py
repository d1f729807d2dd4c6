"""Building a grasp database: sample, evaluate in physics, rank, keep the best (METHOD.md section 2).

``build_database`` samples antipodal candidates (:mod:`seqspa.grasping.sampling`), draws a seeded
random subset of at most ``n_evaluate`` of them, evaluates each with noisy lifts in pybullet over a
process pool (:mod:`seqspa.grasping.evaluation`), sorts by success rate (ties: smaller friction-cone
angle, then grasp centre nearer the centre of mass), drops those below ``min_success`` and keeps the
best ``keep`` (600). A checkpoint file next to the output lets an interrupted build resume: it holds
the results so far, keyed by candidate index, and is only reused when the object, gripper, sampling,
evaluation and seed match (``n_evaluate``, ``keep`` and ``min_grasps`` may differ: a candidate's
result does not depend on them).

A build that keeps fewer than ``min_grasps`` (k = 10, the pregrasp clusters an episode needs)
raises :class:`~seqspa.grasping.diagnosis.GraspBuildError`, naming the step that lost them with the
counts of every step; it stops before the physics when the sampling already leaves fewer candidates.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import logging
import os
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from seqspa.grasping.clustering import DEFAULT_CLUSTERS
from seqspa.grasping.database import GraspDatabase
from seqspa.grasping.diagnosis import GraspBuildError, explain
from seqspa.grasping.evaluation import EvaluationSettings, evaluate_grasps
from seqspa.grasping.gripper import GripperModel, load_gripper
from seqspa.grasping.sampling import GraspCandidates, SamplingSettings, sample_antipodal
from seqspa.objects import ObjectModel, collision_summary

log = logging.getLogger("seqspa")


@dataclass(frozen=True)
class BuildSettings:
    """One database build. The noise of candidate i is seeded by (seed, i)."""

    seed: int = 0  # seeds the candidate subset and the physics noise (sampling has its own seed)
    n_evaluate: int = 800  # candidates evaluated in physics (a seeded random subset); 0 = all
    keep: int = 600  # K_db: the best grasps kept
    min_grasps: int = DEFAULT_CLUSTERS  # k: keeping fewer fails the build (0: no check)
    sampling: SamplingSettings = field(default_factory=SamplingSettings)
    evaluation: EvaluationSettings = field(default_factory=EvaluationSettings)

    def __post_init__(self) -> None:
        if self.keep < 1 or self.min_grasps < 0:
            raise ValueError(
                f"BuildSettings: need keep >= 1 and min_grasps >= 0, got {self.keep}, {self.min_grasps}"
            )
        if self.keep < self.min_grasps:
            raise ValueError(
                f"BuildSettings: keep ({self.keep}) is below min_grasps ({self.min_grasps}), so every build "
                "would fail: lower min_grasps (--min-grasps) too, for a database an episode cannot use"
            )
        if 0 < self.n_evaluate < self.min_grasps:
            raise ValueError(
                f"BuildSettings: n_evaluate ({self.n_evaluate}) is below min_grasps ({self.min_grasps}): "
                "evaluate at least as many candidates as the build must keep (--candidates, 0 = all)"
            )

    def to_json(self) -> dict[str, Any]:
        """The settings as plain JSON values."""
        return json.loads(json.dumps(dataclasses.asdict(self)))


RESULT_INDEPENDENT = ("n_evaluate", "keep", "min_grasps")
"""Settings a candidate's lift result does not depend on: a checkpoint stays valid when they change."""


def _settings_key(obj: ObjectModel, gripper: GripperModel, settings: BuildSettings) -> str:
    relevant = {k: v for k, v in settings.to_json().items() if k not in RESULT_INDEPENDENT}
    shape = collision_summary(obj)  # the lift test and the gripper checks collide this shape
    text = json.dumps([obj.digest, obj.mass_kg, gripper.digest, relevant, shape], sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def checkpoint_path(out: str | Path) -> Path:
    """The resume file of a database written to ``out``."""
    out = Path(out)
    return out.with_name(out.name + ".partial.npz")


def _load_checkpoint(path: Path, key: str) -> dict[int, tuple[int, int]]:
    if not path.is_file():
        return {}
    with np.load(path, allow_pickle=False) as data:
        if str(data["key"]) != key:
            raise ValueError(
                f"checkpoint {path} belongs to another object, gripper or settings: delete it, or build "
                "without --resume"
            )
        return {
            int(i): (int(s), int(n))
            for i, s, n in zip(data["index"], data["successes"], data["trials"], strict=True)
        }


def _save_checkpoint(path: Path, key: str, done: dict[int, tuple[int, int]]) -> None:
    index = np.array(sorted(done), dtype=np.int64)
    results = np.array([done[i] for i in index], dtype=np.int64).reshape(-1, 2)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp.npz")
    np.savez(tmp, key=np.array(key), index=index, successes=results[:, 0], trials=results[:, 1])
    tmp.replace(path)


def rank_grasps(
    success_rate: NDArray[np.float64],
    cone_angle: NDArray[np.float64],
    g: NDArray[np.float64],
    center_of_mass: NDArray[np.float64],
) -> NDArray[np.int64]:
    """Order (best first): success rate descending, then cone angle, then |g - com| ascending."""
    distance = np.linalg.norm(g - center_of_mass, axis=1)
    return np.lexsort((distance, cone_angle, -success_rate)).astype(np.int64)


def build_database(
    obj: ObjectModel,
    settings: BuildSettings | None = None,
    workers: int = 1,
    gripper: GripperModel | None = None,
    checkpoint: str | Path | None = None,
    resume: bool = False,
    progress: Callable[[int, int], None] | None = None,
) -> GraspDatabase:
    """Sample, evaluate and rank the grasps of one object.

    Args:
        obj: the object.
        settings: the build.
        workers: physics processes.
        gripper: default the project's gripper.
        checkpoint: resume file; results are written after every chunk (None: no checkpoint). The
            caller deletes it once the database is saved.
        resume: reuse the results already in ``checkpoint``.
        progress: called as ``progress(done, total)`` (candidates) after every chunk.

    Raises:
        GraspBuildError: (a ValueError) fewer than ``settings.min_grasps`` grasps survive: the message
            names the step that lost them (sampling, the stroke, the open-gripper collision checks,
            the lift test) with the counts, and what to try. Raised before the physics when the
            sampling leaves too few candidates.
        ValueError: a checkpoint of another build.
    """
    settings = settings or BuildSettings()
    gripper = gripper or load_gripper()
    started = time.perf_counter()
    try:
        candidates: GraspCandidates = sample_antipodal(obj, settings.sampling, gripper)
    except GraspBuildError as error:
        error.required = settings.min_grasps  # the build's requirement (the sampler's was "any")
        raise
    if len(candidates) < settings.min_grasps:
        raise explain(
            obj.name, candidates.counts, settings.min_grasps, fill=obj.fill, parts=len(obj.collision_parts)
        )
    rng = np.random.default_rng(settings.seed)
    n = len(candidates)
    chosen = np.sort(
        rng.choice(n, size=settings.n_evaluate, replace=False)
        if 0 < settings.n_evaluate < n
        else np.arange(n)
    )
    key = _settings_key(obj, gripper, settings)
    path = Path(checkpoint) if checkpoint is not None else None
    done: dict[int, tuple[int, int]] = {}
    if path is not None and resume:
        done = {i: r for i, r in _load_checkpoint(path, key).items() if i in set(chosen.tolist())}
        log.info("grasp build %s: resuming with %d of %d candidates done", obj.name, len(done), len(chosen))
    todo = np.array([i for i in chosen if int(i) not in done], dtype=np.int64)
    if progress is not None:
        progress(len(done), len(chosen))

    def on_chunk(index: NDArray[np.int64], results: NDArray[np.int64]) -> None:
        for i, (s, t) in zip(index, results, strict=True):
            done[int(i)] = (int(s), int(t))
        if path is not None:
            _save_checkpoint(path, key, done)
        if progress is not None:
            progress(len(done), len(chosen))

    eval_started = time.perf_counter()
    if len(todo):
        evaluate_grasps(
            obj,
            candidates.T_OG[todo],
            todo,
            settings.seed,
            settings.evaluation,
            workers,
            gripper=gripper,
            on_chunk=on_chunk,
        )
    eval_seconds = time.perf_counter() - eval_started

    results = np.array([done[int(i)] for i in chosen], dtype=np.int64).reshape(-1, 2)
    n_trials = settings.evaluation.n_trials
    rate = results[:, 0] / float(n_trials)
    evaluated = candidates.subset(chosen)
    order = rank_grasps(rate, evaluated.cone_angle, evaluated.g, obj.center_of_mass)
    good = order[rate[order] >= settings.evaluation.min_success]
    kept = good[: settings.keep]
    dropped_low = int(len(order) - len(good))
    counts = {
        **candidates.counts,
        "evaluated": int(len(chosen)),
        "lifted": int(len(good)),
        "dropped_low_success": dropped_low,
        "kept": int(len(kept)),
        "trials_run": int(results[:, 1].sum()),
    }
    log.info(
        "grasp build %s: %d evaluated, %d below success %.2f dropped, %d kept",
        obj.name,
        len(chosen),
        dropped_low,
        settings.evaluation.min_success,
        len(kept),
    )
    if len(kept) < settings.min_grasps:
        best = float(rate.max()) if len(rate) else 0.0
        raise explain(
            obj.name,
            counts,
            settings.min_grasps,
            kept=len(kept),
            detail=f"success rate >= {settings.evaluation.min_success:.2f} needed; best {best:.2f}, "
            f"{int(np.count_nonzero(rate == 0.0))} of {len(rate)} candidates never lifted",
            fill=obj.fill,
            parts=len(obj.collision_parts),
        )
    if len(kept) < settings.keep:
        log.warning("grasp build %s: only %d grasps survive (wanted %d)", obj.name, len(kept), settings.keep)
    import seqspa

    metadata = {
        "object": {
            "name": obj.name,
            "digest": obj.digest,
            "mass_kg": obj.mass_kg,
            "mass_source": obj.mass_source,
            "source": obj.source,
            "inertia_source": obj.inertia_source,
            "repair": obj.repair,
            "extents_m": np.round(obj.extents, 6).tolist(),
            "collision": collision_summary(obj),
        },
        "gripper": {
            "name": gripper.name,
            "digest": gripper.digest,
            "max_opening_m": gripper.max_opening_m,
            "pad_width_m": gripper.pad_width_m,
        },
        "seeds": {"build": settings.seed, "sampling": settings.sampling.seed},
        "settings": settings.to_json(),
        "counts": counts,
        "timing": {
            "total_s": round(time.perf_counter() - started, 3),
            "evaluation_s": round(eval_seconds, 3),
            "evaluated_this_run": int(len(todo)),
            "workers": int(workers),
        },
        "seqspa_version": seqspa.__version__,
    }
    selected = evaluated.subset(kept)
    return GraspDatabase(
        T_OG=selected.T_OG,
        g=selected.g,
        axis=selected.axis,
        u=selected.u,
        l=selected.l,
        w=gripper.pad_width_m,
        contacts=selected.contacts,
        cone_angle=selected.cone_angle,
        success_rate=rate[kept],
        successes=results[kept, 0],
        trials=results[kept, 1],
        candidate_index=chosen[kept],
        metadata=metadata,
    )
