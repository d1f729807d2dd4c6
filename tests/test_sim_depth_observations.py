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
    assert np.allclose(newest["belt_0"].half_extents, truth["belt_0"].half_extents)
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
