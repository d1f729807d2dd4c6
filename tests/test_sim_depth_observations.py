"""The depth observation source (seqspa.sim.depth_observations) and an episode that uses it."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from seqspa.framework import EpisodeSettings, run_episode
from seqspa.framework.context import robot_model
from seqspa.sim.conditions import make_episode
from seqspa.sim.depth_observations import DepthObservations
from seqspa.sim.world import World

FIXED = EpisodeSettings(charge_planning_time="fixed", fixed_planning_time_s=0.005)


def test_estimates_of_the_target_and_the_boxes_arrive_after_the_latency_near_the_truth():
    with World(make_episode(5, "sugar_box", 0), robot=robot_model(), visual_shapes=False) as world:
        source = DepthObservations(world, seed=0)
        world.attach_camera(source)
        world.step(0.3)
        observations = source.poll(world.time)
        truth = world.true_states()
    latency = source.settings.latency_s
    assert {o.name for o in observations} == {"target", "static_0", "belt_0", "external_0"}
    assert all(abs(o.available_s - o.stamp_s - latency) < 1e-12 for o in observations)
    assert all(o.available_s <= world.time + 1e-9 for o in observations)
    newest = {o.name: o for o in observations}
    for name, observation in newest.items():  # static and kinematic bodies: their pose now
        if name in ("static_0", "external_0"):
            continue
        assert np.linalg.norm(observation.position - truth[name].position) < 0.02  # moved <= 1 cm since
    assert np.linalg.norm(newest["static_0"].position - truth["static_0"].position) < 5e-3
    hx, hy, hz = truth["belt_0"].half_extents  # 2.8 x 2.7 cm: nearly square, reported square
    assert abs(hx - hy) < source.settings.square_ambiguous_boxes_m
    assert np.allclose(newest["belt_0"].half_extents, [max(hx, hy), max(hx, hy), hz])
    assert source.symmetry["belt_0"] == 4
    assert np.allclose(newest["target"].half_extents, truth["target"].half_extents)
    assert len(source.log) == 4 * source._frame


def test_a_depth_perception_episode_runs_end_to_end():
    settings = dataclasses.replace(FIXED, perception="depth")
    result = run_episode(make_episode(1, "mustard_bottle", 0), "full", settings=settings)
    assert result.success, result.failure
    assert result.n_plans >= 1


def test_the_default_perception_is_the_noisy_truth_and_others_are_refused():
    assert EpisodeSettings().perception == "noisy_truth"
    with pytest.raises(ValueError, match="perception"):
        EpisodeSettings(perception="lidar")


def _external_world() -> World:
    return World(make_episode(4, "sugar_box", 1), robot=robot_model(), visual_shapes=False)


def test_a_moving_box_hidden_in_view_is_lost_and_one_gone_out_of_view_is_moved_on():
    with _external_world() as world:
        source = DepthObservations(world, seed=0)
        p, client = world._p, world.client
        body = world.observed_bodies()["external_0"][0]
        source.capture(0.0, world.true_states())
        assert {o.name for o in source.poll(1.0)} == {"target", "external_0"}
        tracker = source._trackers["external_0"]
        assert tracker.last is not None
        p.resetBasePositionAndOrientation(body, [0.0, -3.0, -0.3], [0, 0, 0, 1], physicsClientId=client)
        source.capture(0.1, world.true_states())  # gone, but predicted in view: hidden, so lost
        assert {o.name for o in source.poll(1.0)} == {"target"}
        out_of_view = tracker.last.pose.copy()
        out_of_view[:3, 3] = [-1.6, 0.5, 0.5]  # as if last seen leaving on the left
        tracker.last = dataclasses.replace(tracker.last, pose=out_of_view, stamp_s=0.1)
        tracker.velocity = np.array([-0.1, 0.0, 0.0])
        source.capture(0.2, world.true_states())
        coasted = [o for o in source.poll(1.0) if o.name == "external_0"]
    assert len(coasted) == 1 and source.coasted == 1
    assert np.allclose(coasted[0].position, [-1.61, 0.5, 0.5])
    record = next(r for r in reversed(source.log) if r.name == "external_0")
    assert record.estimate is None  # the tables count it as lost


def test_coasting_can_be_switched_off():
    from seqspa.sim.depth_camera import DepthCameraSettings

    with _external_world() as world:
        source = DepthObservations(world, DepthCameraSettings(coast_out_of_view=False), seed=0)
        source.capture(0.0, world.true_states())
        tracker = source._trackers["external_0"]
        assert tracker.last is not None
        pose = tracker.last.pose.copy()
        pose[:3, 3] = [-1.6, 0.5, 0.5]
        tracker.last = dataclasses.replace(tracker.last, pose=pose)
        body = world.observed_bodies()["external_0"][0]
        world._p.resetBasePositionAndOrientation(
            body, [0, -3, -0.3], [0, 0, 0, 1], physicsClientId=world.client
        )
        source.poll(1.0)
        source.capture(0.1, world.true_states())
        assert "external_0" not in {o.name for o in source.poll(1.0)}
    assert source.coasted == 0


def test_the_view_test_of_the_camera():
    from seqspa.sim.depth_camera import DepthCameraSettings

    s = DepthCameraSettings()
    assert s.in_view(np.asarray(s.look_at), 0.1)
    assert not s.in_view(np.array([3.0, 0.3, 0.2]))
    assert not s.in_view(np.array([0.0, 3.0, 2.0]))  # behind the camera
    u, v, z = s.project(np.asarray(s.look_at))
    assert (u, v) == pytest.approx((s.width_px / 2, s.height_px / 2))
    assert z == pytest.approx(float(np.linalg.norm(np.subtract(s.look_at, s.eye))))
