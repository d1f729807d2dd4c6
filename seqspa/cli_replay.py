"""``seqspa replay TRACE --out FILE.rrd``: a saved trace (``seqspa demo`` writes ``demo/trace.json``) as
a 3D replay for the Rerun viewer (:mod:`seqspa.viz.rerun_replay`, extra ``viz``); ``--png FILE`` also
draws the scene at one instant (:mod:`seqspa.viz.scene_snapshot`, matplotlib, no extra)."""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

__all__ = ["add_replay_command", "replay"]


def replay(args: argparse.Namespace) -> int:
    """Convert a trace file into a ``.rrd`` recording (and a PNG); exit 2 on a bad file or a missing extra."""
    from seqspa.framework.trace_file import TraceFileError, load_trace
    from seqspa.viz.rerun_replay import import_rerun, write_recording

    if args.png_only and not args.png:
        print("seqspa replay: --png-only needs --png FILE", file=sys.stderr)
        return 2
    try:
        if not args.png_only:
            import_rerun()
        trace, scene = load_trace(args.trace)
    except (ImportError, FileNotFoundError, TraceFileError) as error:
        print(f"seqspa replay: {error}", file=sys.stderr)
        return 2
    if not trace.samples:
        print(f"seqspa replay: {args.trace}: the trace has no samples", file=sys.stderr)
        return 2
    span = f"{trace.samples[0].t:.2f}..{trace.samples[-1].t:.2f} s"
    print(
        f"seqspa replay: {scene.method}, condition {scene.condition}, {scene.object_name}, seed "
        f"{scene.seed}: {len(trace.samples)} samples ({span}), {len(trace.plans)} plans"
    )
    if not args.png_only:
        out = Path(args.out) if args.out else Path(args.trace).with_suffix(".rrd")
        start = time.perf_counter()
        path = write_recording(trace, scene, out)
        seconds = time.perf_counter() - start
        size = path.stat().st_size / 1e3
        print(f"3D replay: {path} ({size:.0f} kB, {seconds:.1f} s); open it with: rerun {path}")
    if args.png:
        from seqspa.viz.scene_snapshot import plot_scene

        title = f"{scene.object_name}, condition {scene.condition}, seed {scene.seed}, {scene.method}"
        picture = plot_scene(trace, scene, args.png, t=args.at, title=title)
        print(f"scene picture: {picture} (matplotlib, the recorded scene; not the viewer)")
    return 0


def add_replay_command(commands) -> None:
    parser = commands.add_parser(
        "replay", help="a saved trace (demo/trace.json) as a 3D replay for the Rerun viewer (.rrd)"
    )
    parser.add_argument("trace", metavar="TRACE", help="a trace file of `seqspa demo` (trace.json)")
    parser.add_argument("--out", default=None, help="the .rrd file (default: TRACE with suffix .rrd)")
    parser.add_argument("--png", default=None, help="also draw the scene at one instant into this PNG")
    parser.add_argument(
        "--at", type=float, default=None, help="the picture's time, s (default: mid last plan)"
    )
    parser.add_argument("--png-only", action="store_true", help="only the picture (no .rrd, no extra needed)")
    parser.set_defaults(handler=replay)
