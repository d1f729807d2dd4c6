"""Campaign report: the paper's Table 1 (success rate, grasp time) from ``episodes.jsonl``.

``make_report(out_dir)`` (CLI: ``seqspa bench report DIR``) reads the rows written by
:func:`seqspa.bench.campaign.run_campaign` and writes into ``out_dir``:

- ``table1.md``: rows = working conditions, columns = methods; each cell "success rate % [its Wilson
  95 % interval] / mean dynamic grasping time s" (the mean over the successful episodes only, METHOD
  12.4). The best
  method of each condition is in bold: the highest success rate, ties broken by the lower mean grasp
  time, both compared as displayed (0.1 % and 0.01 s); methods still tied are all bold, and nothing is
  bold when no method succeeded. A cell with no episodes shows "–". Then the same per object (all
  conditions pooled) and the failure causes per cell.
- ``table1.csv``: the same table, one line per condition, five columns per method (success %, mean
  grasp time s, episodes, the interval's low and high %).
- ``summary.json``: ``success_rate[condition][method]`` (fraction, None without episodes),
  ``success_ci95[condition][method]`` ([low, high] fractions, Wilson 95 %; None without episodes),
  ``grasp_time_s[condition][method]`` (mean s, None without successes), the median and standard
  deviation of the grasp time, ``n_episodes``, ``n_success``, ``failures[condition][method][cause]``,
  ``best[condition]``, and the same per object under ``by_object``. JSON keys are strings. And the
  campaign's throughput: ``sim_speed_per_worker`` = the episodes' simulated time over their workers'
  wall time (simulated s per wall s of one worker; None without timed rows), with its two sums
  ``simulated_time_s`` and ``worker_wall_time_s`` (s).
- ``success_by_condition.png`` (grouped bars) and ``grasp_time_by_condition.png`` (box plots of the
  successful episodes' grasp times per condition and method); matplotlib's Agg canvas, headless.

Episodes that raised (failure ``"error"``, a harness error) count as failures of their cell and are
flagged under the table: rerun them before quoting the numbers.
"""

from __future__ import annotations

import csv
import io
import json
import math
from collections import Counter, defaultdict
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from seqspa.bench.campaign import EPISODES_FILE, ERROR_FAILURE, CampaignError, read_campaign, read_episodes
from seqspa.bench.intervals import wilson_interval
from seqspa.sim.conditions import CONDITION_NAMES

__all__ = ["cell_stats", "make_report", "sim_speed", "summarize", "table1_csv", "table1_markdown"]

EMPTY_CELL = "–"
SUCCESS_PLOT = "success_by_condition.png"
GRASP_TIME_PLOT = "grasp_time_by_condition.png"


def _ordered(seen: Sequence[Any], preferred: Sequence[Any]) -> list[Any]:
    """``preferred`` (those seen or listed) first, then the rest of ``seen`` sorted."""
    order = list(dict.fromkeys(preferred))
    rest = set(seen) - set(order)
    try:
        return order + sorted(rest)
    except TypeError:
        return order + sorted(rest, key=str)


def _method_order(rows: list[dict[str, Any]], stored: dict[str, Any] | None) -> list[str]:
    from seqspa.framework import METHODS

    seen = [str(row["method"]) for row in rows]
    preferred = stored["methods"] if stored else [m for m in METHODS if m in set(seen)]
    return _ordered(seen, preferred)


def cell_stats(group: list[dict[str, Any]]) -> dict[str, Any]:
    times = [float(r["grasp_time_s"]) for r in group if r["success"] and r.get("grasp_time_s") is not None]
    n, n_success = len(group), sum(bool(r["success"]) for r in group)
    mean = sum(times) / len(times) if times else None
    median = std = None
    if mean is not None:
        ordered = sorted(times)
        middle = len(ordered) // 2
        median = ordered[middle] if len(ordered) % 2 else 0.5 * (ordered[middle - 1] + ordered[middle])
        std = math.sqrt(sum((t - mean) ** 2 for t in times) / len(times))
    failures = Counter(str(r["failure"]) for r in group if not r["success"])
    return {
        "n": n,
        "n_success": n_success,
        "success_rate": n_success / n if n else None,
        "success_ci95": list(wilson_interval(n_success, n)) if n else None,
        "grasp_time_s": mean,
        "grasp_time_median_s": median,
        "grasp_time_std_s": std,
        "failures": dict(sorted(failures.items())),
        "grasp_times": times,
    }


def _best(cells: dict[str, dict[str, Any]]) -> list[str]:
    """Methods in bold: highest success (0.1 %), then lowest mean grasp time (0.01 s), as displayed."""
    rated = {m: c for m, c in cells.items() if c["n"] > 0}
    if not rated:
        return []
    top = max(round(100.0 * c["success_rate"], 1) for c in rated.values())
    if top <= 0.0:
        return []
    leaders = {m: c for m, c in rated.items() if round(100.0 * c["success_rate"], 1) == top}

    def shown(cell: dict[str, Any]) -> float:
        return math.inf if cell["grasp_time_s"] is None else round(cell["grasp_time_s"], 2)

    fastest = min(shown(c) for c in leaders.values())
    return [m for m, c in leaders.items() if shown(c) == fastest]


def _table(groups: dict[tuple[Any, str], list[dict[str, Any]]], rows_of: list[Any], methods: list[str]):
    """Per row label and method: the cell statistics; per row label: the bold methods."""
    cells = {r: {m: cell_stats(groups.get((r, m), [])) for m in methods} for r in rows_of}
    return cells, {r: _best(cells[r]) for r in rows_of}


def sim_speed(rows: list[dict[str, Any]]) -> dict[str, float | None]:
    """Simulated seconds per wall second of one worker over the rows that carry both times: the sum of
    ``end_time_s`` over the sum of ``wall_time_s`` (each episode's wall time in its worker, s); the
    two sums too (error rows carry neither and are left out)."""
    timed = [r for r in rows if r.get("wall_time_s") and r.get("end_time_s") is not None]
    simulated = sum(float(r["end_time_s"]) for r in timed)
    wall = sum(float(r["wall_time_s"]) for r in timed)
    return {
        "sim_speed_per_worker": simulated / wall if timed else None,
        "simulated_time_s": simulated,
        "worker_wall_time_s": wall,
    }


def summarize(
    rows: list[dict[str, Any]],
    conditions: Sequence[int] | None = None,
    methods: Sequence[str] | None = None,
    objects: Sequence[str] | None = None,
) -> dict[str, Any]:
    """The ``summary.json`` content of a list of rows (conditions, methods and objects in the given
    order, then any others seen in the rows; see the module docstring)."""
    conditions = _ordered([int(r["condition"]) for r in rows], conditions or [])
    methods = _ordered([str(r["method"]) for r in rows], methods or [])
    objects = _ordered([str(r["object_name"]) for r in rows], objects or [])
    by_condition: dict[tuple[Any, str], list[dict[str, Any]]] = defaultdict(list)
    by_object: dict[tuple[Any, str], list[dict[str, Any]]] = defaultdict(list)
    for row in rows:
        by_condition[(int(row["condition"]), str(row["method"]))].append(row)
        by_object[(str(row["object_name"]), str(row["method"]))].append(row)
    condition_cells, condition_best = _table(by_condition, conditions, methods)
    object_cells, object_best = _table(by_object, objects, methods)

    def block(cells, best) -> dict[str, Any]:
        def field(name):
            return {str(r): {m: cells[r][m][name] for m in methods} for r in cells}

        return {
            "success_rate": field("success_rate"),
            "success_ci95": field("success_ci95"),
            "grasp_time_s": field("grasp_time_s"),
            "grasp_time_median_s": field("grasp_time_median_s"),
            "grasp_time_std_s": field("grasp_time_std_s"),
            "n_episodes": field("n"),
            "n_success": field("n_success"),
            "failures": field("failures"),
            "best": {str(r): best[r] for r in best},
        }

    summary = {
        "conditions": conditions,
        "condition_names": {str(c): CONDITION_NAMES.get(c, f"condition {c}") for c in conditions},
        "methods": methods,
        "objects": objects,
        "n_episodes_total": len(rows),
        "n_errors": sum(r["failure"] == ERROR_FAILURE for r in rows),
        **sim_speed(rows),
        **block(condition_cells, condition_best),
        "by_object": block(object_cells, object_best),
        "_grasp_times": {
            str(c): {m: condition_cells[c][m]["grasp_times"] for m in methods} for c in conditions
        },
    }
    return summary


def _cell_text(summary_block: dict[str, Any], row: str, method: str) -> str:
    n = summary_block["n_episodes"][row][method]
    if not n:
        return EMPTY_CELL
    rate = 100.0 * summary_block["success_rate"][row][method]
    low, high = (100.0 * x for x in summary_block["success_ci95"][row][method])
    time_s = summary_block["grasp_time_s"][row][method]
    text = f"{rate:.1f} % [{low:.1f}, {high:.1f}] / " + (EMPTY_CELL if time_s is None else f"{time_s:.2f} s")
    return f"**{text}**" if method in summary_block["best"][row] else text


def _markdown_table(block: dict[str, Any], labels: list[tuple[str, str]], methods: list[str]) -> list[str]:
    header = "| |" + "".join(f" {m} |" for m in methods)
    rule = "|---|" + "".join("---|" for _ in methods)
    lines = [header, rule]
    for key, label in labels:
        lines.append(f"| {label} |" + "".join(f" {_cell_text(block, key, m)} |" for m in methods))
    return lines


def table1_markdown(summary: dict[str, Any], title: str = "Table 1") -> str:
    """The Markdown report: Table 1, the per-object table and the failure causes."""
    methods, conditions = summary["methods"], summary["conditions"]
    names = summary["condition_names"]
    counts = [n for c in conditions for n in summary["n_episodes"][str(c)].values() if n]
    low, high = min(counts, default=0), max(counts, default=0)
    span = f"{low}" if low == high else f"{low}-{high}"
    lines = [
        f"# {title}",
        "",
        "Success rate % [Wilson 95 % interval] / mean dynamic grasping time s (successful episodes "
        "only); best per condition in bold (highest success, then lowest time). "
        f"{summary['n_episodes_total']} episodes, {span} per cell.",
        "",
    ]
    labels = [(str(c), f"{c} {names[str(c)]}") for c in conditions]
    lines += _markdown_table(summary, labels, methods)
    if summary["n_errors"]:
        lines += [
            "",
            f"**{summary['n_errors']} episodes ended in an error** (failure `error`, counted as failures "
            "above): see `detail` in episodes.jsonl and rerun them before quoting these numbers.",
        ]
    if summary.get("sim_speed_per_worker") is not None:
        lines += [
            "",
            f"Throughput: {summary['sim_speed_per_worker']:.2f} simulated s per wall s per worker "
            f"({summary['simulated_time_s']:.0f} s simulated in {summary['worker_wall_time_s']:.0f} s of "
            "worker wall time).",
        ]
    by_object = summary["by_object"]
    lines += ["", "## Per object (all conditions)", ""]
    lines += _markdown_table(by_object, [(o, o) for o in summary["objects"]], methods)
    lines += ["", "## Failure causes", "", "| |" + "".join(f" {m} |" for m in methods)]
    lines.append("|---|" + "".join("---|" for _ in methods))
    for key, label in labels:
        cells = []
        for m in methods:
            failures = summary["failures"][key][m]
            if not summary["n_episodes"][key][m]:
                cells.append(EMPTY_CELL)
            else:
                cells.append(", ".join(f"{cause} {n}" for cause, n in failures.items()) or "none")
        lines.append(f"| {label} |" + "".join(f" {c} |" for c in cells))
    return "\n".join(lines) + "\n"


def table1_csv(summary: dict[str, Any]) -> str:
    """Table 1 as CSV: condition, name, then per method success %, mean grasp time s, episodes."""
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    methods = summary["methods"]
    header = ["condition", "name"]
    for m in methods:
        header += [
            f"{m}_success_pct",
            f"{m}_grasp_time_s",
            f"{m}_n",
            f"{m}_ci95_low_pct",
            f"{m}_ci95_high_pct",
        ]
    writer.writerow(header)
    for c in summary["conditions"]:
        key = str(c)
        line: list[Any] = [c, summary["condition_names"][key]]
        for m in methods:
            rate, time_s = summary["success_rate"][key][m], summary["grasp_time_s"][key][m]
            interval = summary["success_ci95"][key][m]
            line += [
                "" if rate is None else f"{100.0 * rate:.2f}",
                "" if time_s is None else f"{time_s:.4f}",
                summary["n_episodes"][key][m],
                *(["", ""] if interval is None else [f"{100.0 * x:.2f}" for x in interval]),
            ]
        writer.writerow(line)
    return buffer.getvalue()


def _colors(methods: list[str]) -> dict[str, Any]:
    from matplotlib import colormaps

    palette = colormaps["tab10"]
    return {m: palette(i % 10) for i, m in enumerate(methods)}


def _save(figure, path: Path) -> None:
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    FigureCanvasAgg(figure)
    figure.savefig(path, dpi=120)


def _condition_labels(summary: dict[str, Any]) -> list[str]:
    return [f"{c}\n{summary['condition_names'][str(c)]}" for c in summary["conditions"]]


def plot_success(summary: dict[str, Any], path: Path) -> None:
    """Grouped bars: success rate % per condition (groups) and method (bars)."""
    from matplotlib.figure import Figure

    methods, conditions = summary["methods"], summary["conditions"]
    colors = _colors(methods)
    figure = Figure(figsize=(max(7.0, 1.6 * len(conditions) + 2.5), 4.0), layout="constrained")
    axes = figure.add_subplot()
    width = 0.8 / max(len(methods), 1)
    for j, m in enumerate(methods):
        xs, heights = [], []
        for i, c in enumerate(conditions):
            rate = summary["success_rate"][str(c)][m]
            if rate is not None:
                xs.append(i - 0.4 + width * (j + 0.5))
                heights.append(100.0 * rate)
        axes.bar(xs, heights, width=width, color=colors[m], label=m)
    axes.set_xticks(range(len(conditions)), _condition_labels(summary))
    axes.tick_params(axis="x", labelsize=7)
    axes.set_ylim(0.0, 105.0)
    axes.set_ylabel("success rate [%]")
    axes.set_title("Success by working condition")
    figure.legend(fontsize=7, loc="outside right upper")
    _save(figure, path)


def plot_grasp_times(summary: dict[str, Any], path: Path) -> None:
    """Box plots of the successful episodes' grasp times (s) per condition and method."""
    from matplotlib.figure import Figure
    from matplotlib.patches import Patch

    methods, conditions = summary["methods"], summary["conditions"]
    colors = _colors(methods)
    figure = Figure(figsize=(max(7.0, 1.6 * len(conditions) + 2.5), 4.0), layout="constrained")
    axes = figure.add_subplot()
    width = 0.8 / max(len(methods), 1)
    drawn = False
    for j, m in enumerate(methods):
        data, positions = [], []
        for i, c in enumerate(conditions):
            times = summary["_grasp_times"][str(c)][m]
            if times:
                data.append(times)
                positions.append(i - 0.4 + width * (j + 0.5))
        if data:
            drawn = True
            boxes = axes.boxplot(
                data,
                positions=positions,
                widths=0.9 * width,
                patch_artist=True,
                medianprops={"color": "black"},
            )
            for box in boxes["boxes"]:
                box.set_facecolor(colors[m])
    if not drawn:
        axes.text(0.5, 0.5, "no successful episodes", ha="center", va="center", transform=axes.transAxes)
    axes.set_xlim(-0.6, len(conditions) - 0.4)
    axes.set_xticks(range(len(conditions)), _condition_labels(summary))
    axes.tick_params(axis="x", labelsize=7)
    axes.set_ylabel("dynamic grasping time [s]")
    axes.set_title("Grasp time of successful episodes")
    figure.legend(
        handles=[Patch(color=colors[m], label=m) for m in methods], fontsize=7, loc="outside right upper"
    )
    _save(figure, path)


def make_report(out_dir: str | Path) -> str:
    """Write table1.md, table1.csv, summary.json and the two PNG plots into ``out_dir``.

    Returns:
        The Markdown text of table1.md.

    Raises:
        CampaignError: no ``episodes.jsonl`` (or no rows), or a corrupt one.
    """
    out = Path(out_dir)
    path = out / EPISODES_FILE
    if not path.exists():
        raise CampaignError(f"{path}: no such file (run `seqspa bench run --out {out}` first)")
    rows = read_episodes(path)
    if not rows:
        raise CampaignError(f"{path}: no episodes yet")
    stored = read_campaign(out)
    summary = summarize(
        rows,
        conditions=stored["conditions"] if stored else None,
        methods=_method_order(rows, stored),
        objects=stored["objects"] if stored else None,
    )
    title = f"Table 1: {out.name}"
    if stored:
        charge = stored["settings"].get("charge_planning_time")
        title += f" (seed {stored['seed']}, {stored['trials']} trials, planning time {charge})"
    markdown = table1_markdown(summary, title=title)
    (out / "table1.md").write_text(markdown)
    (out / "table1.csv").write_text(table1_csv(summary))
    plot_success(summary, out / SUCCESS_PLOT)
    plot_grasp_times(summary, out / GRASP_TIME_PLOT)
    public = {k: v for k, v in summary.items() if not k.startswith("_")}
    (out / "summary.json").write_text(json.dumps(public, indent=2) + "\n")
    return markdown
