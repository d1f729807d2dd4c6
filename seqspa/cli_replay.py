"""``seqspa replay TRACE --out FILE.rrd``: a saved trace (``seqspa demo`` writes ``demo/trace.json``) as
a 3D replay for the Rerun viewer (:mod:`seqspa.viz.rerun_replay`, extra ``viz``)."""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

__all__ = ["add_replay_command", "replay"]


def replay(args: argparse.Namespace) -> int:
    """Convert a trace file into a ``.rrd`` recording; exit 2 on a bad file or a missing extra."""
    from seqspa.framework.trace_file import TraceFileError, load_trace
    from seqspa.viz.rerun_replay import import_rerun, write_recording

    try:
        import_rerun()
        trace, scene = load_trace(args.trace)
    except (ImportError, FileNotFoundError, TraceFileError) as error:
        print(f"seqspa replay: {error}", file=sys.stderr)
        return 2
    out = Path(args.out) if args.out else Path(args.trace).with_suffix(".rrd")
    start = time.perf_counter()
    path = write_recording(trace, scene, out)
    seconds = time.perf_counter() - start
    span = f"{trace.samples[0].t:.2f}..{trace.samples[-1].t:.2f} s" if trace.samples else "empty"
    print(
        f"seqspa replay: {scene.method}, condition {scene.condition}, {scene.object_name}, seed "
        f"{scene.seed}: {len(trace.samples)} samples ({span}), {len(trace.plans)} plans"
    )
    print(
        f"3D replay: {path} ({path.stat().st_size / 1e3:.0f} kB, {seconds:.1f} s); open it with: rerun {path}"
    )
    return 0


def add_replay_command(commands) -> None:
    parser = commands.add_parser(
        "replay", help="a saved trace (demo/trace.json) as a 3D replay for the Rerun viewer (.rrd)"
    )
    parser.add_argument("trace", metavar="TRACE", help="a trace file of `seqspa demo` (trace.json)")
    parser.add_argument("--out", default=None, help="the .rrd file (default: TRACE with suffix .rrd)")
    parser.set_defaults(handler=replay)
