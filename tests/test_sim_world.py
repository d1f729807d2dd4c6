"""The pybullet world: the belt carries bodies by friction, kinematic obstacles, contacts, grasping,
and the camera model's rate, latency and noise."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from seqspa.robot import HOME_Q, Robot
from seqspa.sim.conditions import SpeedProfile, make_episode
from seqspa.sim.observations import BodyState, Camera, ObservationSettings
from seqspa.sim.world import World


@pytest.fixture(scope="module")
def robot() -> Robot:
    return Robot()


def test_belt_carries_the_target_at_its_speed(robot: Robot) -> None:
    spec = make_episode(1, "mustard_bottle", 3)
    v = spec.profile.speeds[0]
    with World(spec, robot=robot) as world:
        start = world.target_pose()[:3, 3].copy()
        world.step(1.0)
        x1 = world.target_pose()[0, 3]
        world.step(2.0)
        end = world.target_pose()[:3, 3]
        assert (end[0] - x1) / 2.0 == pytest.approx(v, abs=0.003)
        assert end[0] - start[0] == pytest.approx(v * 3.0, abs=0.005)
        assert end[1] == pytest.approx(start[1], abs=0.003)
        assert end[2] == pytest.approx(start[2], abs=0.003)  # stays on the belt, upright
        assert world.target_height_above_belt() == pytest.approx(0.0, abs=0.003)
        assert world.target_tilt() < 0.02
        assert world.contact_log == []  # the arm at home touches nothing


def test_speed_changes_of_condition_6_show_in_the_object_motion(robot: Robot) -> None:
    spec = make_episode(6, "sugar_box", 1)
    times, speeds = spec.profile.times, spec.profile.speeds
    with World(spec, robot=robot) as world:
        for start, end, speed in list(zip(times, times[1:], speeds, strict=False))[:3]:
            world.step(start + 0.3 - world.time)  # let the object settle after the change
            x0, t0 = world.target_pose()[0, 3], world.time
            world.step(end - 0.05 - t0)
            measured = (world.target_pose()[0, 3] - x0) / (world.time - t0)
            assert measured == pytest.approx(speed, abs=0.004)
        assert world.target_tilt() < 0.05


def test_circular_belt_carries_the_target_around_the_base(robot: Robot) -> None:
    spec = make_episode(7, "tomato_soup_can", 2)
    with World(spec, robot=robot) as world:
        yaw0 = math.atan2(world.target_pose()[1, 0], world.target_pose()[0, 0])
        world.step(3.0)
        pose = world.target_pose()
        nominal = spec.target_nominal_xy(world.time)
        assert np.linalg.norm(pose[:2, 3] - nominal) < 0.02
        assert np.linalg.norm(pose[:2, 3]) == pytest.approx(spec.belt_radius_m, abs=0.01)
        turned = math.atan2(pose[1, 0], pose[0, 0]) - yaw0
        turned = (turned + math.pi) % (2 * math.pi) - math.pi
        expected = spec.profile.speeds[0] * world.time / spec.belt_radius_m
        assert turned == pytest.approx(expected, abs=0.05)  # the object turns with its path
        assert world.target_tilt() < 0.05


def test_the_wander_table_slides_the_target_along_its_curve(robot: Robot) -> None:
    spec = make_episode(10, "mustard_bottle", 4)
    with World(spec, robot=robot) as world:
        for _ in range(12):
            world.step(0.5)
            nominal = spec.target_nominal_xy(world.time)
            assert np.linalg.norm(world.target_pose()[:2, 3] - nominal) < 0.01
        assert world.target_tilt() < 0.05 and world.target_height_above_belt() < 0.005
        assert world.contact_log == []


@pytest.mark.parametrize("condition", (8, 9))
def test_the_harder_conditions_boxes_start_clear_of_the_arm(robot: Robot, condition: int) -> None:
    for seed in range(8):
        with World(make_episode(condition, "sugar_box", seed), robot=robot) as world:
            assert world.min_clearance() > 0.01
            world.step(0.1)
            assert world.contact_log == []


def test_belt_box_rides_and_external_box_follows_its_path(robot: Robot) -> None:
    spec = make_episode(5, "potted_meat_can", 4)
    external = spec.obstacles_of("external")[0]
    belt_box = spec.obstacles_of("belt")[0]
    static = spec.obstacles_of("static")[0]
    horizon = external.profile.times[1] + 0.5  # past its first speed step
    with World(spec, robot=robot) as world:
        while world.time < horizon:
            world.step(0.25)
            np.testing.assert_allclose(
                world.obstacle_pose(external.name)[:3, 3], external.nominal_center(world.time), atol=1e-6
            )
        carried = world.obstacle_pose(belt_box.name)[:3, 3]
        expected = np.array(belt_box.start)
        expected[0] += spec.profile.distance(world.time)
        np.testing.assert_allclose(carried, expected, atol=0.01)
        np.testing.assert_allclose(world.obstacle_pose(static.name)[:3, 3], static.start, atol=1e-9)
        states = world.true_states()
        assert set(states) == {"target", static.name, belt_box.name, external.name}
        assert states[external.name].kind == "external"


def test_a_box_touching_the_arm_is_a_robot_obstacle_contact(robot: Robot) -> None:
    spec = make_episode(1, "sugar_box", 0)
    with World(spec, robot=robot) as world:
        world.step(0.05)
        assert world.robot_obstacle_contacts() == []
        wrist = robot.obbs(HOME_Q).centers[robot.obbs(HOME_Q).bodies.index("wrist_2_link")]
        world.add_box("probe", wrist + [0.0, 0.0, 0.06], [0.03, 0.03, 0.03])
        world.add_box("far", [-0.4, -0.4, 0.1], [0.03, 0.03, 0.1])
        world.step(1.0 / 240.0)
        contacts = world.robot_obstacle_contacts()
        assert contacts and {c.obstacle for c in contacts} == {"probe"}
        assert all(c.kind == "static" and c.distance_m <= 5e-4 for c in contacts)
        assert world.contact_log and world.contact_log[0].obstacle == "probe"
        assert world.min_clearance() <= 0.0
        with pytest.raises(ValueError, match="exists"):
            world.add_box("probe", [0, 0, 1], [0.1, 0.1, 0.1])


def test_closing_the_gripper_and_lifting_the_arm_lifts_the_object(robot: Robot) -> None:
    spec = make_episode(1, "mustard_bottle", 0)
    r = spec.belt_radius_m
    spec = dataclasses.replace(
        spec, profile=SpeedProfile((0.0,), (0.0,)), target_start=(0.45, r), target_yaw_rad=0.0
    )
    with World(spec, robot=robot) as world:
        grasp = robot.fk(HOME_Q).copy()  # gripper pointing down, closing along world x
        grasp[:3, 3] = [0.45, r, 0.175 - 0.04]  # 4 cm below the bottle's top
        q = robot.ik_nearest(grasp, seed=HOME_Q)
        world.reset_arm(q)
        world.step(0.2)
        assert world.gripper_opening() == pytest.approx(0.085, abs=1e-3)
        world.gripper_close()
        world.step(0.7)
        assert world.target_robot_contact()
        assert 0.03 < world.gripper_opening() < 0.07  # stopped on the 5 cm bottle
        for k in range(1, 61):  # lift 15 cm in 1.5 s
            pose = grasp.copy()
            pose[2, 3] += 0.15 * k / 60
            q = robot.ik_nearest(pose, seed=q)
            world.command_positions(q)
            world.step(0.025)
        world.step(1.0)
        assert world.target_height_above_belt() >= 0.10
        np.testing.assert_allclose(world.arm_state()[0], q, atol=2e-3)
        assert world.contact_log == []


def test_camera_statistics_rate_latency_and_noise() -> None:
    settings = ObservationSettings()
    camera = Camera(settings, seed=5)
    truth = {
        "target": BodyState("target", np.array([0.1, 0.2, 0.3]), np.eye(3), np.full(3, 0.02)),
        "static_0": BodyState("static", np.array([-0.3, 0.1, 0.2]), np.eye(3), np.full(3, 0.03)),
    }
    h = 1.0 / 240.0
    seen = []
    for step in range(240 * 50):  # 50 s of physics steps
        t = step * h
        while camera.next_capture_s <= t + 1e-9:
            camera.capture(t, truth)
        for observation in camera.poll(t):
            assert observation.available_s <= t + 1e-9 < observation.available_s + h
            seen.append(observation)
    target = [o for o in seen if o.name == "target"]
    stamps = np.array([o.stamp_s for o in target])
    np.testing.assert_allclose(np.diff(stamps), 1.0 / settings.rate_hz, atol=h)
    np.testing.assert_allclose([o.available_s - o.stamp_s for o in target], settings.latency_s)
    errors = np.array([o.position - truth[o.name].position for o in seen])
    assert np.abs(errors.mean(axis=0)).max() < 3e-4
    np.testing.assert_allclose(errors.std(axis=0), settings.position_noise_m, rtol=0.1)
    yaw = np.array([math.atan2(o.rotation[1, 0], o.rotation[0, 0]) for o in seen])
    assert yaw.std() == pytest.approx(settings.yaw_noise_rad, rel=0.1)
    # Seeded: the same seed repeats the noise, another seed does not.
    again, other = Camera(settings, seed=5), Camera(settings, seed=6)
    again.capture(0.0, truth)
    other.capture(0.0, truth)
    first = [o for o in seen if o.frame == 0]
    assert [o.position.tolist() for o in again.poll(1.0)] == [o.position.tolist() for o in first]
    assert [o.position.tolist() for o in other.poll(1.0)] != [o.position.tolist() for o in first]


def test_world_camera_sees_the_moving_target_late_and_noisy(robot: Robot) -> None:
    spec = make_episode(3, "sugar_box", 2)
    with World(spec, robot=robot) as world:
        camera = Camera(seed=spec.seed)
        world.attach_camera(camera)
        truth = []
        observations = []
        while world.time < 2.0:
            world.step(0.05)
            truth.append((world.time, world.target_pose()[:3, 3].copy()))
            observations += camera.poll(world.time)
        target = [o for o in observations if o.name == "target"]
        assert {o.name for o in observations} == {"target", "belt_0"}
        assert len(target) == pytest.approx(2.0 * 20, abs=1)
        assert all(o.available_s <= 2.0 + 1e-9 for o in observations)
        assert max(o.stamp_s for o in target) == pytest.approx(2.0 - 0.05, abs=1e-6)
        # Each observation is the true position at its stamp, plus a few mm of noise.
        truth_at = dict((round(t, 6), p) for t, p in truth)
        errors = [
            o.position - truth_at[round(o.stamp_s, 6)] for o in target if round(o.stamp_s, 6) in truth_at
        ]
        assert len(errors) > 30
        assert np.abs(errors).max() < 0.01
        assert 0.0005 < np.std(errors) < 0.004


def test_the_arm_touches_itself_on_the_checked_pairs_only(robot: Robot) -> None:
    """A folded arm's self-contacts are all checked pairs (on their exact meshes); at HOME, and with
    the fingers closed on nothing (they touch each other), there is none."""
    from seqspa.collision_check import ExactCollisionChecker
    from seqspa.self_collision import self_collision_pairs

    checked = {frozenset(pair) for pair in self_collision_pairs(ExactCollisionChecker(robot)).bodies}
    spec = make_episode(1, "sugar_box", 0)
    with World(spec, robot=robot) as world:
        world.gripper_close()
        world.step(0.5)
        assert world.gripper_opening() < 0.002 and world.contact_log == []
    folded = np.array([0.0, -math.pi / 2, 2.9, 0.0, 0.0, 0.0])
    with World(spec, robot=robot, q_start=folded) as world:
        world.step(1.0 / 240.0)
        contacts = [c for c in world.contact_log if c.kind == "self"]
        assert contacts and all(frozenset((c.robot_link, c.obstacle)) in checked for c in contacts)
        assert {"upper_arm_link", "wrist_2_link"} in [{c.robot_link, c.obstacle} for c in contacts]
