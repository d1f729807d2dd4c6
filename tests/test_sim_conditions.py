"""The working conditions: ranges of METHOD.md 12.2 (1-7) and issue 16 (8-10), reproducibility, common
random numbers."""

from __future__ import annotations

import math

import numpy as np
import pytest

from seqspa.objects import OBJECT_NAMES
from seqspa.sim import conditions as C
from seqspa.sim.conditions import SpeedProfile, make_episode

SEEDS = range(60)


def _episodes(condition: int):
    return [make_episode(condition, OBJECT_NAMES[seed % 5], seed) for seed in SEEDS]


def _within(value: float, bounds: tuple[float, float]) -> bool:
    return bounds[0] - 1e-12 <= value <= bounds[1] + 1e-12


def _check_linear_target(spec) -> None:
    assert spec.path == "linear"
    assert _within(spec.belt_radius_m, C.LINEAR_RADIUS_M)
    assert _within(spec.start_offset_m, C.LINEAR_START_M)
    v = spec.profile.speeds[0]
    assert _within(abs(v), C.LINEAR_SPEED_M_S)
    assert spec.target_start == pytest.approx((-math.copysign(spec.start_offset_m, v), spec.belt_radius_m))
    assert -math.pi <= spec.target_yaw_rad <= math.pi


def _check_static(spec, obstacle) -> None:
    x, y, z = obstacle.start
    assert obstacle.half_extents[:2] == pytest.approx((0.03, 0.03))
    assert _within(2 * obstacle.half_extents[2], C.STATIC_HEIGHT_M)
    assert z == pytest.approx(obstacle.half_extents[2])
    assert _within(math.hypot(x, y), C.STATIC_ANNULUS_M)
    azimuth = math.degrees(math.atan2(y, x)) % 360.0
    assert any(_within(azimuth, sector) for sector in C.STATIC_SECTORS_DEG)
    assert abs(y - spec.belt_radius_m) > C.STATIC_BELT_KEEPOUT_M


def _check_belt_box(spec, obstacle) -> None:
    for side in obstacle.half_extents[:2]:
        assert _within(2 * side, C.BELT_BOX_SIDE_M)
    assert _within(2 * obstacle.half_extents[2], C.BELT_BOX_HEIGHT_M)
    dx = obstacle.start[0] - spec.target_start[0]
    dy = obstacle.start[1] - spec.target_start[1]
    assert _within(abs(dx), C.BELT_BOX_DX_M)
    assert _within(dy, C.BELT_BOX_DY_M)
    assert obstacle.start[2] == pytest.approx(obstacle.half_extents[2])
    assert obstacle.profile is None


def _check_external(spec, obstacle) -> None:
    for side in obstacle.half_extents:
        assert _within(2 * side, C.EXTERNAL_SIDE_M)
    x, y, z = obstacle.start
    assert _within(x - spec.target_start[0], C.EXTERNAL_DX_M)
    assert _within(y - spec.belt_radius_m, C.EXTERNAL_DY_M)
    assert _within(z, C.EXTERNAL_HEIGHT_M)
    profile = obstacle.profile
    assert profile.times[0] == 0.0
    assert _within(len(profile.times) - 1, C.EXTERNAL_STEPS)
    assert all(_within(t, C.EXTERNAL_STEP_TIME_S) for t in profile.times[1:])
    assert list(profile.times) == sorted(profile.times)
    assert all(_within(abs(v), C.EXTERNAL_SPEED_M_S) for v in profile.speeds)


@pytest.mark.parametrize("condition", [1, 2, 3, 4, 5, 6])
def test_linear_conditions_stay_within_their_ranges(condition: int) -> None:
    kinds = {1: [], 2: ["static"] * 3, 3: ["belt"], 4: ["external"], 5: ["static", "belt", "external"], 6: []}
    for spec in _episodes(condition):
        _check_linear_target(spec)
        assert [o.kind for o in spec.obstacles] == kinds[condition]
        for obstacle in spec.obstacles:
            {"static": _check_static, "belt": _check_belt_box, "external": _check_external}[obstacle.kind](
                spec, obstacle
            )
        if condition == 2:  # one obstacle per region
            regions = sorted(
                next(
                    i
                    for i, sector in enumerate(C.STATIC_SECTORS_DEG)
                    if _within(math.degrees(math.atan2(o.start[1], o.start[0])) % 360.0, sector)
                )
                for o in spec.obstacles
            )
            assert regions == [0, 1, 2]
        if condition == 6:
            changes = len(spec.profile.times) - 1
            assert _within(changes, C.VARYING_CHANGES)
            assert all(
                _within(b - a, C.VARYING_INTERVAL_S)
                for a, b in zip(spec.profile.times, spec.profile.times[1:], strict=False)
            )
            assert all(_within(abs(v), C.LINEAR_SPEED_M_S) for v in spec.profile.speeds)
            assert len({math.copysign(1.0, v) for v in spec.profile.speeds}) == 1  # direction kept
        else:
            assert len(spec.profile.times) == 1


def test_circular_condition_stays_within_its_ranges() -> None:
    directions = set()
    for spec in _episodes(7):
        assert spec.path == "circular" and spec.obstacles == ()
        assert _within(spec.belt_radius_m, C.CIRCULAR_RADIUS_M)
        assert _within(abs(spec.profile.speeds[0]), C.LINEAR_SPEED_M_S)
        assert math.hypot(*spec.target_start) == pytest.approx(spec.belt_radius_m)
        assert math.atan2(spec.target_start[1], spec.target_start[0]) == pytest.approx(spec.start_angle_rad)
        directions.add(math.copysign(1.0, spec.profile.speeds[0]))
        # The nominal path stays on the circle and covers distance v t.
        t = 3.0
        p = spec.target_nominal_xy(t)
        assert np.linalg.norm(p) == pytest.approx(spec.belt_radius_m)
        turned = math.atan2(p[1], p[0]) - spec.start_angle_rad
        turned = (turned + math.pi) % (2 * math.pi) - math.pi
        assert turned * spec.belt_radius_m == pytest.approx(spec.profile.speeds[0] * t)
    assert directions == {-1.0, 1.0}


def test_random_signs_and_external_reversals_occur() -> None:
    signs = {math.copysign(1.0, s.profile.speeds[0]) for s in _episodes(1)}
    assert signs == {-1.0, 1.0}
    reversals = 0
    for spec in _episodes(4):
        speeds = spec.obstacles[0].profile.speeds
        reversals += sum(a * b < 0 for a, b in zip(speeds, speeds[1:], strict=False))
    assert reversals > 0


def test_same_seed_gives_the_same_spec_and_different_seeds_differ() -> None:
    for condition in C.CONDITIONS:
        a = make_episode(condition, "sugar_box", 7)
        b = make_episode(condition, "sugar_box", 7)
        assert a == b
        assert make_episode(condition, "sugar_box", 8) != a
        assert make_episode(condition, "mustard_bottle", 7) != a


def test_bad_arguments_are_refused() -> None:
    with pytest.raises(ValueError, match="condition"):
        make_episode(11, "sugar_box", 0)
    with pytest.raises(ValueError, match="object .teapot. is not one of the registered objects"):
        make_episode(1, "teapot", 0)
    with pytest.raises(ValueError, match="seed"):
        make_episode(1, "sugar_box", -1)


def test_speed_profile_integrates_piecewise_constant_speeds() -> None:
    profile = SpeedProfile((0.0, 1.0, 3.0), (0.1, -0.05, 0.2))
    assert profile.speed(-1.0) == 0.1
    assert profile.speed(0.5) == 0.1
    assert profile.speed(1.0) == -0.05
    assert profile.speed(10.0) == 0.2
    assert profile.distance(0.5) == pytest.approx(0.05)
    assert profile.distance(2.0) == pytest.approx(0.1 - 0.05)
    assert profile.distance(4.0) == pytest.approx(0.1 - 0.1 + 0.2)
    assert profile.distance(-1.0) == 0.0


def test_external_nominal_center_follows_its_profile() -> None:
    spec = make_episode(4, "sugar_box", 3)
    external = spec.obstacles[0]
    for t in (0.0, 2.0, 9.0):
        expected = np.array(external.start) + [external.profile.distance(t), 0.0, 0.0]
        np.testing.assert_allclose(external.nominal_center(t), expected)


def test_fast_condition_has_condition_5s_layout_at_its_speeds() -> None:
    external_speeds = []
    for spec in _episodes(8):
        assert spec.path == "linear" and _within(spec.belt_radius_m, C.LINEAR_RADIUS_M)
        assert _within(spec.start_offset_m, C.FAST_START_M)
        v = spec.profile.speeds[0]
        assert len(spec.profile.speeds) == 1 and _within(abs(v), C.FAST_SPEED_M_S)
        assert spec.target_start == pytest.approx(
            (-math.copysign(spec.start_offset_m, v), spec.belt_radius_m)
        )
        assert [o.kind for o in spec.obstacles] == ["static", "belt", "external"]
        static, belt, external = spec.obstacles
        _check_static(spec, static)
        _check_belt_box(spec, belt)
        assert external.profile is not None
        external_speeds += [abs(u) for u in external.profile.speeds]
    assert all(_within(u, C.FAST_EXTERNAL_SPEED_M_S) for u in external_speeds)
    assert max(external_speeds) > C.EXTERNAL_SPEED_M_S[1]  # faster than condition 4's box


def _bounds(obstacle) -> tuple[np.ndarray, np.ndarray]:
    centre, half = np.array(obstacle.start), np.array(obstacle.half_extents)
    return centre - half, centre + half


def test_clutter_boxes_keep_their_ranges_and_start_clear_of_the_path_and_each_other() -> None:
    counts, kinds = set(), set()
    for spec in _episodes(9):
        _check_linear_target(spec)
        assert len(spec.profile.speeds) == 1
        boxes = spec.obstacles
        counts.add(len(boxes))
        assert C.CLUTTER_BOXES[0] <= len(boxes) <= C.CLUTTER_BOXES[1]
        static = spec.obstacles_of("static")
        sweeping = spec.obstacles_of("external")
        assert static and sweeping and list(boxes) == [*static, *sweeping]
        assert len({o.name for o in boxes}) == len(boxes)
        kinds |= {len(static)}
        for box in boxes:
            assert all(_within(2 * h, C.CLUTTER_SIDE_M) for h in box.half_extents)
            x, y, z = box.start
            assert _within(x, C.CLUTTER_X_M) and _within(y - spec.belt_radius_m, C.CLUTTER_DY_M)
            assert _within(z, C.CLUTTER_SWEEP_Z_M if box.kind == "external" else C.CLUTTER_STATIC_Z_M)
            assert (box.profile is not None) == (box.kind == "external")
            lower, upper = _bounds(box)
            half_path = C.BELT_WIDTH_M / 2 + C.CLUTTER_PATH_MARGIN_M
            over_belt = (
                lower[1] < spec.belt_radius_m + half_path and upper[1] > spec.belt_radius_m - half_path
            )
            assert not over_belt or lower[2] > C.CLUTTER_PATH_HEIGHT_M  # the target rides below
        for i, a in enumerate(boxes):
            for b in boxes[i + 1 :]:
                (la, ua), (lb, ub) = _bounds(a), _bounds(b)
                assert np.any(la > ub + C.CLUTTER_BOX_CLEARANCE_M - 1e-12) or np.any(
                    lb > ua + C.CLUTTER_BOX_CLEARANCE_M - 1e-12
                )
    assert len(counts) >= 5 and len(kinds) >= 3


def test_wander_condition_stays_in_reach_and_in_its_speed_range() -> None:
    directions = set()
    for spec in _episodes(10):
        path = spec.wander
        assert spec.path == "wander" and path is not None and spec.obstacles == ()
        assert spec.target_start == pytest.approx(tuple(path.position(0.0)))
        centre_azimuth = math.degrees(math.atan2(path.centre[1], path.centre[0]))
        assert _within(centre_azimuth, C.WANDER_CENTRE_AZIMUTH_DEG)
        assert _within(math.hypot(*path.centre), C.WANDER_CENTRE_RADIUS_M)
        assert all(_within(a, C.WANDER_AXES_M) for a in path.axes)
        times = np.arange(0.0, spec.time_limit_s, 0.25)
        speeds = [path.speed(t) for t in times]
        assert all(_within(v, C.WANDER_SPEED_M_S) for v in speeds)
        assert max(speeds) - min(speeds) > 0.01  # the speed changes
        radii = [np.linalg.norm(spec.target_nominal_xy(t)) for t in times]
        assert all(_within(r, C.WANDER_REACH_M) for r in radii)
        (cx, cy), (hx, hy) = path.table()
        assert spec.belt_width_m == pytest.approx(2 * hy) and spec.belt_length_m == pytest.approx(2 * hx)
        for t in times:  # the target stays on the table, a margin from its edges
            x, y = spec.target_nominal_xy(t)
            assert abs(x - cx) <= hx - C.WANDER_TABLE_MARGIN_M + 1e-4  # bounds: a sampled curve
            assert abs(y - cy) <= hy - C.WANDER_TABLE_MARGIN_M + 1e-4
        nearest = np.maximum(np.abs([cx, cy]) - np.array([hx, hy]), 0.0)
        assert np.linalg.norm(nearest) >= C.WANDER_TABLE_BASE_CLEARANCE_M
        directions.add(path.direction)
    assert directions == {-1.0, 1.0}


@pytest.mark.parametrize("condition", (2, 3, 4, 5, 8, 9, 10))
def test_every_condition_starts_clear_of_the_arm_at_home(condition: int) -> None:
    """No obstacle box starts within 3 cm of the arm's link OBBs at HOME (the planner's OBB test)."""
    from seqspa.planning import Obstacle, Planner
    from seqspa.robot import HOME_Q, Robot
    from seqspa.se3 import rot_z

    planner = Planner(Robot())
    for spec in _episodes(condition):
        for box in spec.obstacles:
            obstacle = Obstacle.box(box.start, box.half_extents, rot_z(box.yaw))
            assert not planner.in_collision(HOME_Q, 0.0, [obstacle], 0.03), (condition, spec.seed, box.name)


def test_an_external_box_drawn_into_the_arm_is_drawn_again() -> None:
    """Fault campaign seed 29, condition 4, mustard bottle, trial 3: the external box started in the
    upper arm (a collision at t = 0.004 s in every class, the clean one too). Its start is now drawn
    again while it is within 5 cm of the arm at HOME; an episode whose first draw is clear keeps it."""
    from seqspa.planning import Obstacle, Planner
    from seqspa.robot import HOME_Q, Robot
    from seqspa.se3 import rot_z

    planner = Planner(Robot())
    spec = make_episode(4, "mustard_bottle", 1446150810)
    (box,) = spec.obstacles
    obstacle = Obstacle.box(box.start, box.half_extents, rot_z(box.yaw))
    assert not planner.in_collision(HOME_Q, 0.0, [obstacle], 0.03)
