"""Fuzzing the Python/C++ boundary: hypothesis property tests over every ``seqspa._core`` entry point.

Robot (fk, frame_pose, link_poses, jacobian, ik, ik_nearest, obbs, spheres), BodyMotion, Obstacle,
Planner.plan, Planner.in_collision, TrajectoryCost, collision_cost and PlannerSettings get hostile
inputs: NaN/inf, 1e300, wrong shapes, int/bool/object/complex/string dtypes, Fortran-ordered and
non-contiguous arrays, zero/negative durations and time steps, degenerate boxes (zero or negative
extents, non-rotations), empty obstacle lists and 2000 obstacles, goals outside the limits.

Properties: every call returns, or raises a ValueError (``SeqspaError``) or TypeError; a valid input
is accepted, and gives the same result in any memory layout or real dtype; an invalid one is
rejected; a call never crashes, never hangs (a watchdog aborts a call after
``WATCHDOG_S`` seconds with a traceback) and no candidate labelled "ok" fails the independent exact
check (:class:`seqspa.planning.verify.TrajectoryVerifier`, run on a few ok candidates).

Example counts are small by default (the file runs in well under a minute). The environment variable
``SEQSPA_FUZZ_EXAMPLES`` overrides ``max_examples`` of every test (the planner tests, ~5 ms a call,
use a tenth of it, at least 10), e.g. ``SEQSPA_FUZZ_EXAMPLES=100000`` for a long campaign. Every run
draws the same examples (``derandomize=True``); the scenes are seeded.
"""

from __future__ import annotations

import contextlib
import dataclasses
import faulthandler
import math
import os

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, event, given, settings
from hypothesis import strategies as st

from seqspa import _core
from seqspa.bench.scenes import make_scene
from seqspa.planning import PlannerSettings
from seqspa.planning.obstacles import Obstacle
from seqspa.planning.planner import STATUSES, Planner
from seqspa.planning.verify import TrajectoryVerifier
from seqspa.prediction import Motion

_OVERRIDE = os.environ.get("SEQSPA_FUZZ_EXAMPLES")
WATCHDOG_S = 60.0  # one call longer than this is a hang
# Exact checks of ok candidates per planner test (~0.2 s each); a long campaign checks more.
MAX_VERIFIED = 4 if _OVERRIDE is None else max(4, int(_OVERRIDE) // 100)


def _examples(default: int, planner: bool = False) -> int:
    if _OVERRIDE is None:
        return default
    n = int(_OVERRIDE)
    return max(10, n // 10) if planner else n


def _fuzz(default: int, planner: bool = False):
    return settings(
        max_examples=_examples(default, planner),
        derandomize=True,
        deadline=None,
        database=None,
        suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture],
    )


BAD = (ValueError, TypeError)  # SeqspaError is a ValueError
SPECIAL = [math.nan, math.inf, -math.inf, 1e300, -1e300, 5e-324, -0.0]


@contextlib.contextmanager
def _watchdog():
    faulthandler.dump_traceback_later(WATCHDOG_S, exit=True)
    try:
        yield
    finally:
        faulthandler.cancel_dump_traceback_later()


def _call(fn, *args, **kwargs):
    """(True, value) or (False, exception); any exception other than ValueError/TypeError fails."""
    with _watchdog():
        try:
            return True, fn(*args, **kwargs)
        except BAD as error:
            assert str(error), "exceptions must carry a message"
            return False, error


# --- hostile arrays --------------------------------------------------------------------------------


@dataclasses.dataclass
class Hostile:
    """A possibly hostile array argument and what a strict validator makes of it."""

    value: object  # what is passed
    clean: np.ndarray | None  # the C-contiguous float64 array it stands for, None when invalid
    kind: str  # how it was made (for failure messages)


def _layout(draw, array: np.ndarray) -> tuple[object, str]:
    """The same values in another layout: C, Fortran, strided view, reversed copy-back, list."""
    how = draw(st.sampled_from(["c", "fortran", "strided", "list", "negative_strides"]))
    if how == "fortran":
        return np.asfortranarray(array), how
    if how == "strided":
        big = np.zeros((*array.shape[:-1], 2 * array.shape[-1]) if array.ndim else (2,))
        if array.ndim == 0:
            return array, "c"
        big[..., ::2] = array
        view = big[..., ::2]
        assert not view.flags.c_contiguous or array.shape[-1] <= 1
        return view, how
    if how == "negative_strides" and array.ndim >= 1:
        flipped = np.ascontiguousarray(array[..., ::-1])
        return flipped[..., ::-1], how
    if how == "list":
        return array.tolist(), how
    return array, "c"


@st.composite
def hostile(draw, shape: tuple[int, ...], base=None, low: float = -3.0, high: float = 3.0) -> Hostile:
    """An argument meant to have ``shape``: valid (any layout, real dtype) or hostile."""
    if base is None:
        values = np.array(
            draw(st.lists(st.floats(low, high), min_size=math.prod(shape), max_size=math.prod(shape)))
        ).reshape(shape)
    else:
        values = np.array(base, dtype=np.float64).reshape(shape)
    mode = draw(st.integers(0, 9))
    if mode <= 3:  # valid values, some layout
        passed, how = _layout(draw, values)
        return Hostile(passed, values, f"valid/{how}")
    if mode == 4:  # special values somewhere
        bad = values.copy().reshape(-1)
        index = draw(st.integers(0, bad.size - 1))
        bad[index] = draw(st.sampled_from(SPECIAL))
        bad = bad.reshape(shape)
        passed, how = _layout(draw, bad)
        clean = bad if np.all(np.isfinite(bad)) else None
        return Hostile(passed, clean, f"special/{how}")
    if mode == 5:  # wrong shape
        wrong = tuple(draw(st.lists(st.integers(0, 7), min_size=0, max_size=3)))
        assume(wrong != shape)
        size = math.prod(wrong)
        return Hostile(np.full(wrong, 0.1) if size else np.zeros(wrong), None, f"shape{wrong}")
    if mode == 6:  # complex (also with zero imaginary part)
        imaginary = draw(st.sampled_from([0.0, 1.0]))
        return Hostile(values + 1j * imaginary, None, "complex")
    if mode == 7:  # strings, None, objects
        which = draw(st.sampled_from(["str", "none", "object_str", "scalar"]))
        if which == "str":
            return Hostile(values.astype(str), None, "str")
        if which == "none":
            return Hostile(None, None, "None")
        if which == "object_str":
            return Hostile(np.full(shape, "x", dtype=object), None, "object_str")
        return Hostile(1.0, None, "scalar")
    if mode == 8:  # real dtypes other than float64: the same values after conversion
        dtype = draw(st.sampled_from([np.float32, np.int64, np.int32, np.bool_, object]))
        converted = values.astype(dtype)
        return Hostile(converted, converted.astype(np.float64), f"dtype/{np.dtype(dtype)}")
    huge = values.copy()
    huge.reshape(-1)[draw(st.integers(0, huge.size - 1))] = draw(st.sampled_from([1e300, -1e300]))
    return Hostile(huge, huge, "huge")


def _joints(**kwargs) -> st.SearchStrategy[Hostile]:
    return hostile((6,), **kwargs)


# --- fixtures --------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def planner(robot) -> Planner:
    return Planner(robot)


@pytest.fixture(scope="module")
def verifier(robot) -> TrajectoryVerifier:
    return TrajectoryVerifier(robot)


@pytest.fixture
def budget() -> dict[str, int]:
    """Exact checks left for this test (hypothesis runs function fixtures once per test)."""
    return {"left": MAX_VERIFIED}


def _rotation(angles) -> np.ndarray:
    a, b, c = angles
    rz = np.array([[math.cos(a), -math.sin(a), 0], [math.sin(a), math.cos(a), 0], [0, 0, 1]])
    ry = np.array([[math.cos(b), 0, math.sin(b)], [0, 1, 0], [-math.sin(b), 0, math.cos(b)]])
    rx = np.array([[1, 0, 0], [0, math.cos(c), -math.sin(c)], [0, math.sin(c), math.cos(c)]])
    return rz @ ry @ rx


angles = st.tuples(*[st.floats(-math.pi, math.pi)] * 3)


# --- Robot -----------------------------------------------------------------------------------------


@_fuzz(60)
@given(q=_joints(), frame=st.sampled_from([None, "wrist_3_link", "tool0", "", "nope", "\x00", "x" * 5000]))
def test_kinematics_accept_valid_joints_in_any_layout_and_reject_the_rest(robot, q, frame):
    core = robot._core
    for name, python, direct in (
        ("fk", lambda v: robot.fk(v), lambda v: core.frame_pose(v, None)),
        ("jacobian", lambda v: robot.jacobian(v, frame), lambda v: core.jacobian(v, frame)),
        ("frame_pose", lambda v: robot.frame_pose(v, frame or "tool0"), None),
        ("link_poses", lambda v: np.array(list(robot.link_poses(v).values())), lambda v: core.link_poses(v)),
        ("obbs", lambda v: np.hstack([robot.obbs(v).centers, robot.obbs(v).half_extents]), None),
        ("spheres", lambda v: robot.spheres(v).centers, lambda v: core.world_spheres(v)),
        ("within_limits", lambda v: np.array(robot.within_limits(v)), None),
    ):
        if q.value is None and name in ("obbs", "spheres"):
            continue  # obbs(None) / spheres(None): the bodies' own frames, a documented default
        ok, out = _call(python, q.value)
        used = (frame or "tool0") if name == "frame_pose" else frame
        bad_frame = name in ("jacobian", "frame_pose") and used not in (None, "wrist_3_link", "tool0")
        if direct is not None:  # the private core takes and refuses the same values
            ok_core, out_core = _call(direct, q.value)
            assert ok_core == (q.clean is not None and not bad_frame), (name, q.kind, out_core)
        if q.clean is None or bad_frame:
            assert not ok, (name, q.kind, frame)
            continue
        assert ok, (name, q.kind, out)
        reference = python(q.clean)
        np.testing.assert_array_equal(out, reference)  # layout and dtype do not change the result
        if np.all(np.abs(q.clean) < 1e3):
            assert np.all(np.isfinite(np.asarray(out, dtype=np.float64))), name


@_fuzz(60)
@given(
    q=st.lists(st.floats(-3.0, 3.0), min_size=6, max_size=6),
    pose_mode=st.integers(0, 5),
    junk=hostile((4, 4), low=-2.0, high=2.0),
    seed=_joints(),
    weights=st.one_of(st.none(), _joints(low=0.0, high=10.0), _joints(low=-1.0, high=-0.1)),
    hint=st.one_of(st.floats(-10, 10), st.sampled_from(SPECIAL)),
)
def test_ik_on_hostile_poses_seeds_and_weights(robot, q, pose_mode, junk, seed, weights, hint):
    q = np.clip(np.array(q), robot.limits.lower, robot.limits.upper)
    pose = robot.fk(q)
    # Known gap (reported): at the exact wrist singularity (sin q5 = 0) the analytic IK finds no
    # branch for ~1% of configurations (always with q3 = 0 as well); no reachability claim there.
    regular = abs(math.sin(q[4])) > 1e-6
    if pose_mode == 1:  # scaled rotation: not a rigid transform
        pose = pose.copy()
        pose[:3, :3] *= 1.5
        expect_valid = False
    elif pose_mode == 2:  # a reflection
        pose = pose.copy()
        pose[:3, 0] *= -1.0
        expect_valid = False
    elif pose_mode == 3:  # far out of reach, still a pose
        pose = pose.copy()
        pose[:3, 3] = [1e3, -1e300, 5.0]
        expect_valid = True
    elif pose_mode == 4:  # anything
        pose, expect_valid = junk.value, None
    else:
        expect_valid = True
    ok, solutions = _call(robot.ik, pose, hint)
    if expect_valid is False or not math.isfinite(hint):
        assert not ok
    elif expect_valid:
        assert ok, solutions
        assert solutions.shape[1] == 6 and np.all(np.isfinite(solutions))
        for solution in solutions:
            assert robot.within_limits(solution)
            np.testing.assert_allclose(robot.fk(solution), pose, atol=1e-6)
        if pose_mode in (0, 5) and regular:
            assert solutions.shape[0] >= 1  # the pose of an in-limits q is reachable
    w = None if weights is None else weights.value
    ok, nearest = _call(robot.ik_nearest, pose, seed.value, w)
    # weights=None (drawn directly, or as the hostile "None") means the default weights: valid
    bad_weights = w is not None and (weights.clean is None or np.any(weights.clean < 0))
    if seed.clean is None or bad_weights or expect_valid is False:
        assert not ok, (seed.kind, None if weights is None else weights.kind)
    elif expect_valid:
        assert ok, nearest
        if nearest is not None:
            np.testing.assert_allclose(robot.fk(nearest), pose, atol=1e-6)
            assert robot.within_limits(nearest)
        elif pose_mode in (0, 5) and regular and np.all(np.abs(seed.clean) <= 2 * math.pi):
            raise AssertionError("reachable pose, seed within the limits, but ik_nearest gave None")
    # The private core with the same arguments: no crash, only clear errors.
    _call(robot._core.ik_all, pose, hint)
    _call(robot._core.ik_nearest, pose, seed.value, w)


@_fuzz(10)
@given(
    spacing=st.sampled_from([0.06, 0.02, 0.0, -0.1, math.nan, math.inf, 1e-300, 1e300, 5e-324]),
    opening=st.sampled_from([0.085, 0.0, -0.01, 1.0, math.nan, math.inf]),
    velocity=st.sampled_from([math.pi, 0.0, -1.0, math.nan, math.inf, 1e300]),
    joints=st.sampled_from(["default", "five", "swapped", "garbage"]),
)
def test_robot_model_rejects_a_hostile_spec(robot, spacing, opening, velocity, joints):
    spec = _core.RobotSpec()
    base = robot.spec.to_core()
    spec.tool_frame, spec.flange_frame, spec.finger_joints = (
        base.tool_frame,
        base.flange_frame,
        base.finger_joints,
    )
    names = list(base.arm_joints)
    spec.arm_joints = {
        "default": names,
        "five": names[:5],
        "swapped": [names[1], names[0], *names[2:]],
        "garbage": ["x"] * 6,
    }[joints]
    spec.finger_opening_m = opening
    spec.velocity_limit = np.full(6, velocity)
    spec.acceleration_limit = base.acceleration_limit
    layout = _core.SphereLayout()
    layout.max_spacing_m = spacing
    layout.bodies_without_spheres = ["base_link"]
    spec.spheres = layout
    valid = (
        joints == "default"
        and 1e-3 <= spacing < math.inf
        and 0.0 <= opening <= 0.085
        and 0 < velocity < math.inf
    )
    ok, model = _call(_core.RobotModel, str(robot.urdf_path), spec, [])
    assert ok == valid, (spacing, opening, velocity, joints, model)
    for path in ("/nonexistent.urdf", "", "/tmp"):
        assert not _call(_core.RobotModel, path, base, [])[0]


# --- motions and obstacles -------------------------------------------------------------------------


@_fuzz(100)
@given(
    n=st.integers(0, 12),
    points=hostile((3,), low=-2.0, high=2.0),
    t_start=st.one_of(st.floats(-10, 10), st.sampled_from(SPECIAL)),
    duration=st.one_of(st.floats(1e-3, 10), st.sampled_from([0.0, -1.0, 1e-300, *SPECIAL])),
    t=st.one_of(st.floats(-100, 100), st.sampled_from(SPECIAL)),
)
def test_body_motion_validates_its_curve_and_times(n, points, t_start, duration, t):
    if points.clean is not None and n >= 1:
        control = np.linspace(points.clean, points.clean[::-1] * 2.0, n) if n > 1 else points.clean[None]
        if points.kind.startswith("valid/fortran"):
            control = np.asfortranarray(control)
    elif points.clean is not None:  # n = 0: no control points
        control = np.zeros((0, 3))
    else:
        control = points.value
    ok, motion = _call(_core.BodyMotion, control, t_start, duration)
    fixed_ok, _ = _call(_core.BodyMotion.fixed, points.value)
    assert fixed_ok == (points.clean is not None), points.kind
    if points.clean is None and not points.kind.startswith("shape"):
        assert not ok, points.kind  # strings, complex, None, a scalar, NaN: never a curve
    if not ok:
        return
    # Accepted: finite real control points of shape (n, 3), 1 to 10 rows (a (k, 3) array of another
    # drawn shape is such a curve), finite start, finite positive duration.
    accepted = np.asarray(control, dtype=np.float64)
    assert accepted.ndim == 2 and accepted.shape[1] == 3, points.kind
    assert 1 <= accepted.shape[0] <= 10 and np.all(np.isfinite(accepted)), points.kind
    assert math.isfinite(t_start) and math.isfinite(duration) and duration > 0
    assert math.isfinite(motion.max_speed)
    for method in (motion.position, motion.velocity):
        ok, value = _call(method, t)
        assert ok == math.isfinite(t), (t, value)
        if ok and abs(t) <= 100 and np.all(np.abs(accepted) < 1e10):
            assert value.shape == (3,) and np.all(np.isfinite(value))


@_fuzz(100)
@given(
    half=hostile((3,), low=-0.2, high=0.5),
    angles=angles,
    rotation_mode=st.sampled_from(["rotation", "fortran", "reflection", "scaled", "nan", "junk"]),
    clearance=st.one_of(st.floats(-0.1, 0.2), st.sampled_from(SPECIAL)),
    gripper_clearance=st.sampled_from([0.01, 0.0, -0.01, math.nan, math.inf, 1e300]),
)
def test_obstacle_rejects_degenerate_boxes(half, angles, rotation_mode, clearance, gripper_clearance):
    rotation = _rotation(angles)
    if rotation_mode == "fortran":
        rotation = np.asfortranarray(rotation)
    elif rotation_mode == "reflection":
        rotation = rotation @ np.diag([1.0, 1.0, -1.0])
    elif rotation_mode == "scaled":
        rotation = 1.01 * rotation
    elif rotation_mode == "nan":
        rotation = np.full((3, 3), math.nan)
    elif rotation_mode == "junk":
        rotation = np.ones((2, 3))
    motion = _core.BodyMotion.fixed(np.array([0.5, 0.0, 0.3]))
    ok, obstacle = _call(_core.Obstacle, half.value, rotation, motion, clearance, gripper_clearance, False)
    valid = (
        half.clean is not None
        and np.all(half.clean > 0)
        and rotation_mode in ("rotation", "fortran")
        and 0 < clearance < math.inf
        and 0 < gripper_clearance < math.inf
    )
    assert ok == bool(valid), (half.kind, rotation_mode, clearance, gripper_clearance, obstacle)
    if ok:
        np.testing.assert_array_equal(obstacle.rotation, rotation)
        np.testing.assert_array_equal(obstacle.half_extents, half.clean)


def _obstacles(robot, rng, count: int, far: bool = False) -> list[Obstacle]:
    out = []
    for _ in range(count):
        center = rng.uniform([-0.8, -0.8, 0.0], [0.8, 0.8, 0.9])
        if far:
            center = center + np.array([5.0, 0.0, 0.0])
        half = rng.uniform(0.005, 0.2, 3)
        velocity = rng.normal(0.0, 0.2, 3)
        motion = Motion(np.array([center, center + velocity]), 0.0, 1.0, 0.0)
        out.append(Obstacle(half, _rotation(rng.uniform(-math.pi, math.pi, 3)), motion))
    return out


@_fuzz(40)
@given(
    q=_joints(),
    t=st.one_of(st.floats(-100, 100), st.sampled_from(SPECIAL)),
    inflation=st.one_of(st.floats(0.0, 0.2), st.sampled_from([-0.01, -1.0, *SPECIAL])),
    count=st.sampled_from([0, 1, 5, 2000]),
    seed=st.integers(0, 2**32 - 1),
)
def test_collision_queries_with_empty_and_thousands_of_obstacles(
    robot, planner, q, t, inflation, count, seed
):
    rng = np.random.default_rng(seed)
    obstacles = _obstacles(robot, rng, count)
    core_obstacles = [o.to_core() for o in obstacles]
    valid = q.clean is not None and math.isfinite(t)
    ok, hit = _call(planner.in_collision, q.value, t, obstacles, inflation)
    assert ok == (valid and math.isfinite(inflation) and inflation >= 0), (q.kind, t, inflation, hit)
    if ok:
        assert isinstance(hit, bool)
        if count == 0:
            assert not hit
        assert hit == planner._core.in_collision(q.clean, t, core_obstacles, inflation)
    ok, out = _call(_core.collision_cost, robot._core, q.value, t, core_obstacles)
    assert ok == valid, (q.kind, t, out)  # the private core refuses what the public layer refuses
    if ok:
        value, gradient = out
        assert value >= 0.0 and gradient.shape == (6,)
        if np.all(np.abs(q.clean) < 1e3) and abs(t) <= 100:
            assert math.isfinite(value) and np.all(np.isfinite(gradient))
            if count == 0:
                assert value == 0.0


# --- the trajectory cost ---------------------------------------------------------------------------


@_fuzz(60)
@given(
    start=_joints(),
    # goals outside the limits are still costs, not errors, up to a turn outside the joint range
    goal=_joints(low=-10.0, high=10.0),
    dt=st.one_of(st.floats(1e-3, 1.0), st.sampled_from([0.0, -0.1, 1e-300, *SPECIAL])),
    segments=st.sampled_from([-1, 0, 3, 4, 10, 100000, 100001, 2**31 - 1, 2**31, 2**63]),
    t_start=st.one_of(st.floats(-10, 10), st.sampled_from(SPECIAL)),
    x_mode=st.sampled_from(["ok", "nan", "short", "complex", "fortran2d"]),
    count=st.sampled_from([0, 3]),
    seed=st.integers(0, 2**32 - 1),
)
def test_trajectory_cost_setup_and_evaluation(robot, start, goal, dt, segments, t_start, x_mode, count, seed):
    rng = np.random.default_rng(seed)
    obstacles = [o.to_core() for o in _obstacles(robot, rng, count)]
    zeros = np.zeros(6)
    settings = PlannerSettings().to_core()
    segments_ok = 4 <= segments <= 100000
    if segments == 100000 and dt < 1e300:
        segments = 10  # a cost of 100000 segments is valid but slow to evaluate: keep the check cheap
    args = (
        robot._core,
        settings,
        obstacles,
        start.value,
        zeros,
        zeros,
        goal.value,
        zeros,
        dt,
        segments,
        t_start,
    )
    ok, cost = _call(_core.TrajectoryCost, *args)
    vectors_ok = start.clean is not None and goal.clean is not None
    lower, upper = robot.limits.lower - 2 * math.pi, robot.limits.upper + 2 * math.pi
    near_range = vectors_ok and all(np.all((v >= lower) & (v <= upper)) for v in (start.clean, goal.clean))
    valid = near_range and segments_ok and 1e-6 <= dt <= 100.0 and math.isfinite(t_start)
    assert ok == valid, (start.kind, goal.kind, dt, segments, t_start, cost)
    if not ok:
        return
    n = cost.num_variables
    x = rng.normal(0.0, 0.5, n)
    if x_mode == "nan":
        x[rng.integers(0, n)] = math.nan
    elif x_mode == "short":
        x = x[:-1]
    elif x_mode == "complex":
        x = x + 1j
    elif x_mode == "fortran2d":
        x = np.asfortranarray(x.reshape(-1, 6)) if n % 6 == 0 else x
    ok, out = _call(cost, x)
    assert ok == (x_mode in ("ok",)), (x_mode, out)
    if (
        ok
        and start.clean is not None
        and np.all(np.abs(start.clean) < 10)
        and dt >= 1e-3
        and abs(t_start) <= 10
    ):
        value, gradient, parts = out
        assert math.isfinite(value) and np.all(np.isfinite(gradient)) and gradient.shape == (n,)
        assert set(parts) >= {"smoothness", "collision", "feasibility", "terminal", "joint_limits", "total"}
    points = cost.unpack(rng.normal(0.0, 0.5, n))
    assert _call(cost.pack, points, np.zeros(6))[0]
    assert not _call(cost.pack, points[:-1], np.zeros(6))[0]
    assert not _call(cost.pack, points, np.zeros(5))[0]
    assert not _call(cost.unpack, np.zeros(n + 1))[0]


# --- settings --------------------------------------------------------------------------------------

_FLOAT_FIELDS = [f.name for f in dataclasses.fields(PlannerSettings) if f.type == "float"]
_INT_FIELDS = [f.name for f in dataclasses.fields(PlannerSettings) if f.type == "int"]
_FLOAT_VALUES = [math.nan, math.inf, -math.inf, -1.0, 0.0, 1e-300, 1e300, 0.5, 2.0]
_INT_VALUES = [-1, 0, 1, 3, 4, 2**31 - 1, 2**31, 2**63]


@_fuzz(100)
@given(
    changes=st.lists(
        st.one_of(
            st.tuples(st.sampled_from(_FLOAT_FIELDS), st.sampled_from(_FLOAT_VALUES)),
            st.tuples(st.sampled_from(_INT_FIELDS), st.sampled_from(_INT_VALUES)),
            st.tuples(st.sampled_from(_FLOAT_FIELDS + _INT_FIELDS), st.sampled_from(["x", None, 1j])),
        ),
        min_size=1,
        max_size=3,
    )
)
def test_planner_settings_reject_non_finite_and_unbounded_values(robot, changes):
    s = PlannerSettings()
    for name, value in changes:
        s = dataclasses.replace(s, **{name: value})
    ok, planner = _call(Planner, robot, s)
    for name, value in dict(changes).items():  # the last change of a field wins
        if not isinstance(value, int | float) or isinstance(value, bool):
            assert not ok, (name, value)
        elif isinstance(value, float) and not math.isfinite(value):
            assert not ok, (name, value)
        elif name in _INT_FIELDS and isinstance(value, int) and not -(2**31) <= value < 2**31:
            assert not ok, (name, value)
    if not ok:
        return
    # Accepted settings bound the work: one plan returns (the watchdog catches a hang).
    assume(not (s.max_iterations > 10_000 and not 0 < s.time_budget_s <= 0.1))
    scene = make_scene(0)
    ok, result = _call(
        planner.plan,
        scene.q_start,
        scene.t_now,
        scene.target_motion,
        scene.target_rotation,
        scene.pregrasps[:1],
        scene.obstacles,
    )
    assert ok, result
    assert all(c.status in STATUSES for c in result.candidates)


# --- the planner -----------------------------------------------------------------------------------


def _check_ok_candidates(result, obstacles, verifier, budget) -> None:
    """Every candidate has a known status; the first ok one is checked exactly while budget lasts."""
    checked = False
    for candidate in result.candidates:
        assert candidate.status in STATUSES
        event(f"candidate {candidate.status}")
        if candidate.feasible:
            assert candidate.trajectory is not None
            assert np.all(np.isfinite(candidate.trajectory.control_points))
            if budget["left"] > 0 and not checked:
                budget["left"] -= 1
                checked = True
                event("ok candidate checked exactly")
                report = verifier.verify(
                    candidate.trajectory, obstacles, candidate.pregrasp_pose, candidate.pregrasp_velocity
                )
                assert report.ok, report


@_fuzz(20, planner=True)
@given(
    scene_seed=st.integers(0, 50),
    q=_joints(),
    qd=st.one_of(st.none(), _joints(low=-0.5, high=0.5)),
    t_now=st.one_of(st.floats(-5, 5), st.sampled_from(SPECIAL)),
    rotation_mode=st.sampled_from(["scene", "fortran", "reflection", "nan", "junk"]),
    pregrasp_mode=st.sampled_from(["scene", "fortran", "strided", "empty", "nan", "2d", "scaled", "1e300"]),
    target_mode=st.sampled_from(["scene", "far", "fast", "zero_duration"]),
    extra=st.sampled_from([0, 2000]),
)
def test_planner_on_hostile_requests(
    robot,
    planner,
    verifier,
    budget,
    scene_seed,
    q,
    qd,
    t_now,
    rotation_mode,
    pregrasp_mode,
    target_mode,
    extra,
):
    scene = make_scene(scene_seed)
    rng = np.random.default_rng(scene_seed)
    start = scene.q_start if q.kind.startswith("valid") else q.value
    start_clean = scene.q_start if q.kind.startswith("valid") else q.clean
    rotation = scene.target_rotation
    if rotation_mode == "fortran":
        rotation = np.asfortranarray(rotation)
    elif rotation_mode == "reflection":
        rotation = rotation @ np.diag([1.0, 1.0, -1.0])
    elif rotation_mode == "nan":
        rotation = np.full((3, 3), math.nan)
    elif rotation_mode == "junk":
        rotation = np.ones((3, 4))
    pregrasps = np.asarray(scene.pregrasps[:3])
    if pregrasp_mode == "fortran":
        pregrasps = np.asfortranarray(pregrasps)
    elif pregrasp_mode == "strided":
        big = np.zeros((pregrasps.shape[0] * 2, 4, 4))
        big[::2] = pregrasps
        pregrasps = big[::2]
    elif pregrasp_mode == "empty":
        pregrasps = np.zeros((0, 4, 4))
    elif pregrasp_mode == "nan":
        pregrasps = pregrasps.copy()
        pregrasps[0, 1, 3] = math.nan
    elif pregrasp_mode == "2d":
        pregrasps = pregrasps[:, :3]
    elif pregrasp_mode == "scaled":
        pregrasps = pregrasps * 2.0
    elif pregrasp_mode == "1e300":
        pregrasps = pregrasps.copy()
        pregrasps[:, :3, 3] = 1e300
    motion = scene.target_motion
    if target_mode == "far":  # goals out of reach: the pregrasps can only be met outside the limits
        motion = Motion(
            motion.control_points + np.array([3.0, 3.0, 0.0]), motion.t_start, motion.duration, 0.0
        )
    elif target_mode == "fast":
        motion = Motion(motion.control_points * 50.0, motion.t_start, motion.duration, 0.0)
    obstacles = list(scene.obstacles) + _obstacles(robot, rng, extra, far=True)
    qd_value = None if qd is None else qd.value
    if target_mode == "zero_duration":
        with pytest.raises(ValueError):
            Motion(motion.control_points, motion.t_start, 0.0, 0.0)
        ok, _ = _call(_core.BodyMotion, np.asarray(motion.control_points), motion.t_start, 0.0)
        assert not ok
    ok, result = _call(planner.plan, start, t_now, motion, rotation, pregrasps, obstacles, qd=qd_value)
    within = start_clean is not None and robot.within_limits(start_clean)
    valid = (
        within
        and (qd is None or qd.clean is not None)
        and math.isfinite(t_now)
        and rotation_mode in ("scene", "fortran")
        and pregrasp_mode in ("scene", "fortran", "strided", "1e300")
    )
    assert ok == valid, (q.kind, qd and qd.kind, t_now, rotation_mode, pregrasp_mode, result)
    event(f"request {'accepted' if ok else 'rejected'}")
    if not ok:
        return
    if target_mode == "far" or pregrasp_mode == "1e300":
        assert result.best is None
    if pregrasp_mode == "scene" and rotation_mode == "scene" and abs(t_now) <= 5 and extra == 0:
        _check_ok_candidates(result, obstacles, verifier, budget)
    else:
        for candidate in result.candidates:
            assert candidate.status in STATUSES
            if candidate.feasible:
                assert np.all(np.isfinite(candidate.trajectory.control_points))


@_fuzz(20, planner=True)
@given(scene_seed=st.integers(0, 1000), goal_shift=st.floats(-1.0, 1.0))
def test_every_ok_candidate_of_seeded_scenes_passes_the_exact_check(
    robot, planner, verifier, budget, scene_seed, goal_shift
):
    """Valid, randomly perturbed scenes: feasible labels agree with the independent exact check."""
    scene = make_scene(scene_seed)
    motion = scene.target_motion
    motion = Motion(motion.control_points, motion.t_start + goal_shift, motion.duration, 0.0)
    ok, result = _call(
        planner.plan,
        scene.q_start,
        scene.t_now,
        motion,
        scene.target_rotation,
        scene.pregrasps,
        scene.obstacles,
    )
    assert ok, result
    _check_ok_candidates(result, scene.obstacles, verifier, budget)


def test_core_planner_rejects_hostile_arguments_directly(robot):
    """The private core's own checks, without the Python layer's."""
    core = _core.Planner(robot._core, PlannerSettings().to_core())
    scene = make_scene(0)
    motion = _core.BodyMotion(np.asarray(scene.target_motion.control_points), 0.0, 2.0)
    obstacles = [o.to_core() for o in scene.obstacles]
    zeros = np.zeros(6)
    good = (scene.q_start, zeros, zeros, 0.0, motion, scene.target_rotation, scene.pregrasps[:1], obstacles)
    assert _call(core.plan, *good)[0]
    for index, bad in [
        (0, np.full(6, 10.0)),
        (0, np.zeros(5)),
        (1, np.full(6, math.nan)),
        (2, np.full(6, math.inf)),
        (3, math.nan),
        (3, math.inf),
        (5, -np.eye(3)),
        (5, np.zeros((3, 3))),
        (6, np.zeros((0, 4, 4))),
        (6, np.zeros((2, 4, 3))),
        (6, np.full((1, 4, 4), math.nan)),
        (6, np.zeros((1, 4, 4), dtype=complex)),
        (7, [None]),
        (7, ["box"]),
    ]:
        args = list(good)
        args[index] = bad
        ok, error = _call(core.plan, *args)
        assert not ok, (index, bad)
