"""The fault campaign: the same episodes with each class of injected fault, and the table of them.

``run_fault_campaign(out_dir, ...)`` (CLI: ``seqspa bench run --mode faults``) runs one campaign
(:func:`seqspa.bench.campaign.run_campaign`) per fault class of :data:`FAULT_CLASSES` into
``out_dir/<class>/``, every one with the same keys and episode seeds (common random numbers: the
class ``clean`` is the same episodes without faults), and marks the folder with ``faults.json``.
``fault_report(out_dir)`` (CLI: ``seqspa bench report``, which recognizes the folder) writes
``faults.md`` and ``faults.json``'s summary: per class the success rate with its Wilson 95 % interval,
the change against ``clean``, the collisions (all of them, and those of episodes whose clean twin did
not collide: *caused by the fault*), the emergency stops on stale observations, the median grasp
time, the failure causes, and the success per condition.

The fault rates are our choice ([R], not tuned: each makes its fault happen in most episodes
without making every episode a test of that fault alone); the classes are issue 18's list.
"""

from __future__ import annotations

import dataclasses
import json
from collections import Counter
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from seqspa.bench.campaign import EPISODES_FILE, CampaignError, read_episodes, row_key, run_campaign
from seqspa.bench.report import cell_stats
from seqspa.framework import EpisodeSettings
from seqspa.framework.faults import FaultSettings

__all__ = [
    "FAULT_CLASSES",
    "FAULT_FILE",
    "fault_report",
    "fault_summary",
    "is_fault_campaign",
    "run_fault_campaign",
]

FAULT_FILE = "faults.json"
FAULT_FORMAT = "seqspa-fault-campaign"
COLLISION_FAILURES = ("collision", "self_collision")

FAULT_CLASSES: dict[str, FaultSettings] = {
    "clean": FaultSettings(),
    # bursts of 0.2-1.0 s starting 0.3 times a second: about a fifth of the frames lost
    "drop_target": FaultSettings(drop_rate_hz=0.3, drop_bodies="target"),
    "drop_obstacles": FaultSettings(drop_rate_hz=0.3, drop_bodies="obstacles"),
    "drop_all": FaultSettings(drop_rate_hz=0.3, drop_bodies="all"),
    # stretches of 0.5-2.0 s at 250 ms instead of 50 ms, starting 0.3 times a second
    "latency": FaultSettings(spike_rate_hz=0.3),
    # the target hidden for the whole of APPROACH (the gripper between the camera and the object)
    "occlusion": FaultSettings(occluded_stages=("approach",)),
    # one obstacle observation in 20 placed 0.5 m off: about one a second per obstacle
    "outliers": FaultSettings(outlier_probability=0.05),
    # one planner call in five raises / returns no candidate
    "planner_raise": FaultSettings(planner_fault_probability=0.2, planner_fault="raise"),
    "planner_empty": FaultSettings(planner_fault_probability=0.2, planner_fault="empty"),
}
"""Fault class name -> the injected faults (``clean``: none)."""


def is_fault_campaign(out_dir: str | Path) -> bool:
    """Whether ``out_dir`` holds a fault campaign (its ``faults.json``)."""
    return (Path(out_dir) / FAULT_FILE).exists()


def _classes(classes: Sequence[str] | str) -> list[str]:
    names = list(FAULT_CLASSES) if classes == "all" else [str(c) for c in classes]
    unknown = [c for c in names if c not in FAULT_CLASSES]
    if unknown:
        raise CampaignError(f"fault classes: unknown {unknown}; use {list(FAULT_CLASSES)} or all")
    if "clean" not in names:
        names.insert(0, "clean")  # the twin every fault is measured against
    return names


def run_fault_campaign(
    out_dir: str | Path,
    classes: Sequence[str] | str = "all",
    conditions: Sequence[int] = (1, 2, 3, 4, 5),
    methods: Sequence[str] = ("full",),
    objects: Sequence[str] | str = "all",
    trials: int = 10,
    seed: int = 0,
    settings: EpisodeSettings | None = None,
    **campaign_options: Any,
) -> list[Any]:
    """Run (or resume) the campaign of every fault class into ``out_dir/<class>/``.

    Args:
        out_dir: the fault campaign's folder.
        classes: names of :data:`FAULT_CLASSES`, or ``"all"`` (``clean`` is always added).
        conditions, methods, objects, trials, seed: as :func:`~seqspa.bench.campaign.run_campaign`'s.
        settings: the episode settings every class starts from (their ``faults`` are replaced).
        campaign_options: ``workers``, ``executor``, ``progress``, ``ray_address``.

    Returns:
        One :class:`~seqspa.bench.campaign.CampaignSummary` per class, in order.
    """
    names = _classes(classes)
    base = settings or EpisodeSettings()
    if base.faults.active:
        raise CampaignError("settings.faults must be off: each class sets its own")
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    marker = out / FAULT_FILE
    stored = json.loads(marker.read_text())["classes"] if marker.exists() else []
    marker.write_text(
        json.dumps({"format": FAULT_FORMAT, "classes": [*stored, *(c for c in names if c not in stored)]})
        + "\n"
    )
    return [
        run_campaign(
            conditions,
            methods,
            objects,
            trials,
            seed,
            out / name,
            settings=dataclasses.replace(base, faults=FAULT_CLASSES[name]),
            **campaign_options,
        )
        for name in names
    ]


def _class_stats(rows: list[dict[str, Any]], clean_collided: dict[Any, bool]) -> dict[str, Any]:
    """Table 1's cell statistics of a class's rows (:func:`~seqspa.bench.report.cell_stats`) plus its
    collisions, those caused by the fault, the faults' counts and the success per condition."""
    stats = {k: v for k, v in cell_stats(rows).items() if k != "grasp_times"}
    collided = [r for r in rows if r["failure"] in COLLISION_FAILURES]
    counts: Counter[str] = Counter()
    by_condition: dict[int, list[bool]] = {}
    for row in rows:
        counts.update(row.get("faults") or {})
        by_condition.setdefault(int(row["condition"]), []).append(bool(row["success"]))
    return {
        **stats,
        "collisions": len(collided),
        "collisions_caused": sum(not clean_collided.get(row_key(r), False) for r in collided),
        "injected": dict(sorted(counts.items())),
        "success_by_condition": {c: sum(v) / len(v) for c, v in sorted(by_condition.items())},
    }


def fault_summary(out_dir: str | Path) -> dict[str, Any]:
    """Per fault class of the campaign in ``out_dir``: the statistics of its episodes (see the module
    docstring). Raises CampaignError when a class has no episodes yet."""
    out = Path(out_dir)
    if not is_fault_campaign(out):
        raise CampaignError(f"{out / FAULT_FILE}: no such file (run `seqspa bench run --mode faults` first)")
    names = json.loads((out / FAULT_FILE).read_text())["classes"]
    rows_of = {}
    for name in names:
        path = out / name / EPISODES_FILE
        rows_of[name] = read_episodes(path) if path.exists() else []
        if not rows_of[name]:
            raise CampaignError(f"{path}: no episodes yet")
    clean_collided = {row_key(r): r["failure"] in COLLISION_FAILURES for r in rows_of["clean"]}
    classes = {name: _class_stats(rows, clean_collided) for name, rows in rows_of.items()}
    clean_rate = classes["clean"]["success_rate"]
    for stats in classes.values():
        stats["change_vs_clean"] = stats["success_rate"] - clean_rate
    return {"format": FAULT_FORMAT, "classes": classes}


def _percent(value: float | None) -> str:
    return "-" if value is None else f"{100.0 * value:.1f}"


def fault_markdown(summary: dict[str, Any], title: str) -> str:
    """The fault table (Markdown) of :func:`fault_summary`'s result."""
    classes = summary["classes"]
    conditions = sorted({c for s in classes.values() for c in s["success_by_condition"]})
    lines = [
        f"# {title}",
        "",
        "| fault | episodes | success % [95 % CI] | vs clean | collisions (caused by the fault) "
        "| stale stops | median grasp time s | failures |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for name, s in classes.items():
        low, high = s["success_ci95"]
        failures = ", ".join(f"{k} {v}" for k, v in s["failures"].items()) or "-"
        median = "-" if s["grasp_time_median_s"] is None else f"{s['grasp_time_median_s']:.2f}"
        lines.append(
            f"| {name} | {s['n']} | {_percent(s['success_rate'])} [{_percent(low)}, {_percent(high)}] "
            f"| {100.0 * s['change_vs_clean']:+.1f} | {s['collisions']} ({s['collisions_caused']}) "
            f"| {s['injected'].get('stale_stops', 0)} | {median} | {failures} |"
        )
    lines += [
        "",
        "Success per condition, %:",
        "",
        "| fault | " + " | ".join(f"{c}" for c in conditions) + " |",
    ]
    lines.append("|---|" + "---|" * len(conditions))
    for name, s in classes.items():
        cells = " | ".join(_percent(s["success_by_condition"].get(c)) for c in conditions)
        lines.append(f"| {name} | {cells} |")
    lines += ["", "What the faults did (totals over the class's episodes):", ""]
    for name, s in classes.items():
        if name != "clean":
            lines.append(f"- {name}: " + ", ".join(f"{k} {v}" for k, v in s["injected"].items()))
    return "\n".join(lines) + "\n"


def fault_report(out_dir: str | Path) -> str:
    """Write ``faults.md`` and ``fault_summary.json`` into ``out_dir``; return the Markdown."""
    out = Path(out_dir)
    summary = fault_summary(out)
    markdown = fault_markdown(summary, f"Faults: {out.name}")
    (out / "faults.md").write_text(markdown)
    (out / "fault_summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    return markdown
