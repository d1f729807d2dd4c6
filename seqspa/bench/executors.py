"""Where a campaign's episodes run: in this process, in a pool of local processes, or as Ray tasks.

Each yields (task, row as one line of JSON text) as episodes finish; only the caller writes rows.
"""

from __future__ import annotations

import json
import logging
import os
import time
import traceback
from collections.abc import Generator
from pathlib import Path
from typing import Any

from seqspa.bench.campaign_rows import CampaignError, error_line, error_row, jsonable

__all__ = ["MAX_POOL_RESTARTS", "processes", "ray_tasks", "run_one", "serial"]

_LOG = logging.getLogger("seqspa")

MAX_POOL_RESTARTS = 3
"""Process pool restarts after a worker died, per run."""


def run_one(task: dict[str, Any]) -> str:
    """Run one episode (in a worker) and return its row as one line of JSON text (no newline)."""
    wall0, cpu0 = time.perf_counter(), time.process_time()
    try:
        from seqspa.framework import run_episode
        from seqspa.object_registry import ObjectEntry, register_entry
        from seqspa.sim.conditions import make_episode

        if task.get("object") is not None:  # the campaign's object, also in a fresh worker process
            register_entry(ObjectEntry.from_dict(task["object"]), override=True)
        spec = make_episode(task["condition"], task["object_name"], task["episode_seed"], task.get("belt"))
        row = run_episode(spec, method=task["method_spec"], settings=task["settings"]).to_dict()
        row["method"] = task["method"]
    except Exception as error:  # an episode that raises is a row, not the end of the campaign
        row = error_row(task, f"{type(error).__name__}: {error}", traceback.format_exc())
    row.update(trial=task["trial"], episode_seed=task["episode_seed"])
    row["wall_time_s"] = time.perf_counter() - wall0
    row["cpu_time_s"] = time.process_time() - cpu0
    return json.dumps(jsonable(row), allow_nan=False)


def watch_parent(parent_pid: int, period_s: float = 1.0) -> None:
    """Worker initializer: exit when the runner process is gone (killed), not after the episode."""
    import threading

    def watch() -> None:
        while os.getppid() == parent_pid:
            time.sleep(period_s)
        os._exit(1)

    threading.Thread(target=watch, name="seqspa-parent-watch", daemon=True).start()


def serial(tasks: list[dict[str, Any]]) -> Generator[tuple[dict[str, Any], str]]:
    for task in tasks:
        yield task, run_one(task)


def processes(tasks: list[dict[str, Any]], workers: int) -> Generator[tuple[dict[str, Any], str]]:
    """Results as they complete from a ``spawn`` process pool; restarts the pool if a worker dies."""
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor, as_completed
    from concurrent.futures.process import BrokenProcessPool

    remaining, restarts = list(tasks), 0
    context = multiprocessing.get_context("spawn")  # pybullet clients must not be forked
    while remaining:
        finished: set[int] = set()
        pool = ProcessPoolExecutor(
            max_workers=min(workers, len(remaining)),
            mp_context=context,
            initializer=watch_parent,
            initargs=(os.getpid(),),
        )
        clean = False
        try:
            futures = {pool.submit(run_one, task): index for index, task in enumerate(remaining)}
            for future in as_completed(futures):
                index = futures[future]
                try:
                    line = future.result()
                except BrokenProcessPool:
                    raise
                except Exception as error:  # e.g. a task that could not be sent to the worker
                    line = error_line(remaining[index], error)
                finished.add(index)
                yield remaining[index], line
            clean = True
            remaining = []
        except BrokenProcessPool:
            remaining = [task for index, task in enumerate(remaining) if index not in finished]
            restarts += 1
            if restarts > MAX_POOL_RESTARTS:
                raise CampaignError(
                    f"worker processes died {restarts} times; {len(remaining)} episodes left: rerun the "
                    "same command to resume (an episode that crashes its process every time can be "
                    "found with executor='serial')"
                ) from None
            _LOG.warning(
                "a worker process died; restarting the pool for the %d unfinished episodes", len(remaining)
            )
        finally:
            pool.shutdown(wait=clean, cancel_futures=not clean)


def ray_tasks(
    tasks: list[dict[str, Any]], workers: int, address: str | None
) -> Generator[tuple[dict[str, Any], str]]:
    """Results as they complete from Ray tasks (a local instance unless ``address`` is given)."""
    try:
        import ray
    except ImportError as error:
        raise CampaignError(
            f"executor='ray' needs Ray ({error}); install the extra: pip install 'seqspa[ray]'"
        ) from None
    started = not ray.is_initialized()
    if started:
        # Workers import the seqspa this process runs (not a source tree without its built extension
        # that happens to be their working directory).
        import seqspa

        package_root = str(Path(seqspa.__file__).resolve().parent.parent)
        path = os.pathsep.join(p for p in (package_root, os.environ.get("PYTHONPATH", "")) if p)
        runtime_env = {"env_vars": {"PYTHONPATH": path}}
        if address:
            ray.init(address=address, log_to_driver=False, runtime_env=runtime_env)
        else:
            ray.init(num_cpus=workers, include_dashboard=False, log_to_driver=False, runtime_env=runtime_env)
    try:
        remote = ray.remote(num_cpus=1)(run_one)
        pending = {remote.remote(task): task for task in tasks}
        while pending:
            ready, _ = ray.wait(list(pending), num_returns=1)
            for ref in ready:
                task = pending.pop(ref)
                try:
                    line = ray.get(ref)
                except Exception as error:  # the task failed inside Ray (worker died, ...)
                    line = error_line(task, error)
                yield task, line
    finally:
        if started:
            ray.shutdown()
