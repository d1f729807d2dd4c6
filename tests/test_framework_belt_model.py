"""The planner's conveyor model (seqspa.framework.belt_model) against the simulated conveyor: every
point of the pybullet ring's surface near the given azimuths lies in a modelled box, with the box
tops in the surface; a condition-7 episode whose upper arm used to hit the ring now grasps; and two
episodes on a raised, turned belt whose arm touched it after the trajectory now grasp."""

from __future__ import annotations

import math

import numpy as np
import pybullet as p
import pytest

from seqspa.framework import EpisodeSettings, run_episode
from seqspa.framework.belt_model import RING_PLANNING_SEGMENTS, RING_WINDOW_RAD, ring_belt_boxes
from seqspa.robot import Robot
from seqspa.sim.conditions import BELT_WIDTH_M, make_episode
from seqspa.sim.world import World


def _inside(point: np.ndarray, boxes, tolerance: float = 1e-9) -> bool:
    for box in boxes:
        local = box.rotation.T @ (point - box.center(0.0))
        if np.all(np.abs(local) <= box.half_extents + tolerance):
            return True
    return False


def _ring_surface_points(world: World, azimuth: float, radius: float, rng) -> np.ndarray:
    """Points of the simulated ring's top face within RING_WINDOW_RAD of azimuth, found by rays."""
    angles = azimuth + rng.uniform(-RING_WINDOW_RAD, RING_WINDOW_RAD, 2000)
    radii = rng.uniform(radius - BELT_WIDTH_M / 2 - 0.02, radius + BELT_WIDTH_M / 2 + 0.02, 2000)
    tops = np.column_stack([radii * np.cos(angles), radii * np.sin(angles), np.full(2000, 0.05)])
    bottoms = tops - [0.0, 0.0, 0.2]
    hits = p.rayTestBatch(tops.tolist(), bottoms.tolist(), physicsClientId=world.client)
    belts = set(world._belts)
    return np.array([hit[3] for hit in hits if hit[0] in belts and hit[4][2] > 0.99])  # top faces


@pytest.mark.parametrize("trial", range(3))
def test_ring_boxes_cover_the_simulated_ring_near_the_azimuths(trial: int) -> None:
    spec = make_episode(7, "tomato_soup_can", trial)
    rng = np.random.default_rng(trial)
    azimuth = rng.uniform(-math.pi, math.pi)
    boxes = ring_belt_boxes(spec.belt_radius_m, [azimuth], clearance_m=0.02, belt_width_m=spec.belt_width_m)
    with World(spec, robot=Robot()) as world:
        surface = _ring_surface_points(world, azimuth, spec.belt_radius_m, rng)
    assert len(surface) > 1000  # most rays hit the ring
    np.testing.assert_allclose(surface[:, 2], 0.0, atol=1e-3)  # the surface is z = 0 ...
    for box in boxes:  # ... and so are the box tops
        assert box.center(0.0)[2] + box.half_extents[2] == pytest.approx(0.0)
    outside = [point for point in surface if not _inside(point - [0.0, 0.0, 1e-3], boxes)]
    assert not outside, outside[:3]


def test_ring_boxes_are_only_the_segments_near_the_azimuths() -> None:
    near = ring_belt_boxes(0.5, [0.0], clearance_m=0.02, belt_width_m=BELT_WIDTH_M)
    step = 2 * math.pi / RING_PLANNING_SEGMENTS  # a segment's centre is within the window + half a step
    assert len(near) == 2 * math.floor((RING_WINDOW_RAD + step / 2) / step) + 1
    assert len(near) < RING_PLANNING_SEGMENTS / 2
    for box in near:
        centre = box.center(0.0)
        assert abs(math.atan2(centre[1], centre[0])) <= RING_WINDOW_RAD + math.pi / RING_PLANNING_SEGMENTS
        assert np.linalg.norm(centre[:2]) == pytest.approx(0.5, abs=0.01)
        np.testing.assert_allclose(box.rotation.T @ box.rotation, np.eye(3), atol=1e-12)
    everywhere = ring_belt_boxes(
        0.5, np.linspace(-math.pi, math.pi, 9), clearance_m=0.02, belt_width_m=BELT_WIDTH_M
    )
    assert len(everywhere) == RING_PLANNING_SEGMENTS
    assert ring_belt_boxes(0.5, [], clearance_m=0.02, belt_width_m=BELT_WIDTH_M) == []


def test_a_condition_7_episode_whose_upper_arm_hit_the_ring_grasps() -> None:
    """Condition 7, tomato soup can, trial 4 of Table 1's campaign: without a model of the ring the
    plan's upper arm touched the belt surface at t = 2.8 s."""
    from seqspa.bench.campaign import episode_seed

    spec = make_episode(7, "tomato_soup_can", episode_seed(0, 7, "tomato_soup_can", 4))
    result = run_episode(spec, "full", settings=EpisodeSettings(charge_planning_time="fixed"))
    assert result.success, (result.failure, result.detail)


@pytest.mark.parametrize(("condition", "trial"), [(3, 0), (1, 5)])
def test_a_raised_turned_belt_is_in_the_grasp_stage_check(condition: int, trial: int) -> None:
    """Sugar box on a belt turned by 60 deg and raised by 0.2 m (issue 20's belt campaign): with only the
    observed boxes in the planner's APPROACH / CLOSE / LIFT check, the forearm (condition 3, t = 3.4 s)
    and the upper arm (condition 1, t = 4.8 s) touched the belt after the trajectory. Its slab is now in
    that check for the arm's links."""
    from seqspa.bench.campaign import episode_seed
    from seqspa.sim.belt_pose import BeltPose

    belt = BeltPose(yaw_rad=math.radians(60.0), height_m=0.2)
    spec = make_episode(condition, "sugar_box", episode_seed(0, condition, "sugar_box", trial), belt=belt)
    result = run_episode(spec, "full", settings=EpisodeSettings(charge_planning_time="fixed"))
    assert result.success, (result.failure, result.detail)


def test_the_default_belt_is_in_the_grasp_stage_check() -> None:
    """Condition 6, bleach cleanser, seed 47, trial 5: since the validation certifies gaps by the links'
    hulls, a replan met the target with the upper arm lying 6 mm above the default belt, and APPROACH
    pressed it into the belt (t = 2.97 s). The default belt's slab is in that check now, as a posed one's."""
    from seqspa.bench.campaign import episode_seed

    spec = make_episode(6, "bleach_cleanser", episode_seed(47, 6, "bleach_cleanser", 5))
    result = run_episode(spec, "full", settings=EpisodeSettings(charge_planning_time="fixed"))
    assert result.success, (result.failure, result.detail)
