"""The demo episode (``seqspa demo``, ``make demo``): one seeded condition-5 episode, headless.

Condition 5 is the hardest linear case of the paper (static posts, a box riding the belt beside the
target, an external box sweeping over the belt). The ``full`` method catches the target; the demo
prints the outcome, writes an animation (GIF, pybullet's CPU renderer) and a figure of the joint
trajectory with the predicted and true target paths. It also saves its trace (``trace.json``,
:mod:`seqspa.framework.trace_file`) and, with ``recording=True``, a 3D replay for the Rerun viewer
(``demo.rrd``, :mod:`seqspa.viz.rerun_replay`, extra ``viz``); ``seqspa replay trace.json`` makes one
later.

By default planning time is charged as a fixed 5 ms per plan (``charge_planning_time="fixed"``), so the
demo gives the same episode on every machine; ``measured=True`` charges the planner's real wall time.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from seqspa.framework import EpisodeResult, EpisodeSettings, EpisodeTrace, run_episode
from seqspa.sim.conditions import CONDITION_NAMES, make_episode

__all__ = ["DemoOutput", "plot_trace", "run_demo", "write_gif"]

_STAGE_COLORS = {
    "wait": "#eeeeee",
    "pregrasp": "#d8e8f8",
    "approach": "#fde9c8",
    "close": "#f8d0d0",
    "lift": "#d8f0d8",
    "hold": "#c8e8c8",
    "retreat": "#e8d8f0",
}


@dataclass(frozen=True)
class DemoOutput:
    """What :func:`run_demo` made: the episode's result and the files written."""

    result: EpisodeResult
    trace: EpisodeTrace
    animation: Path | None
    figure: Path
    trace_file: Path | None = None
    recording: Path | None = None


def run_demo(
    out_dir: str | Path = ".",
    condition: int = 5,
    object_name: str = "mustard_bottle",
    seed: int = 0,
    method: str = "full",
    measured: bool = False,
    frame_size: tuple[int, int] | None = (480, 360),
    frame_rate_hz: float = 10.0,
    save_trace: bool = True,
    recording: bool = False,
) -> DemoOutput:
    """Run one episode and write ``demo.gif`` (unless ``frame_size`` is None), ``demo_trajectory.png``,
    ``trace.json`` (unless ``save_trace`` is False) and ``demo.rrd`` (with ``recording``).

    Args:
        out_dir: directory for the files (created if missing).
        condition, object_name, seed: the episode (:func:`seqspa.sim.conditions.make_episode`).
        method: a method name of :data:`seqspa.framework.METHODS`.
        measured: charge the planner's measured wall time (else a fixed 5 ms per plan, reproducible).
        frame_size: (width, height) of the animation's pictures, pixels; None: no animation.
        frame_rate_hz: animation frames per simulated second.
        save_trace: write the trace with its scene (:func:`seqspa.framework.trace_file.save_trace`).
        recording: write the 3D replay (needs the ``viz`` extra: ``pip install 'seqspa[viz]'``).

    Raises:
        ImportError: ``recording`` without rerun-sdk installed (checked before the episode runs).
    """
    if recording:
        from seqspa.viz.rerun_replay import import_rerun

        import_rerun()  # a missing extra fails now, not after the episode
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    spec = make_episode(condition, object_name, seed)
    settings = EpisodeSettings(charge_planning_time="measured" if measured else "fixed")
    trace = EpisodeTrace(frame_size=frame_size, frame_rate_hz=frame_rate_hz)
    result = run_episode(spec, method, settings=settings, trace=trace)
    animation = None
    if frame_size is not None:
        animation = write_gif(trace, out / "demo.gif", frame_rate_hz)
    title = (
        f"condition {condition} ({CONDITION_NAMES[condition]}), {object_name}, seed {seed}, {method}: "
        + ("success" if result.success else f"failure: {result.failure}")
    )
    figure = plot_trace(trace, out / "demo_trajectory.png", title)
    trace_file = rrd = None
    if save_trace or recording:
        from seqspa.framework.trace_file import save_trace as write_trace
        from seqspa.framework.trace_scene import scene_of

        scene = scene_of(spec, method)
        if save_trace:
            trace_file = write_trace(out / "trace.json", trace, scene)
        if recording:
            from seqspa.viz.rerun_replay import write_recording

            rrd = write_recording(trace, scene, out / "demo.rrd")
    return DemoOutput(result, trace, animation, figure, trace_file, rrd)


def write_gif(trace: EpisodeTrace, path: str | Path, frame_rate_hz: float) -> Path:
    """Write the trace's pictures as a looping GIF (real-time playback), return the path."""
    import imageio.v3 as iio

    if not trace.frames:
        raise ValueError("the trace has no pictures (EpisodeTrace.frame_size was None)")
    path = Path(path)
    iio.imwrite(path, np.stack(trace.frames), extension=".gif", duration=1000.0 / frame_rate_hz, loop=0)
    return path


def plot_trace(trace: EpisodeTrace, path: str | Path, title: str = "") -> Path:
    """A two-panel figure: joints over time (stages shaded, plan deliveries marked) and a top view of
    the true target path, each plan's predicted target path, the TCP and the obstacles."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    times, joints = trace.times(), trace.joints()
    figure, (ax_q, ax_xy) = plt.subplots(1, 2, figsize=(13, 5), gridspec_kw={"width_ratios": [1.3, 1]})
    _shade_stages(ax_q, trace)
    for j in range(joints.shape[1]):
        ax_q.plot(times, joints[:, j], label=f"q{j + 1}")
    for k, plan in enumerate(trace.plans):
        ax_q.axvline(plan.delivered_s, color="k", lw=0.6, ls=":", label="plan delivered" if k == 0 else None)
        ax_q.plot(plan.times_s, plan.q, color="k", lw=0.5, alpha=0.35)
    ax_q.set_xlabel("time [s]")
    ax_q.set_ylabel("joint angle [rad]")
    ax_q.legend(loc="upper left", fontsize=7, ncol=4)
    ax_q.set_title("joints (measured; thin: planned trajectories)", fontsize=9)

    target = np.array([s.target for s in trace.samples]).reshape(-1, 3)
    tcp = np.array([s.tcp for s in trace.samples]).reshape(-1, 3)
    ax_xy.plot(target[:, 0], target[:, 1], color="tab:green", lw=2, label="target (true)")
    for k, plan in enumerate(trace.plans):
        path_k = plan.predicted_target
        ax_xy.plot(
            path_k[:, 0],
            path_k[:, 1],
            "--",
            color="tab:orange",
            lw=1,
            label="target (predicted by each plan)" if k == 0 else None,
        )
        ax_xy.plot(path_k[-1, 0], path_k[-1, 1], "x", color="tab:orange")
    ax_xy.plot(tcp[:, 0], tcp[:, 1], color="tab:blue", lw=1, label="TCP")
    names = sorted({name for s in trace.samples for name in s.obstacles})
    for name in names:
        track = np.array([s.obstacles[name] for s in trace.samples if name in s.obstacles]).reshape(-1, 3)
        ax_xy.plot(track[:, 0], track[:, 1], color="tab:red", lw=1, alpha=0.7)
        ax_xy.plot(track[-1, 0], track[-1, 1], "s", color="tab:red", ms=4)
    ax_xy.plot([0], [0], "k^", label="robot base")
    ax_xy.set_aspect("equal", adjustable="datalim")
    ax_xy.set_xlabel("x [m]")
    ax_xy.set_ylabel("y [m]")
    ax_xy.legend(loc="best", fontsize=7)
    ax_xy.set_title("top view (red: obstacles, square = last position)", fontsize=9)
    figure.suptitle(title, fontsize=10)
    figure.tight_layout()
    path = Path(path)
    figure.savefig(path, dpi=110)
    plt.close(figure)
    return path


def _shade_stages(axes, trace: EpisodeTrace) -> None:
    """Shade the time axis by stage, one legend entry per stage seen."""
    seen: set[str] = set()
    samples = trace.samples
    start = 0
    for i in range(1, len(samples) + 1):
        if i < len(samples) and samples[i].stage == samples[start].stage:
            continue
        stage = samples[start].stage
        end_t = samples[i].t if i < len(samples) else samples[-1].t
        axes.axvspan(
            samples[start].t,
            end_t,
            color=_STAGE_COLORS[stage],
            lw=0,
            label=stage if stage not in seen else None,
        )
        seen.add(stage)
        start = i
