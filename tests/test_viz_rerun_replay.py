"""The 3D replay: a short deterministic episode's trace written as a Rerun recording and read back with
Rerun's own reader (entities and time range), through the library and the ``seqspa replay`` command."""

from __future__ import annotations

import sys

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from seqspa.cli import main
from seqspa.framework import EpisodeSettings, EpisodeTrace, run_episode
from seqspa.framework.trace_file import load_trace, save_trace
from seqspa.framework.trace_scene import scene_of
from seqspa.sim.conditions import make_episode

rerun = pytest.importorskip("rerun", reason="the 3D replay is an optional extra: pip install 'seqspa[viz]'")

ROBOT_LINKS = (
    "base_link",
    "shoulder_link",
    "upper_arm_link",
    "forearm_link",
    "wrist_1_link",
    "wrist_2_link",
    "wrist_3_link",
    "gripper_palm",
    "gripper_left_finger",
    "gripper_right_finger",
)


@pytest.fixture(scope="module")
def episode():
    """The demo's episode (condition 5, mustard bottle, seed 0, full; fixed planning time: the same on
    every machine), recorded: ~2 s of wall time."""
    spec = make_episode(5, "mustard_bottle", 0)
    trace = EpisodeTrace()
    result = run_episode(spec, "full", settings=EpisodeSettings(charge_planning_time="fixed"), trace=trace)
    return spec, trace, result


def _read(path):
    """{entity path: (static, [sim_time values in s])} of a recording, by rerun.chunk.RrdReader."""
    from rerun.chunk import RrdReader

    from seqspa.viz.rerun_replay import TIMELINE

    reader = RrdReader(path)
    assert len(reader.recordings()) == 1
    entities: dict[str, tuple[bool, list[float]]] = {}
    for chunk in reader.stream():
        static, times = entities.get(chunk.entity_path, (False, []))
        if TIMELINE in chunk.timeline_names:
            column = chunk.to_record_batch().column(TIMELINE)
            times = times + [1e-9 * float(v) for v in column.cast("int64").to_pylist()]
        entities[chunk.entity_path] = (static or chunk.is_static, times)
    return entities


def test_a_recording_holds_the_robot_the_scene_and_the_plans_over_the_trace_time(episode, tmp_path):
    from seqspa.viz.rerun_replay import write_recording

    spec, trace, result = episode
    assert result.success and len(trace.plans) >= 1
    path = write_recording(trace, scene_of(spec, "full"), tmp_path / "demo.rrd")
    entities = _read(path)
    times = trace.times()
    for link in ROBOT_LINKS:
        static, link_times = entities[f"/world/robot/{link}"]
        assert link_times == pytest.approx(list(times), abs=1e-6)  # one pose per sample
        assert entities[f"/world/robot/{link}/visual_0"][0]  # its shape, logged once
    for body in ("/world/target", *(f"/world/obstacles/{o.name}" for o in spec.obstacles)):
        assert min(entities[body][1]) == pytest.approx(times[0], abs=1e-6)
        assert max(entities[body][1]) == pytest.approx(times[-1], abs=1e-6)
    assert entities["/world/target/mesh"][0] and entities["/world/conveyor"][0]
    for o in spec.obstacles:
        assert entities[f"/world/obstacles/{o.name}/box"][0]
    for k, plan in enumerate(trace.plans):
        for part in ("tcp_path", "predicted_target"):
            _, plan_times = entities[f"/world/plans/{k}/{part}"]
            assert min(plan_times) == pytest.approx(plan.delivered_s, abs=1e-6)  # shown from delivery
    _, stage_times = entities["/timeline/stage_index"]
    assert len(stage_times) == len(times)
    all_times = [t for _, ts in entities.values() for t in ts]
    assert min(all_times) == pytest.approx(times[0], abs=1e-6)
    assert max(all_times) == pytest.approx(times[-1], abs=1e-6)


def test_the_recorded_link_poses_are_the_forward_kinematics_of_the_recorded_joints(episode, tmp_path):
    from rerun.chunk import RrdReader

    import seqspa
    from seqspa.viz.rerun_replay import write_recording

    spec, trace, _ = episode
    path = write_recording(trace, scene_of(spec, "full"), tmp_path / "fk.rrd")
    robot = seqspa.Robot()
    for chunk in RrdReader(path).stream():
        if chunk.entity_path == "/world/robot/wrist_3_link" and not chunk.is_static:
            batch = chunk.to_record_batch()
            column = next(name for name in batch.schema.names if name.endswith("translation"))
            translations = np.array(batch.column(column).to_pylist()).reshape(-1, 3)
            column = next(name for name in batch.schema.names if name.endswith("quaternion"))
            xyzw = np.array(batch.column(column).to_pylist()).reshape(-1, 4)
            break
    poses = np.array([robot.link_poses(s.q)["wrist_3_link"] for s in trace.samples])
    assert np.allclose(translations, poses[:, :3, 3], atol=1e-6)
    rotations = Rotation.from_quat(xyzw).as_matrix()  # Rerun's quaternions are (x, y, z, w) too
    assert np.allclose(rotations, poses[:, :3, :3], atol=1e-5)


def test_replay_command_converts_a_saved_trace(episode, tmp_path, capsys):
    spec, trace, _ = episode
    trace_file = save_trace(tmp_path / "trace.json", trace, scene_of(spec, "full"))
    loaded, scene = load_trace(trace_file)
    assert np.allclose(loaded.joints(), trace.joints()) and len(loaded.plans) == len(trace.plans)
    assert scene.object_name == "mustard_bottle" and len(scene.obstacles) == len(spec.obstacles)
    out = tmp_path / "replay.rrd"
    assert main(["replay", str(trace_file), "--out", str(out)]) == 0
    assert "rerun " + str(out) in capsys.readouterr().out
    entities = _read(out)
    assert max(entities["/world/target"][1]) == pytest.approx(trace.times()[-1], abs=1e-6)


def test_replay_command_names_a_bad_trace_file(tmp_path, capsys):
    bad = tmp_path / "old.json"
    bad.write_text('{"format": "seqspa-trace", "version": 99, "scene": {}, "trace": {}}')
    assert main(["replay", str(bad), "--out", str(tmp_path / "x.rrd")]) == 2
    error = capsys.readouterr().err
    assert "version 99 is not supported" in error and not (tmp_path / "x.rrd").exists()


def test_a_missing_rerun_names_the_extra(monkeypatch):
    from seqspa.viz.rerun_replay import import_rerun

    monkeypatch.setitem(sys.modules, "rerun", None)  # import rerun -> ImportError
    with pytest.raises(ImportError, match=r"seqspa\[viz\]"):
        import_rerun()
