"""Campaign throughput: simulated seconds per wall second of one worker, this checkout against another.

``python -m seqspa.bench.sim_speed --conditions 1-7 --methods full --trials 1 --seed 0 --baseline DIR``
runs the campaign's episodes (the keys and episode seeds of :mod:`seqspa.bench.campaign`, planning time
charged ``fixed`` unless ``--measured``) in one worker process per checkout: this one and, with
``--baseline``, the checkout at DIR (a ``git worktree`` of an older commit; it uses this interpreter's
built ``_core``). The workers run the same episodes one at a time, taking turns (which one goes first
alternates), so that both see the same load of the machine. Each worker runs one episode first to fill
its per-process caches (models, planners, filters), as a campaign worker does, and it is not counted.

Printed and written (``--json``): per checkout, the episodes, simulated time, wall and CPU time, and
the speed = simulated s / wall s (total and median over episodes; and per CPU second, which depends
less on the other work on the machine). In deterministic mode the two checkouts must give the same
simulated time per episode, and the table says whether they did. Never a test gate (STYLE 12).
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
from pathlib import Path
from typing import Any

__all__ = ["main", "speed_table"]

_MARK = "@@sim_speed "
_WORKER = r"""
import json, sys, time
from seqspa.framework import EpisodeSettings, run_episode
from seqspa.sim.conditions import make_episode
settings = EpisodeSettings(charge_planning_time=sys.argv[1])
for line in sys.stdin:
    task = json.loads(line)
    wall0, cpu0 = time.perf_counter(), time.process_time()
    result = run_episode(make_episode(task["condition"], task["object_name"], task["seed"]), task["method"],
                         settings=settings)
    out = {"wall_s": time.perf_counter() - wall0, "cpu_s": time.process_time() - cpu0,
           "sim_s": result.end_time_s, "success": result.success, "failure": result.failure}
    sys.stdout.write("@@sim_speed " + json.dumps(out) + "\n")
    sys.stdout.flush()
"""


class _Worker:
    """One worker process running episodes with the sources of ``checkout``."""

    def __init__(self, checkout: Path, charge: str) -> None:
        env = dict(os.environ, PYTHONPATH=str(checkout))
        self.process = subprocess.Popen(
            [sys.executable, "-c", _WORKER, charge],
            cwd=checkout,
            env=env,
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            stderr=subprocess.DEVNULL,
            text=True,
        )

    def run(self, task: dict[str, Any]) -> dict[str, Any]:
        assert self.process.stdin is not None and self.process.stdout is not None
        self.process.stdin.write(json.dumps(task) + "\n")
        self.process.stdin.flush()
        for line in self.process.stdout:
            if line.startswith(_MARK):
                return json.loads(line[len(_MARK) :])
        raise RuntimeError(f"a sim_speed worker ended (exit {self.process.wait()})")

    def close(self) -> None:
        assert self.process.stdin is not None and self.process.stdout is not None
        self.process.stdin.close()
        self.process.wait()
        self.process.stdout.close()


def _stats(runs: list[dict[str, Any]]) -> dict[str, Any]:
    sim = sum(r["sim_s"] for r in runs)
    wall = sum(r["wall_s"] for r in runs)
    cpu = sum(r["cpu_s"] for r in runs)
    return {
        "episodes": len(runs),
        "successes": sum(bool(r["success"]) for r in runs),
        "sim_s": sim,
        "wall_s": wall,
        "cpu_s": cpu,
        "speed": sim / wall,
        "speed_median": statistics.median(r["sim_s"] / r["wall_s"] for r in runs),
        "speed_per_cpu_s": sim / cpu,
        "speed_per_cpu_s_median": statistics.median(r["sim_s"] / r["cpu_s"] for r in runs),
    }


def speed_table(stats: dict[str, dict[str, Any]]) -> str:
    """A Markdown table of the per-checkout statistics of :func:`main`'s JSON."""
    lines = [
        "| checkout | episodes | simulated s | wall s | CPU s | sim s / wall s (median) "
        "| sim s / CPU s (median) |",
        "|---|---|---|---|---|---|---|",
    ]
    for label, s in stats.items():
        lines.append(
            f"| {label} | {s['episodes']} | {s['sim_s']:.1f} | {s['wall_s']:.1f} | {s['cpu_s']:.1f} | "
            f"{s['speed']:.2f} ({s['speed_median']:.2f}) | "
            f"{s['speed_per_cpu_s']:.2f} ({s['speed_per_cpu_s_median']:.2f}) |"
        )
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    from seqspa.bench.campaign import campaign_keys, episode_seed
    from seqspa.cli_bench import parse_conditions
    from seqspa.objects import OBJECT_NAMES

    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--conditions", default="1-7")
    parser.add_argument("--methods", default="full")
    parser.add_argument("--objects", default="all")
    parser.add_argument("--trials", type=int, default=1)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--baseline", type=Path, help="another checkout to compare with, run in turns")
    parser.add_argument("--measured", action="store_true", help="charge measured planning time")
    parser.add_argument("--json", type=Path)
    args = parser.parse_args(argv)
    objects = list(OBJECT_NAMES) if args.objects == "all" else args.objects.split(",")
    keys = campaign_keys(parse_conditions(args.conditions), args.methods.split(","), objects, args.trials)
    tasks = [
        {**k._asdict(), "seed": episode_seed(args.seed, k.condition, k.object_name, k.trial)} for k in keys
    ]
    here = Path(__file__).resolve().parents[2]
    checkouts = {"this checkout": here}
    if args.baseline is not None:
        checkouts["baseline " + str(args.baseline)] = args.baseline.resolve()
    charge = "measured" if args.measured else "fixed"
    workers = {label: _Worker(path, charge) for label, path in checkouts.items()}
    runs: dict[str, list[dict[str, Any]]] = {label: [] for label in workers}
    try:
        warm = {**tasks[0], "trial": -1, "seed": tasks[0]["seed"] + 1}
        for worker in workers.values():
            worker.run(warm)
        for index, task in enumerate(tasks):
            order = list(workers) if index % 2 == 0 else list(workers)[::-1]
            for label in order:
                runs[label].append({**task, **workers[label].run(task)})
            print(
                f"{index + 1}/{len(tasks)} c{task['condition']} {task['method']} {task['object_name']}: "
                + ", ".join(f"{r[-1]['sim_s'] / r[-1]['wall_s']:.2f}x" for r in runs.values()),
                file=sys.stderr,
                flush=True,
            )
    finally:
        for worker in workers.values():
            worker.close()
    stats = {label: _stats(r) for label, r in runs.items()}
    print(speed_table(stats))
    if len(runs) == 2 and charge == "fixed":
        a, b = runs.values()
        same = all(
            x["sim_s"] == y["sim_s"] and x["failure"] == y["failure"] for x, y in zip(a, b, strict=True)
        )
        print(f"same simulated time and outcome in every episode: {same}")
    if args.json is not None:
        args.json.write_text(json.dumps({"stats": stats, "runs": runs}, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
