"""The reachability argument for solvable episodes (issue 16)."""

from __future__ import annotations

import dataclasses

from seqspa.bench.solvability import reachability, unreachable_share
from seqspa.sim.conditions import SpeedProfile, make_episode


def test_a_belt_episode_is_reachable_after_the_arm_can_get_there() -> None:
    verdict = reachability(make_episode(1, "tomato_soup_can", 0))
    assert verdict.reachable and verdict.first_time_s is not None and verdict.first_time_s > 0.1
    assert 0.0 < verdict.window_s <= verdict.end_s


def test_a_target_out_of_the_arms_reach_is_not() -> None:
    spec = make_episode(1, "tomato_soup_can", 0)
    far = dataclasses.replace(spec, belt_radius_m=1.6, target_start=(spec.target_start[0], 1.6))
    verdict = reachability(far)
    assert not verdict.reachable and verdict.first_time_s is None and verdict.window_s == 0.0


def test_a_target_that_leaves_before_the_arm_arrives_is_not() -> None:
    spec = make_episode(1, "tomato_soup_can", 0)
    sign = 1.0 if spec.profile.speeds[0] > 0 else -1.0
    gone = dataclasses.replace(spec, profile=SpeedProfile((0.0,), (sign * 3.0,)))  # off the belt in 0.5 s
    assert not reachability(gone).reachable


def test_the_share_counts_every_episode_of_each_condition() -> None:
    shares = unreachable_share([8, 10], ["tomato_soup_can"], trials=2, seed=23)
    assert set(shares) == {8, 10}
    assert all(total == 2 and 0 <= bad <= total for bad, total in shares.values())
