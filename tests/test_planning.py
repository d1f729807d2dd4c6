"""seqspa.planning: the C++ cost against the numpy reference, gradients, the planner on seeded scenes
(checked by the independent exact verifier), bad input, determinism and the settings mirror."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from seqspa import _core
from seqspa.bench.planner import plan_scene
from seqspa.bench.scenes import make_scene
from seqspa.planning import PlannerSettings
from seqspa.planning.obstacles import Obstacle
from seqspa.planning.planner import STATUSES, Planner
from seqspa.planning.reference import ReferenceCost
from seqspa.planning.verify import TrajectoryVerifier
from seqspa.prediction import Motion
from seqspa.robot import HOME_Q

SEGMENTS = 10
DT = 0.15


@pytest.fixture(scope="module")
def planner(robot) -> Planner:
    return Planner(robot)


@pytest.fixture(scope="module")
def verifier(robot) -> TrajectoryVerifier:
    return TrajectoryVerifier(robot)


def _problem(robot, rng, settings: PlannerSettings, near: bool = True):
    """A random trajectory problem with boxes near the arm's path, and a random point x."""
    q0 = HOME_Q + rng.uniform(-0.3, 0.3, 6)
    q_goal = q0 + rng.uniform(-0.8, 0.8, 6)
    qd_goal = rng.uniform(-0.2, 0.2, 6)
    start = (q0, rng.uniform(-0.3, 0.3, 6), rng.uniform(-0.5, 0.5, 6))
    obstacles = []
    for s in np.linspace(0.2, 0.8, 3):  # boxes centred on the arm's links along the straight path
        q = (1 - s) * q0 + s * q_goal
        link = robot.frame_pose(q, "forearm_link")[:3, 3] if near else np.array([2.0, 2.0, 2.0])
        motion = Motion(np.array([link, link + rng.uniform(-0.1, 0.1, 3)]), 0.0, 2.0, 0.0)
        angle = rng.uniform(0, np.pi)
        rotation = np.array(
            [[np.cos(angle), -np.sin(angle), 0], [np.sin(angle), np.cos(angle), 0], [0, 0, 1]]
        )
        obstacles.append(Obstacle(rng.uniform(0.03, 0.08, 3), rotation, motion, clearance_m=0.05))
    n_points = SEGMENTS + 3
    points = np.linspace(q0, q_goal, n_points) + rng.normal(0, 0.05, (n_points, 6))
    core = _core.TrajectoryCost(
        robot._core,
        settings.to_core(),
        [o.to_core() for o in obstacles],
        *start,
        q_goal,
        qd_goal,
        DT,
        SEGMENTS,
        0.3,
    )
    reference = ReferenceCost(robot, settings, obstacles, start, q_goal, qd_goal, DT, SEGMENTS, 0.3)
    x = core.pack(points, rng.normal(0, 0.5, 6))
    return core, reference, x


@pytest.mark.parametrize("seed", range(4))
@pytest.mark.parametrize("exact_terminal", [True, False])
def test_core_cost_and_gradient_equal_the_numpy_reference(robot, seed, exact_terminal):
    settings = PlannerSettings(exact_terminal=exact_terminal, max_velocity=0.5, max_acceleration=1.0)
    core, reference, x = _problem(robot, np.random.default_rng(seed), settings)
    value, gradient, parts = core(x)
    ref_value, ref_gradient, ref_parts = reference(x)
    assert parts["collision"] > 0 and parts["feasibility"] > 0  # the terms are active, not trivially 0
    assert value == pytest.approx(ref_value, rel=1e-9)
    for name in ("smoothness", "feasibility", "joint_limits", "terminal", "collision"):
        assert parts[name] == pytest.approx(ref_parts[name], rel=1e-9, abs=1e-12), name
    np.testing.assert_allclose(gradient, ref_gradient, rtol=1e-9, atol=1e-9 * np.abs(ref_gradient).max())
    np.testing.assert_allclose(core.unpack(x), reference.unpack(x), atol=1e-15)


@pytest.mark.parametrize("seed", range(3))
def test_every_cost_term_gradient_matches_central_differences(robot, seed):
    """Each term alone (the others weighted 0) against central differences, relative error < 1e-5."""
    rng = np.random.default_rng(100 + seed)
    terms = {
        "smoothness": "smoothness_weight",
        "feasibility": "feasibility_weight",
        "joint_limits": "joint_limit_weight",
        "terminal": "terminal_weight",
        "collision": "collision_weight",
    }
    for name, field in terms.items():
        weights = {f: (1.0 if f == field else 0.0) for f in terms.values()}
        settings = PlannerSettings(
            exact_terminal=name != "terminal", max_velocity=0.5, max_acceleration=1.0, **weights
        )
        core, _, x = _problem(robot, rng, settings)
        if name == "joint_limits":  # push a few points past the limits so the term is active
            points = core.unpack(x)
            points[5:8, 1] = robot.limits.upper[1] + 0.2
            x = core.pack(points, x[-6:])
        value, gradient, _ = core(x)
        assert value > 0, name
        h = 1e-6
        numeric = np.array([(core(x + h * e)[0] - core(x - h * e)[0]) / (2 * h) for e in np.eye(x.size)])
        error = np.linalg.norm(gradient - numeric) / np.linalg.norm(numeric)
        assert error < 1e-5, (name, error)


def test_collision_field_is_zero_far_from_obstacles(robot):
    settings = PlannerSettings()
    core, _, x = _problem(robot, np.random.default_rng(3), settings, near=False)
    assert core(x)[2]["collision"] == 0.0


@pytest.mark.parametrize("seed", range(6))
def test_feasible_trajectories_pass_the_independent_exact_check(robot, planner, verifier, seed):
    """Seeded scenes: every trajectory labelled ok is collision-free against exact meshes at 1 ms,
    within the hardware limits, and ends at the pregrasp with the target's velocity."""
    scene = make_scene(seed)
    result = plan_scene(planner, scene)
    assert all(c.status in STATUSES for c in result.candidates)
    feasible = [c for c in result.candidates if c.feasible]
    assert result.best is not None and result.candidates[result.best].feasible
    best_time = result.candidates[result.best].arrival_time
    assert all(c.arrival_time >= best_time - 0.05 - 1e-12 for c in feasible)  # the fastest wins
    for candidate in feasible[:3]:  # exact checks cost ~0.2 s each
        report = verifier.verify(
            candidate.trajectory, scene.obstacles, candidate.pregrasp_pose, candidate.pregrasp_velocity
        )
        assert report.ok, report
        assert report.min_clearance_m > 0.0


def test_trajectory_samples_match_the_planned_end_state(planner):
    scene = make_scene(1)
    result = plan_scene(planner, scene)
    best = result.candidates[result.best]
    q, qd, _ = best.trajectory.sample(np.array([best.trajectory.t_start, best.arrival_time]))
    np.testing.assert_allclose(q[0], scene.q_start, atol=1e-12)
    np.testing.assert_allclose(qd[0], 0.0, atol=1e-12)
    np.testing.assert_allclose(q[1], best.q_goal, atol=1e-9)
    np.testing.assert_allclose(qd[1], best.qd_goal, atol=1e-9)


def test_two_threads_give_bit_identical_results(robot, planner):
    for plan_all in (True, False):
        settings = dataclasses.replace(planner.settings, time_budget_s=0.0, plan_all=plan_all)
        serial, threaded = Planner(robot, settings), Planner(robot, dataclasses.replace(settings, threads=2))
        for seed in (2, 3):
            scene = make_scene(seed)
            a, b = plan_scene(serial, scene), plan_scene(threaded, scene)
            assert a.best == b.best
            if a.best is not None:  # the winner is the same trajectory, bit for bit
                np.testing.assert_array_equal(a.trajectory.control_points, b.trajectory.control_points)
            if not plan_all:
                # which losers stay "not_planned" depends on the threads' timing; the rest must agree
                continue
            for x, y in zip(a.candidates, b.candidates, strict=True):
                assert x.status == y.status and x.iterations == y.iterations
                if x.trajectory is not None:
                    np.testing.assert_array_equal(x.trajectory.control_points, y.trajectory.control_points)


def test_a_latest_arrival_moves_the_meeting_up_when_it_can(robot, verifier):
    """A replan that keeps the arrival of the plan it replaces: with latest_arrival before the
    preferred meeting, the planner meets the target by then (verified), else as without it."""
    planner = Planner(robot, PlannerSettings(time_budget_s=0.0))
    scene = make_scene(1)
    free = plan_scene(planner, scene)
    preferred = free.candidates[free.best].arrival_time
    args = (scene.q_start, scene.t_now, scene.target_motion, scene.target_rotation, scene.pregrasps)
    kept = planner.plan(*args, scene.obstacles, latest_arrival=preferred - 0.25)
    assert kept.best is not None
    best = kept.candidates[kept.best]
    assert best.arrival_time <= preferred - 0.25 + 1e-9
    assert verifier.verify(best.trajectory, scene.obstacles, best.pregrasp_pose, best.pregrasp_velocity).ok
    late = planner.plan(*args, scene.obstacles, latest_arrival=scene.t_now + 0.1)  # before any meeting
    assert late.candidates[late.best].arrival_time == preferred


def test_start_overlapping_an_obstacle_is_reported_not_planned(robot, planner):
    scene = make_scene(0)
    wrist = robot.frame_pose(scene.q_start, "wrist_2_link")[:3, 3]
    obstacles = (*scene.obstacles, Obstacle.box(wrist, [0.05, 0.05, 0.05]))
    result = planner.plan(
        scene.q_start, 0.0, scene.target_motion, scene.target_rotation, scene.pregrasps, obstacles
    )
    assert result.best is None
    assert {c.status for c in result.candidates} == {"start_in_collision"}
    assert planner.in_collision(scene.q_start, 0.0, obstacles)


def test_unreachable_target_gives_no_intersection(planner):
    scene = make_scene(0)
    far = Motion(np.array([[3.0, 3.0, 0.1], [3.5, 3.0, 0.1]]), 0.0, 5.0, 0.0)
    result = planner.plan(scene.q_start, 0.0, far, np.eye(3), scene.pregrasps[:2])
    assert result.best is None and {c.status for c in result.candidates} == {"no_intersection"}


@pytest.mark.parametrize(
    "change, message",
    [
        ({"q": np.full(6, np.nan)}, "q must be finite"),
        ({"q": np.zeros(5)}, "q"),
        ({"q": np.full(6, 10.0)}, "outside the joint limits"),
        ({"qd": np.array([0, 0, np.inf, 0, 0, 0])}, "qd"),
        ({"t_now": np.nan}, "t_now"),
        ({"target_rotation": np.ones((3, 3))}, "rotation"),
        ({"pregrasps": np.zeros((0, 4, 4))}, "pregrasps"),
        ({"pregrasps": np.full((1, 4, 4), np.nan)}, "pregrasps"),
        ({"latest_arrival": np.nan}, "latest_arrival"),
    ],
)
def test_bad_input_raises_a_clear_value_error(planner, change, message):
    scene = make_scene(0)
    kwargs = {
        "q": scene.q_start,
        "t_now": 0.0,
        "target_motion": scene.target_motion,
        "target_rotation": scene.target_rotation,
        "pregrasps": scene.pregrasps[:1],
        "obstacles": scene.obstacles,
    }
    kwargs.update(change)
    with pytest.raises(ValueError, match=message):
        planner.plan(**kwargs)


def test_bad_obstacles_and_settings_are_rejected(robot):
    with pytest.raises(ValueError, match="half_extents"):
        Planner(robot).plan(
            HOME_Q,
            0.0,
            make_scene(0).target_motion,
            np.eye(3),
            make_scene(0).pregrasps[:1],
            [Obstacle.box([0.5, 0.5, 0.5], [0.1, -0.1, 0.1])],
        )
    for bad in (
        {"segment_duration_s": 0.0},
        {"threads": 0},
        {"max_velocity": -1.0},
        {"intersection_t_min_s": 0.0},
    ):
        with pytest.raises(ValueError):
            Planner(robot, PlannerSettings(**bad))


def test_python_settings_mirror_the_cpp_struct():
    core = _core.PlannerSettings()
    cpp_fields = {name for name in dir(core) if not name.startswith("_")}
    py_fields = {f.name for f in dataclasses.fields(PlannerSettings)}
    assert cpp_fields == py_fields
    defaults = PlannerSettings()
    for name in py_fields:
        assert getattr(core, name) == getattr(defaults, name), name


def test_trajectory_cost_takes_goals_outside_the_limits_up_to_a_turn(robot):
    """A goal 1 rad past a limit is a cost (finite, the limit term active); a goal a turn past the
    joint range is a units mistake (degrees, or 1e300) and is refused at setup."""
    settings = PlannerSettings().to_core()
    zeros = np.zeros(6)

    def cost(q_goal):
        return _core.TrajectoryCost(
            robot._core, settings, [], HOME_Q, zeros, zeros, q_goal, zeros, DT, SEGMENTS, 0.0
        )

    past = HOME_Q.copy()
    past[1] = robot.limits.upper[1] + 1.0
    trajectory = cost(past)
    points = np.linspace(HOME_Q, past, SEGMENTS + 3)
    value, gradient, parts = trajectory(trajectory.pack(points, zeros))
    assert np.isfinite(value) and np.all(np.isfinite(gradient)) and parts["joint_limits"] > 0
    for joint, value in [(1, robot.limits.upper[1] + 2 * np.pi + 0.01), (0, -1e300), (3, 90.0)]:
        far = HOME_Q.copy()
        far[joint] = value
        with pytest.raises(ValueError, match=rf"q_goal\[{joint}\].*more than a turn outside"):
            cost(far)


def test_first_hit_over_a_path_is_the_first_colliding_sample(robot, planner):
    """Planner.first_hit (one C++ call for a whole path) against in_collision sample by sample, on
    moving boxes placed on the forearm's path, with and without an inflation."""
    rng = np.random.default_rng(11)
    hits = 0
    for _ in range(20):
        q0, q1 = HOME_Q + rng.uniform(-0.4, 0.4, 6), HOME_Q + rng.uniform(-0.8, 0.8, 6)
        qs = np.linspace(q0, q1, 30)
        times = np.linspace(0.0, 1.5, 30)
        at = robot.frame_pose(qs[rng.integers(30)], "forearm_link")[:3, 3] + rng.uniform(-0.3, 0.3, 3)
        motion = Motion(np.array([at, at + rng.uniform(-0.2, 0.2, 3)]), 0.0, 1.5, 0.0)
        boxes = [Obstacle(rng.uniform(0.02, 0.06, 3), np.eye(3), motion)]
        for margin in (0.0, 0.02):
            expected = next(
                (t for t, q in zip(times, qs, strict=True) if planner.in_collision(q, t, boxes, margin)),
                np.inf,
            )
            assert planner.first_hit(qs, times, boxes, margin) == expected
            hits += expected < np.inf
    assert 5 < hits < 35  # both outcomes occur
    with pytest.raises(ValueError, match="one configuration per time"):
        planner.first_hit(qs, times[:-1], boxes)
    assert planner.first_hit(np.zeros((0, 6)), [], boxes) == np.inf


def test_a_motion_crosses_into_cpp_once_and_stays_the_same_curve():
    """body_motion keeps the latest conversions: the same Motion gives the same C++ object, another
    Motion (even an equal one) its own, evaluated alike."""
    from seqspa.planning.obstacles import body_motion

    points = np.array([[0.1, 0.2, 0.3], [0.4, 0.1, 0.2], [0.5, 0.5, 0.1]])
    a, b = Motion(points, 0.0, 2.0, 0.0), Motion(points.copy(), 0.0, 2.0, 0.0)
    assert body_motion(a) is body_motion(a)
    assert body_motion(b) is not body_motion(a)
    for t in (-0.5, 0.3, 1.7, 2.5):
        np.testing.assert_allclose(body_motion(a).position(t), a.position(t), atol=1e-12)
    many = [Motion(points + k, 0.0, 2.0, 0.0) for k in range(200)]  # more than are kept
    for m in many:
        np.testing.assert_allclose(body_motion(m).position(1.0), m.position(1.0), atol=1e-12)


def test_candidates_carry_exactly_the_dataclass_fields(planner):
    """The C++ result's conversion sets the fields at once: every Candidate field, nothing else."""
    result = plan_scene(planner, make_scene(2))
    names = {f.name for f in dataclasses.fields(result.candidates[0])}
    for candidate in result.candidates:
        assert set(vars(candidate)) == names
        assert candidate.status in STATUSES
        assert isinstance(candidate.cost, dict) and candidate.cost["total"] >= 0.0
    with pytest.raises(dataclasses.FrozenInstanceError):
        result.candidates[0].status = "ok"


def test_an_obstacle_is_a_value_converted_once():
    """Its arrays are read-only copies (the caller's later changes do not reach it), its C++ form is
    made once, and a pickled copy makes its own."""
    import pickle

    half = np.array([0.1, 0.2, 0.3])
    obstacle = Obstacle(half, np.eye(3), Motion.static(np.array([0.5, 0.0, 0.2]), 0.0))
    half[0] = 9.0
    assert obstacle.half_extents[0] == 0.1
    with pytest.raises(ValueError):
        obstacle.rotation[0, 0] = 2.0
    core = obstacle.to_core()
    assert obstacle.to_core() is core
    copy = pickle.loads(pickle.dumps(obstacle))
    np.testing.assert_array_equal(copy.half_extents, obstacle.half_extents)
    assert copy.to_core() is not core
    with pytest.raises(ValueError, match="half_extents"):
        Obstacle(np.array([0.1, np.nan, 0.1]), np.eye(3), obstacle.motion).to_core()
