"""Build a request corpus: every planning request of seeded ``full`` episodes, recorded by the loop.

``python -m seqspa.bench.corpus --out FILE [--seed 1] [--trials 1] [--conditions 1-7] [--workers 2]``

One episode per (condition, object, trial), every shipped object, the campaign's episode seeds
(:func:`seqspa.bench.campaign.episode_seed`, the same episodes a campaign of that seed runs), in the
deterministic mode (``charge_planning_time="fixed"``: 5 ms charged per plan, no wall-clock budget), so
the same code and arguments give the same corpus on any machine. Requests are in (condition, object,
trial, request) order. The file: :func:`seqspa.framework.requests.save_requests`.
"""

from __future__ import annotations

import argparse
import multiprocessing
import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from seqspa.framework.requests import PlanningRequest, save_requests

DEFAULT_SEED = 1  # the tuning corpus; README tables are also reported on a held-out seed
SHIPPED_CORPUS = "corpus/requests_full_seed1.npz"  # under assets/: the default corpus


def default_corpus() -> Path:
    """The shipped corpus (assets/corpus/; how it was made is in its ``info`` and assets/corpus/README.md)."""
    from seqspa.robot_description import assets_dir

    return assets_dir() / SHIPPED_CORPUS


def episode_requests(task: tuple[int, str, int, int, str]) -> list[dict[str, Any]]:
    """The request trees of one episode (condition, object, trial, campaign seed, method)."""
    from seqspa.bench.campaign import episode_seed
    from seqspa.framework import EpisodeSettings, run_episode
    from seqspa.sim.conditions import make_episode

    condition, object_name, trial, seed, method = task
    spec = make_episode(condition, object_name, episode_seed(seed, condition, object_name, trial))
    requests: list[PlanningRequest] = []
    run_episode(spec, method, settings=EpisodeSettings(charge_planning_time="fixed"), requests=requests)
    return [r.to_tree() for r in requests]


def build_corpus(
    out: Path,
    conditions: Sequence[int] = tuple(range(1, 8)),
    trials: int = 1,
    seed: int = DEFAULT_SEED,
    workers: int = 2,
    method: str = "full",
) -> tuple[list[PlanningRequest], dict[str, Any]]:
    """Run the episodes, write the corpus to ``out``; (requests, info)."""
    from seqspa.objects import OBJECT_NAMES

    tasks = [(c, o, k, seed, method) for c in conditions for o in OBJECT_NAMES for k in range(trials)]
    start = time.perf_counter()
    if workers > 1:
        with multiprocessing.get_context("spawn").Pool(workers) as pool:  # pybullet must not be forked
            trees = pool.map(episode_requests, tasks, chunksize=1)
    else:
        trees = [episode_requests(task) for task in tasks]
    requests = [PlanningRequest.from_tree(tree) for episode in trees for tree in episode]
    info = {
        "made_by": "python -m seqspa.bench.corpus",
        "method": method,
        "seed": seed,
        "conditions": list(conditions),
        "objects": list(OBJECT_NAMES),
        "trials": trials,
        "episodes": len(tasks),
        "episode_settings": {"charge_planning_time": "fixed"},
        "build_wall_s": round(time.perf_counter() - start, 1),
    }
    save_requests(out, requests, info)
    return requests, info


def main(argv: list[str] | None = None) -> int:
    from seqspa.cli_bench import parse_conditions

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, required=True, help="the corpus file to write (.npz)")
    parser.add_argument("--seed", type=int, default=DEFAULT_SEED, help="campaign seed of the episodes")
    parser.add_argument("--trials", type=int, default=1, help="episodes per condition and object")
    parser.add_argument("--conditions", default="1-7", help="working conditions: 1-7, 1,3,5 or a mix")
    parser.add_argument("--method", default="full", help="the method whose requests are recorded")
    parser.add_argument("--workers", type=int, default=2)
    args = parser.parse_args(argv)
    if args.trials < 1 or args.workers < 1:
        parser.error("--trials and --workers must be >= 1")
    requests, info = build_corpus(
        args.out, parse_conditions(args.conditions), args.trials, args.seed, args.workers, args.method
    )
    print(
        f"{len(requests)} requests from {info['episodes']} episodes in {info['build_wall_s']} s -> {args.out}"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
