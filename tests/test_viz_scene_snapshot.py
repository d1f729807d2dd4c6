"""The still picture of a trace's scene (matplotlib, no viewer): drawn from a saved trace, the command
line's ``--png-only`` needs no Rerun."""

from __future__ import annotations

import numpy as np
import pytest

from seqspa.cli import main
from seqspa.framework import EpisodeSettings, EpisodeTrace, run_episode
from seqspa.framework.trace_file import save_trace
from seqspa.framework.trace_scene import scene_of
from seqspa.sim.conditions import make_episode


@pytest.fixture(scope="module")
def trace_file(tmp_path_factory):
    """A 1.5 s condition-5 episode (fixed planning time: one plan delivered) saved to a file."""
    spec = make_episode(5, "mustard_bottle", 0)
    trace = EpisodeTrace()
    settings = EpisodeSettings(charge_planning_time="fixed", time_limit_s=1.5)
    run_episode(spec, "full", settings=settings, trace=trace)
    return save_trace(tmp_path_factory.mktemp("snapshot") / "trace.json", trace, scene_of(spec, "full"))


def test_png_only_draws_the_scene_without_a_recording(trace_file, tmp_path, monkeypatch, capsys):
    import sys

    import matplotlib.image

    monkeypatch.setitem(sys.modules, "rerun", None)  # no extra needed
    picture = tmp_path / "scene.png"
    assert main(["replay", str(trace_file), "--png", str(picture), "--png-only", "--at", "1.0"]) == 0
    assert "not the viewer" in capsys.readouterr().out
    image = matplotlib.image.imread(picture)
    assert image.shape[0] >= 500 and np.std(image[..., :3]) > 0.05  # drawn, not blank
    assert not list(tmp_path.glob("*.rrd"))


def test_png_only_needs_a_png(trace_file, capsys):
    assert main(["replay", str(trace_file), "--png-only"]) == 2
    assert "--png-only needs --png" in capsys.readouterr().err
