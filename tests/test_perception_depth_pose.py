"""The pose tracker (seqspa.perception.depth_pose) on rendered depth of a placed object."""

from __future__ import annotations

import math

import numpy as np
import pytest

from seqspa.framework.context import robot_model
from seqspa.perception import PoseEstimatorSettings, PoseTracker, SurfaceModel, yaw_error
from seqspa.se3 import rot_z
from seqspa.sim.conditions import make_episode
from seqspa.sim.depth_camera import DepthCamera, DepthCameraSettings
from seqspa.sim.world import World

CAMERA = DepthCameraSettings()
EYE = np.asarray(CAMERA.eye)


def _placed_world(name: str, yaw: float) -> tuple[World, np.ndarray]:
    """A condition-1 world of ``name`` with its target upright at yaw (rad) on the belt: (world, pose)."""
    world = World(make_episode(1, name, 0), robot=robot_model(), visual_shapes=False)
    pose = world.target_pose()
    pose[:3, :3] = rot_z(yaw)
    pose[:3, 3] = [0.05, world.spec.belt_radius_m, pose[2, 3]]
    world.set_target_pose(pose)
    return world, world.target_pose()


def _tracker(world: World) -> PoseTracker:
    model = world.object_model
    return PoseTracker(SurfaceModel.from_mesh(model.vertices, model.faces))


@pytest.mark.parametrize("name", ["sugar_box", "mustard_bottle", "potted_meat_can", "tomato_soup_can"])
def test_one_frame_recovers_a_placed_objects_pose(name):
    world, truth = _placed_world(name, 0.7)
    with world:
        frame = DepthCamera(CAMERA, seed=1).render(world.client)
        points, _ = frame.points(world.observed_bodies()["target"][0])
        tracker = _tracker(world)
        estimate = tracker.update(points, 0.0, EYE)
    assert estimate is not None and not estimate.seeded
    assert np.linalg.norm(estimate.pose[:3, 3] - truth[:3, 3]) < 3e-3
    yaw = math.atan2(estimate.pose[1, 0], estimate.pose[0, 0])
    error = yaw_error(yaw, 0.7, tracker.model.symmetry)
    assert error is None or error < math.radians(5.0)
    assert estimate.fit.inlier_fraction > 0.8


def test_the_next_frame_is_seeded_by_the_previous_estimate():
    world, truth = _placed_world("sugar_box", -1.2)
    with world:
        camera = DepthCamera(CAMERA, seed=2)
        body = world.observed_bodies()["target"][0]
        tracker = _tracker(world)
        first = tracker.update(camera.render(world.client, 0).points(body)[0], 0.0, EYE)
        moved = truth.copy()
        moved[:3, 3] += [0.006, 0.0, 0.0]
        world.set_target_pose(moved)
        second = tracker.update(camera.render(world.client, 1).points(body)[0], 1 / 15, EYE)
        moved = world.target_pose()
    assert first is not None and second is not None and second.seeded
    assert np.linalg.norm(second.pose[:3, 3] - moved[:3, 3]) < 3e-3


def test_the_target_is_lost_when_a_screen_hides_it_from_the_camera():
    world, truth = _placed_world("mustard_bottle", 0.3)
    with world:
        camera = DepthCamera(CAMERA, seed=3)
        body = world.observed_bodies()["target"][0]
        tracker = _tracker(world)
        assert tracker.update(camera.render(world.client, 0).points(body)[0], 0.0, EYE) is not None
        centre = truth[:3, 3] + 0.4 * (EYE - truth[:3, 3]) / np.linalg.norm(EYE - truth[:3, 3])
        world.add_box("screen", centre, (0.25, 0.02, 0.25))
        points, _ = camera.render(world.client, 1).points(body)
        assert len(points) < tracker.settings.min_points
        assert tracker.update(points, 1 / 15, EYE) is None
    assert tracker.lost_frames == 1


def test_a_bad_fit_is_lost_too():
    tracker = PoseTracker(SurfaceModel.box((0.02, 0.02, 0.02)))
    rng = np.random.default_rng(0)
    cloud = rng.uniform(-0.2, 0.2, (300, 3)) + [0.0, 0.4, 0.2]  # no box of that size in it
    assert tracker.update(cloud, 0.0, EYE) is None
    assert tracker.update(cloud[:10], 0.1, EYE) is None and tracker.lost_frames == 2


def test_a_seeded_fit_that_turns_implausibly_fast_is_lost_and_the_old_yaw_kept():
    """Points of a box turned 20 deg within one frame (1/15 s, 5.2 rad/s): the seeded fit follows
    them, which no real body does that fast; the frame is lost, and the next frame of the box as
    before is seeded from the estimate before the jump."""
    model = SurfaceModel.box((0.045, 0.085, 0.02))
    tracker = PoseTracker(model)
    centre = np.array([0.05, 0.5, 0.02])
    visible = model.points[model.points[:, 2] > 0.0]  # the top face, as seen from above

    def cloud(yaw: float) -> np.ndarray:
        return visible @ rot_z(yaw).T + centre

    first = tracker.update(cloud(0.3), 0.0, EYE)
    assert first is not None
    assert tracker.update(cloud(0.3 + math.radians(20.0)), 1 / 15, EYE) is None
    assert tracker.lost_frames == 1
    again = tracker.update(cloud(0.3), 2 / 15, EYE)
    assert again is not None and again.seeded
    yaw = math.atan2(again.pose[1, 0], again.pose[0, 0])
    assert yaw_error(yaw, 0.3, model.symmetry) < math.radians(2.0)
    slow = PoseTracker(model, PoseEstimatorSettings(max_yaw_rate_radps=20.0))  # a gate above 5.2 rad/s
    assert slow.update(cloud(0.3), 0.0, EYE) is not None
    assert slow.update(cloud(0.3 + math.radians(20.0)), 1 / 15, EYE) is not None


@pytest.mark.parametrize(
    "kwargs",
    [
        {"min_points": 2},
        {"max_yaw_rate_radps": 0.0},
        {"max_points": 10},
        {"min_inlier_fraction": 1.5},
        {"max_rms_m": 0.0},
        {"velocity_smoothing": 0.0},
    ],
)
def test_bad_estimator_settings_raise(kwargs):
    with pytest.raises(ValueError, match="PoseEstimatorSettings"):
        PoseEstimatorSettings(**kwargs)
