"""Saved traces (``trace.json``): a round trip keeps samples, plans and scene; a malformed file, another
format or an unknown version gives a TraceFileError that says what is wrong."""

from __future__ import annotations

import json

import numpy as np
import pytest

from seqspa.framework import EpisodeSettings, EpisodeTrace, run_episode
from seqspa.framework.trace_file import TraceFileError, load_trace, save_trace
from seqspa.framework.trace_scene import SCENE_VERSION, conveyor_boxes, scene_of
from seqspa.sim.conditions import make_episode


@pytest.fixture(scope="module")
def saved(tmp_path_factory):
    """A 1.5 s episode of condition 5 (fixed planning time) saved to a file."""
    spec = make_episode(5, "mustard_bottle", 0)
    trace = EpisodeTrace()
    settings = EpisodeSettings(charge_planning_time="fixed", time_limit_s=1.5)
    run_episode(spec, "full", settings=settings, trace=trace)
    path = save_trace(tmp_path_factory.mktemp("trace") / "trace.json", trace, scene_of(spec, "full"))
    return spec, trace, path


def test_a_saved_trace_reads_back_the_same(saved):
    spec, trace, path = saved
    loaded, scene = load_trace(path)
    assert np.array_equal(loaded.times(), trace.times()) and np.array_equal(loaded.joints(), trace.joints())
    first, again = trace.samples[-1], loaded.samples[-1]
    assert again.stage == first.stage and again.gripper_opening_m == first.gripper_opening_m
    assert np.array_equal(again.target_xyzw, first.target_xyzw)
    assert again.obstacles.keys() == first.obstacles.keys() == again.obstacles_xyzw.keys()
    assert len(loaded.plans) == len(trace.plans) >= 1
    assert np.array_equal(loaded.plans[0].q, trace.plans[0].q)
    assert (scene.condition, scene.object_name, scene.seed, scene.method) == (5, "mustard_bottle", 0, "full")
    assert [b.name for b in scene.obstacles] == [o.name for o in spec.obstacles]
    assert scene.obstacles[0].half_extents == pytest.approx(spec.obstacles[0].half_extents)
    assert scene.object_vertices.shape[1] == 3 and scene.object_faces.max() < len(scene.object_vertices)


def _rewrite(path, tmp_path, change):
    document = json.loads(path.read_text())
    change(document)
    out = tmp_path / "changed.json"
    out.write_text(json.dumps(document))
    return out


@pytest.mark.parametrize(
    ("change", "message"),
    [
        (lambda d: d.update(version=2), "trace file version 2 is not supported"),
        (lambda d: d.update(format="something-else"), "not a seqspa trace file"),
        (lambda d: d["scene"].update(version=SCENE_VERSION + 1), "scene.version"),
        (lambda d: d.pop("scene"), "'scene' block is missing"),
        (lambda d: d["trace"]["samples"][2].pop("q"), r"samples\[2\].q is missing"),
        (lambda d: d["trace"]["samples"][1].update(q=[0.0, 1.0]), r"samples\[1\].q has shape"),
        (lambda d: d["trace"]["plans"][0].update(q=[[0.0] * 6]), r"plans\[0\].q has shape"),
        (lambda d: d["scene"]["obstacles"][0].update(half_extents="big"), r"obstacles\[0\].half_extents"),
    ],
)
def test_a_malformed_or_unknown_trace_file_says_what_is_wrong(saved, tmp_path, change, message):
    _, _, path = saved
    with pytest.raises(TraceFileError, match=message):
        load_trace(_rewrite(path, tmp_path, change))


def test_a_file_that_is_not_json_is_a_trace_file_error(tmp_path):
    path = tmp_path / "trace.json"
    path.write_bytes(b"\x80PK\x03\x04 not json")
    with pytest.raises(TraceFileError, match="not a JSON trace file"):
        load_trace(path)
    with pytest.raises(FileNotFoundError):
        load_trace(tmp_path / "missing.json")


@pytest.mark.parametrize("condition", [5, 7, 10])
def test_the_scene_conveyor_matches_the_episode_path(condition):
    spec = make_episode(condition, "mustard_bottle", 0)
    boxes = conveyor_boxes(spec)
    if spec.path == "circular":
        centres = np.array([b.center for b in boxes])
        assert len(boxes) > 1 and np.allclose(np.hypot(centres[:, 0], centres[:, 1]), spec.belt_radius_m)
    else:
        assert len(boxes) == 1 and boxes[0].center[2] < 0.0  # top at the surface
