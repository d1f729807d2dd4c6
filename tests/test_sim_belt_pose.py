"""A user's belt (seqspa.sim.belt_pose, issue 20 item 5): the default pose reproduces the default
episodes exactly, a turned and raised belt carries the whole layout with it, the simulated conveyor
and the planner's slab agree, bad poses are clear errors, and an episode on a belt turned by 60 deg
and raised by 0.2 m grasps the target."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pybullet as p
import pytest

from seqspa.framework import EpisodeSettings, run_episode
from seqspa.framework.belt_model import SLAB_HALF_THICKNESS_M, posed_belt_box
from seqspa.framework.trace import EpisodeTrace
from seqspa.objects import OBJECT_NAMES
from seqspa.se3 import rot_z
from seqspa.sim.belt_pose import BeltPose
from seqspa.sim.conditions import (
    BELT_LENGTH_M,
    BELT_WIDTH_M,
    STATIC_ARM_CLEARANCE_M,
    STATIC_BELT_KEEPOUT_M,
    _home_boxes,
    make_episode,
)
from seqspa.sim.world import World

TURNED = BeltPose(yaw_rad=math.radians(60.0), height_m=0.2)
SLOPED = BeltPose(
    yaw_rad=math.radians(-30.0), height_m=0.1, slope_rad=math.radians(8.0), center_xy=(0.3, 0.4)
)


@pytest.mark.parametrize("condition", range(1, 11))
def test_the_default_pose_reproduces_the_default_episodes_field_by_field(condition: int) -> None:
    for seed in (0, 7, 123):
        for object_name in OBJECT_NAMES[:2]:
            plain = make_episode(condition, object_name, seed)
            centre = (0.0, plain.belt_radius_m) if plain.path == "linear" else None
            for belt in (BeltPose(), BeltPose(center_xy=centre)):
                posed = make_episode(condition, object_name, seed, belt=belt)
                for field in dataclasses.fields(plain):
                    if field.name != "belt_pose":
                        assert getattr(posed, field.name) == getattr(plain, field.name), field.name
                assert posed.belt_canonical


@pytest.mark.parametrize("condition", (3, 4))
def test_a_turned_raised_belt_carries_the_layout_along(condition: int) -> None:
    plain = make_episode(condition, "sugar_box", 4)
    posed = make_episode(condition, "sugar_box", 4, belt=TURNED)
    r, belt = plain.belt_radius_m, posed.belt
    assert not posed.belt_canonical
    assert np.allclose(belt.center, [-r * math.sin(TURNED.yaw_rad), r * math.cos(TURNED.yaw_rad)])
    assert np.allclose(belt.direction, [0.5, math.sqrt(3) / 2, 0.0])
    # the target starts where it did along and across the belt, on the raised top
    local = belt.to_belt([*posed.target_start, 0.2])
    assert np.allclose(local, [plain.target_start[0], 0.0, 0.0], atol=1e-12)
    assert posed.target_yaw_rad == pytest.approx(plain.target_yaw_rad + TURNED.yaw_rad)
    for before, after in zip(plain.obstacles, posed.obstacles, strict=True):
        assert (after.kind, after.half_extents) == (before.kind, before.half_extents)
        canonical = np.array(before.start) - [0.0, r, 0.0]
        assert np.allclose(belt.to_belt(after.start), canonical, atol=1e-12)  # upright or not: no slope
        assert after.yaw == pytest.approx(before.yaw + TURNED.yaw_rad)
        if after.kind == "external":  # flies along the belt
            assert np.allclose(after.direction, belt.direction)
            shift = after.nominal_center(5.0) - after.nominal_center(0.0)
            assert np.allclose(shift, before.profile.distance(5.0) * belt.direction)
    # the nominal path follows the belt's direction
    step = posed.target_nominal_xy(4.0) - posed.target_nominal_xy(0.0)
    assert np.allclose(step, plain.profile.distance(4.0) * belt.direction[:2])


def test_static_boxes_keep_off_the_turned_belt_and_the_arm() -> None:
    lower, upper = _home_boxes()
    for seed in range(10):
        spec = make_episode(2, "sugar_box", seed, belt=TURNED)
        belt = spec.belt
        for box in spec.obstacles_of("static"):
            assert abs(belt.to_belt(box.start)[1]) > STATIC_BELT_KEEPOUT_M  # off the belt's centre line
            half = np.array(box.half_extents) + [STATIC_ARM_CLEARANCE_M] * 3
            centre, reach = np.array(box.start), np.abs(rot_z(box.yaw)) @ half
            overlap = np.all((lower <= centre + reach) & (upper >= centre - reach), axis=1)
            assert not overlap[1:].any()  # clear of the arm where the arm is (it does not turn)


def test_a_sloped_belt_keeps_static_boxes_upright_and_tilts_the_belt_boxes() -> None:
    plain = make_episode(5, "sugar_box", 2)
    posed = make_episode(5, "sugar_box", 2, belt=SLOPED)
    belt = posed.belt
    for before, after in zip(plain.obstacles, posed.obstacles, strict=True):
        if after.kind == "static":  # standing: only turned and raised
            assert after.pitch_rad == 0.0
            assert after.start[2] == pytest.approx(before.start[2] + SLOPED.height_m)
        if after.kind == "belt":  # resting on the slope
            assert after.pitch_rad == pytest.approx(-SLOPED.slope_rad)
            local = belt.to_belt(after.start)
            assert local[2] == pytest.approx(after.half_extents[2])
    start = np.array([*posed.target_start, belt.surface_z(posed.target_start)])
    assert belt.to_belt(start)[2] == pytest.approx(0.0, abs=1e-12)


@pytest.mark.parametrize(
    ("belt", "words"),
    [
        (BeltPose(center_xy=(0.05, 0.1)), "through the base"),
        (BeltPose(yaw_rad=1.2, center_xy=(0.0, -0.05)), "through the base"),
        (BeltPose(center_xy=(0.0, 1.5)), "out of the arm's reach"),
        (BeltPose(height_m=1.2), "height_m"),
        (BeltPose(slope_rad=math.radians(35.0)), "slope_rad"),
        (BeltPose(yaw_rad=math.inf), "yaw_rad must be finite"),
        (BeltPose(center_xy=(math.nan, 0.5)), "center_xy must be finite"),
    ],
)
def test_a_bad_belt_pose_is_a_clear_error(belt: BeltPose, words: str) -> None:
    with pytest.raises(ValueError, match=words):
        make_episode(1, "sugar_box", 0, belt=belt)


@pytest.mark.parametrize("condition", (7, 10))
def test_the_conditions_without_a_linear_belt_refuse_a_belt_pose(condition: int) -> None:
    with pytest.raises(ValueError, match="no linear belt"):
        make_episode(condition, "sugar_box", 0, belt=TURNED)
    make_episode(condition, "sugar_box", 0, belt=BeltPose())  # the default is no change


@pytest.mark.parametrize("belt", (TURNED, SLOPED))
def test_the_planners_slab_is_the_simulated_belt(belt: BeltPose) -> None:
    spec = make_episode(1, "sugar_box", 3, belt=belt)
    slab = posed_belt_box(spec.belt, 0.02, spec.belt_width_m, spec.belt_end_x_m)
    with World(spec, visual_shapes=False) as world:
        body = world._belts[0]
        position, quat = p.getBasePositionAndOrientation(body, physicsClientId=world.client)
        rotation = np.reshape(p.getMatrixFromQuaternion(quat), (3, 3))
        assert np.allclose(rotation, slab.rotation, atol=1e-7)
        assert np.allclose(slab.half_extents[:2], [BELT_LENGTH_M / 2, BELT_WIDTH_M / 2])
        # the tops coincide: both lie in the belt's top plane through its centre
        top_slab = slab.center(0.0) + SLAB_HALF_THICKNESS_M * slab.rotation[:, 2]
        assert np.allclose(top_slab, spec.belt.origin, atol=1e-12)
        # rays down onto the slab's top face (inside its footprint) hit the simulated belt there
        rng = np.random.default_rng(0)
        local = np.column_stack(
            [
                rng.uniform(-0.98, 0.98, 200) * slab.half_extents[0],
                rng.uniform(-0.95, 0.95, 200) * slab.half_extents[1],
            ]
        )
        tops = [spec.belt.origin + slab.rotation[:, :2] @ uv for uv in local]
        starts = [(top + [0.0, 0.0, 0.02]).tolist() for top in tops]
        ends = [(top - [0.0, 0.0, 0.1]).tolist() for top in tops]
        hits = p.rayTestBatch(starts, ends, physicsClientId=world.client)
        on_belt = [(top, hit) for top, hit in zip(tops, hits, strict=True) if hit[0] == body]
        assert len(on_belt) >= 190  # the rest fall on the target riding it
        for top, hit in on_belt:
            assert np.allclose(hit[3], top, atol=1e-5)
        # just beyond the slab's ends the rays miss the belt
        beyond = [
            spec.belt.origin + slab.rotation[:, 0] * sign * (slab.half_extents[0] + 0.01) for sign in (-1, 1)
        ]
        misses = p.rayTestBatch(
            [(b + [0, 0, 0.02]).tolist() for b in beyond],
            [(b - [0, 0, 0.1]).tolist() for b in beyond],
            physicsClientId=world.client,
        )
        assert all(hit[0] != body for hit in misses)
        # and the world's target rests on it, upright to the belt
        assert abs(world.target_height_above_belt()) < 2e-3
        assert world.target_tilt() < 1e-6
        lower, upper = p.getAABB(body, physicsClientId=world.client)
        assert lower[2] < spec.belt.origin[2] <= upper[2] + 1e-9
        assert np.allclose(position, spec.belt.origin - 0.02 * spec.belt.normal)  # the world's slab: 4 cm


def test_the_world_moves_the_target_along_a_sloped_belt() -> None:
    spec = make_episode(1, "sugar_box", 3, belt=SLOPED)
    with World(spec, visual_shapes=False) as world:
        start = world.target_pose()[:3, 3]
        world.step(2.0)
        moved = world.target_pose()[:3, 3] - start
        expected = spec.profile.distance(2.0) * spec.belt.direction
        assert np.allclose(moved, expected, atol=0.01)  # friction carries it, up or down the slope
        assert moved[2] * math.copysign(1.0, spec.profile.speed(0.0)) > 0.01
        assert abs(world.target_height_above_belt()) < 3e-3


def test_an_episode_on_a_belt_turned_by_60_degrees_and_raised_by_20_cm_grasps_the_target() -> None:
    settings = EpisodeSettings(charge_planning_time="fixed")
    plain = run_episode(make_episode(1, "sugar_box", 0), "full", settings=settings)
    assert plain.success, plain.detail  # the same episode on the default belt
    spec = make_episode(1, "sugar_box", 0, belt=TURNED)
    trace = EpisodeTrace(rate_hz=10.0)
    result = run_episode(spec, "full", settings=settings, trace=trace)
    assert result.success, (result.failure, result.detail)
    held = float(result.detail.split()[1])
    assert held >= 0.10  # measured above the raised belt: 0.2 m more above the base's plane
    first = trace.samples[0].target
    assert first[2] > 0.2  # it started on the raised belt
    before_grasp = [s.target for s in trace.samples if s.stage in ("wait", "pregrasp")]
    shift = before_grasp[-1] - first
    assert np.linalg.norm(shift[:2]) > 0.05
    cosine = abs(shift[:2] @ spec.belt.direction[:2]) / np.linalg.norm(shift[:2])
    assert cosine > 0.99  # along the turned belt (60 deg from x), not along x
    assert abs(shift[2]) < 0.01
    assert max(s.target[2] for s in trace.samples) - first[2] >= 0.10  # lifted off the raised belt
