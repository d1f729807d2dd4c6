"""The working conditions as seeded episode generators (no pybullet): METHOD.md 12.2's seven, and
three harder ones of issue 16 (8-10).

:func:`make_episode` turns (condition, object, seed) into an :class:`EpisodeSpec`: the belt, the target's
start and speed profile, and the obstacles with their sizes and motions. The spec depends on nothing
else (common random numbers: every method sees the same episode for the same seed). World frame = UR5
``base_link``, z up, SI units (m, s, rad). The belt's top surface is z = 0; a linear condition on a
user's belt (``make_episode(..., belt=BeltPose(...))``) is drawn so and carried onto the belt's pose
(:mod:`seqspa.sim.belt_layout`).

Conditions (ranges exactly as METHOD.md 12.2; choices that the table leaves open are noted):

1. linear: r ~ U[0.35, 0.55] m (belt centre line y = r), l ~ U[0.30, 0.50] m, |v| ~ U[0.05, 0.10] m/s
   with a random sign; the target starts at x0 = -sign(v) l, y = r, yaw ~ U[-pi, pi].
2. 1 + one static box 0.06 x 0.06 x U[0.3, 0.6] m per region (azimuth sectors [10, 60], [120, 170],
   [200, 340] deg of the annulus 0.30-0.55 m around the base); a pose within 0.2 m of the belt centre
   line, or within 5 cm of the arm's home-pose boxes, is resampled (the latter is our addition: the arm
   must not start in collision).
3. 1 + one box on the belt (sides U[0.05, 0.08] m, height U[0.08, 0.20] m) at dx = +-U[0.12, 0.20] m
   from the target, lateral offset U[-0.05, 0.05] m, carried by the belt.
4. 1 + one external box (sides U[0.08, 0.15] m) on a line along the belt at y = r + U[-0.1, 0.1] m,
   centre height U[0.2, 0.8] m, starting at x0 + U[-0.3, 0.3] m with speed U[0.05, 0.15] m/s in a
   random direction; 1-3 speed steps at times U[1, 8] s (our choice), each a new speed U[0.05, 0.15]
   m/s, reversing the direction with probability 0.3. Size and start are drawn again while the
   start is within 5 cm of the arm at HOME (it must not start in collision).
5. 1 + one static (random region), one belt box and one external box, each as in 2-4.
6. 1 with 3-5 sharp speed changes, each a new speed U[0.05, 0.10] m/s, direction kept, at intervals of
   U[1, 3] s.
7. circular: uniform motion around the base on radius r ~ U[0.40, 0.60] m, |v| ~ U[0.05, 0.10] m/s,
   start angle U[-pi, pi], random direction (+ = counter-clockwise); the object turns with its path.

The harder conditions (issue 16; every range our choice unless stated in the issue):

8. fast: condition 5's layout (one static box, one belt box, one external box) with the target at
   |v| ~ U[0.20, 0.40] m/s (issue 16), starting further upstream, l ~ U[0.60, 0.90] m, and the
   external box's speeds U[0.05, 0.40] m/s (issue 16: up to 0.4 m/s).
9. clutter: condition 1 among 3-9 random axis-aligned boxes (issue 16; sides U[0.04, 0.12] m), 1 to
   n - 1 of them static, the others sweeping along x like condition 4's external box; centres at
   x ~ U[-0.70, 0.70] m, y ~ r + U[-0.45, 0.30] m, z ~ U[0.05, 0.60] m (static) or U[0.20, 0.80] m
   (sweeping). A box is resampled when it starts within 5 cm of the arm's home-pose boxes (a
   sweeping box: when its track along x passes them), within 2 cm of another box, or inside the
   column over the belt (its width + 3 cm) below z = 0.30 m, where the target rides.
10. wander: the target on a table (top z = 0) that slides it along a random smooth closed curve
    (:class:`~seqspa.sim.wander.WanderPath`) at a smoothly varying speed in [0.05, 0.20] m/s (issue
    16): the curve's centre at azimuth U[60, 120] deg and U[0.45, 0.55] m from the base, an ellipse
    of half axes U[0.10, 0.20] m rotated by U[-pi, pi], with 2nd and 3rd harmonics; every curve point
    0.30-0.70 m from the base axis, the table (the curve's bounds + 0.12 m) at least 0.15 m from it.
    The speed is a mean U[0.08, 0.17] m/s plus two sinusoids of U[0.4, 1.5] rad/s that stay inside
    the range. The object does not turn.
"""

from __future__ import annotations

import math
import zlib
from dataclasses import dataclass
from functools import cache, cached_property

import numpy as np
from numpy.typing import NDArray

from seqspa.object_registry import object_entry
from seqspa.objects import OBJECT_NAMES
from seqspa.sim.belt_layout import canonical_bounds, on_belt
from seqspa.sim.belt_pose import BeltPose
from seqspa.sim.obstacle_spec import ObstacleSpec, SpeedProfile  # (re-exported: part of the spec)
from seqspa.sim.wander import WanderPath

CONDITIONS = (1, 2, 3, 4, 5, 6, 7, 8, 9, 10)
CONDITION_NAMES = {
    1: "linear",
    2: "linear_static_obstacles",
    3: "linear_belt_obstacle",
    4: "linear_external_obstacle",
    5: "linear_all_obstacles",
    6: "linear_varying_speed",
    7: "circular",
    8: "fast",
    9: "clutter",
    10: "wander",
}
PATHS = ("linear", "circular", "wander")  # the target's path kinds (EpisodeSpec.path)
BELT_WIDTH_M = 0.30  # belt width across its motion, m (METHOD 12.1)
BELT_LENGTH_M = 2.0  # linear belt length along x, centred on x = 0, m
BELT_END_X_M = 1.0  # an episode ends when the target passes |x| = 1.0 m (linear belt)
EPISODE_TIME_LIMIT_S = 30.0  # an episode ends at 30 s (METHOD 12.1)
STATIC_SECTORS_DEG = ((10.0, 60.0), (120.0, 170.0), (200.0, 340.0))  # static obstacle regions
STATIC_ANNULUS_M = (0.30, 0.55)  # inner and outer radius of the static regions, m
STATIC_SIDE_M = 0.06  # static box footprint side, m
STATIC_HEIGHT_M = (0.3, 0.6)  # static box height range, m
STATIC_BELT_KEEPOUT_M = 0.2  # static boxes keep this far (centre) from the belt centre line, m
STATIC_ARM_CLEARANCE_M = 0.05  # static boxes keep this far from the arm's home-pose boxes, m
LINEAR_RADIUS_M = (0.35, 0.55)
LINEAR_START_M = (0.30, 0.50)
LINEAR_SPEED_M_S = (0.05, 0.10)
BELT_BOX_SIDE_M = (0.05, 0.08)
BELT_BOX_HEIGHT_M = (0.08, 0.20)
BELT_BOX_DX_M = (0.12, 0.20)
BELT_BOX_DY_M = (-0.05, 0.05)
EXTERNAL_SIDE_M = (0.08, 0.15)
EXTERNAL_HEIGHT_M = (0.2, 0.8)
EXTERNAL_DY_M = (-0.1, 0.1)
EXTERNAL_DX_M = (-0.3, 0.3)
EXTERNAL_SPEED_M_S = (0.05, 0.15)
EXTERNAL_STEPS = (1, 3)  # number of external speed steps, inclusive
EXTERNAL_STEP_TIME_S = (1.0, 8.0)  # when they happen, uniform, s (our choice)
EXTERNAL_REVERSAL_PROBABILITY = 0.3
VARYING_CHANGES = (3, 5)  # condition 6: number of speed changes, inclusive
VARYING_INTERVAL_S = (1.0, 3.0)  # condition 6: time between changes, s
CIRCULAR_RADIUS_M = (0.40, 0.60)
FAST_SPEED_M_S = (0.20, 0.40)  # condition 8: |v| of the target
FAST_START_M = (0.60, 0.90)  # condition 8: l, the start distance
FAST_EXTERNAL_SPEED_M_S = (0.05, 0.40)  # condition 8: the external box's speeds
CLUTTER_BOXES = (3, 9)  # condition 9: number of boxes, inclusive
CLUTTER_SIDE_M = (0.04, 0.12)  # condition 9: box sides
CLUTTER_X_M = (-0.70, 0.70)  # condition 9: box centre x
CLUTTER_DY_M = (-0.45, 0.30)  # condition 9: box centre y - r
CLUTTER_STATIC_Z_M = (0.05, 0.60)  # condition 9: static box centre height
CLUTTER_SWEEP_Z_M = (0.20, 0.80)  # condition 9: sweeping box centre height
CLUTTER_ARM_CLEARANCE_M = 0.05  # condition 9: boxes keep this far from the arm's home-pose boxes
CLUTTER_BOX_CLEARANCE_M = 0.02  # condition 9: boxes start this far apart
CLUTTER_PATH_MARGIN_M = 0.03  # condition 9: the kept-free column is the belt's width + this each side
CLUTTER_PATH_HEIGHT_M = 0.30  # condition 9: ... up to this height, m
WANDER_SPEED_M_S = (0.05, 0.20)  # condition 10: the speed stays in this range
WANDER_SPEED_MEAN_M_S = (0.08, 0.17)  # condition 10: mean speed
WANDER_SPEED_OMEGA_RAD_S = (0.4, 1.5)  # condition 10: angular frequencies of the speed's sinusoids
WANDER_CENTRE_AZIMUTH_DEG = (60.0, 120.0)  # condition 10: the curve centre's azimuth
WANDER_CENTRE_RADIUS_M = (0.45, 0.55)  # condition 10: ... and distance from the base
WANDER_AXES_M = (0.10, 0.20)  # condition 10: the base ellipse's half axes
WANDER_REACH_M = (0.30, 0.70)  # condition 10: every curve point this far from the base axis
WANDER_TABLE_MARGIN_M = 0.12  # condition 10: the table extends this far beyond the curve
WANDER_TABLE_BASE_CLEARANCE_M = 0.15  # condition 10: the table keeps this far from the base axis
_SEED_SALT = 20261213  # keeps these streams apart from other seeded generators of the project


@dataclass(frozen=True)
class EpisodeSpec:
    """One seeded episode: everything the world needs, nothing about the method.

    Attributes:
        condition: 1..10 (:data:`CONDITIONS`).
        object_name: a shipped or registered object (:mod:`seqspa.object_registry`).
        seed: the episode seed.
        path: ``"linear"`` (belt along x at y = r, or at :attr:`belt_pose`), ``"circular"`` (a
            turntable ring about the base z axis, centre line on radius r) or ``"wander"`` (a table
            sliding the target along :attr:`wander`).
        belt_radius_m: r, m (linear: the belt centre line's y; circular: the ring's centre radius;
            wander: the curve centre's distance from the base).
        start_offset_m: l, m, the linear start distance (x0 = -sign(v) l); 0 for circular.
        start_angle_rad: the circular start azimuth, rad; 0 for linear.
        target_start: (x, y) of the target at t = 0, m (its bottom rests on the belt's top).
        target_yaw_rad: the target's yaw at t = 0, rad.
        profile: the belt's speed profile (signed; wander: the mean speed, the table follows
            :attr:`wander`).
        obstacles: the obstacles, in the order static, belt, external.
        time_limit_s: episode time limit, s.
        belt_width_m: the belt's width across its motion, m (the world's conveyor and the planner's
            model of it).
        belt_length_m: the linear belt's length along x, centred on x = 0, m; the episode ends when
            the target passes its end (:attr:`belt_end_x_m`).
        wander: the wander path (path ``"wander"``), else None.
        belt_pose: the linear belt's pose in the base frame (:class:`~seqspa.sim.belt_pose.BeltPose`;
            the default: along x at y = r, top at z = 0); :attr:`belt` resolves its centre.
    """

    condition: int
    object_name: str
    seed: int
    path: str
    belt_radius_m: float
    start_offset_m: float
    start_angle_rad: float
    target_start: tuple[float, float]
    target_yaw_rad: float
    profile: SpeedProfile
    obstacles: tuple[ObstacleSpec, ...]
    time_limit_s: float = EPISODE_TIME_LIMIT_S
    belt_width_m: float = BELT_WIDTH_M
    belt_length_m: float = BELT_LENGTH_M
    wander: WanderPath | None = None
    belt_pose: BeltPose = BeltPose()

    @property
    def belt_end_x_m(self) -> float:
        """|x| of the linear belt's ends in the belt frame (world x on the default belt), m."""
        return self.belt_length_m / 2

    @cached_property
    def belt(self) -> BeltPose:
        """The linear belt's pose with its centre resolved (:meth:`BeltPose.resolved`; computed once:
        the loop and the world ask at every step)."""
        return self.belt_pose.resolved(self.belt_radius_m)

    @cached_property
    def belt_canonical(self) -> bool:
        """Whether the belt is the default one (along x at y = r, top at z = 0)."""
        return self.belt_pose.is_canonical(self.belt_radius_m)

    def belt_point(self, start_xy: tuple[float, float], t: float) -> NDArray[np.float64]:
        """Where the belt surface carries a point that starts at (x, y) at t = 0, at time t (s): (2,) m.

        The nominal, slip-free path (for tests and the harness's bookkeeping; the world moves bodies by
        friction)."""
        x, y = start_xy
        if self.wander is not None:
            return np.array([x, y]) + self.wander.position(t) - self.wander.position(0.0)
        s = self.profile.distance(t)
        if self.path == "linear" and not self.belt_canonical:
            belt = self.belt
            start = np.array([x, y, belt.surface_z(start_xy)])
            return (start + s * belt.direction)[:2]
        if self.path == "linear":
            return np.array([x + s, y])
        angle = s / self.belt_radius_m
        c, sn = math.cos(angle), math.sin(angle)
        return np.array([c * x - sn * y, sn * x + c * y])

    def target_nominal_xy(self, t: float) -> NDArray[np.float64]:
        """The target's slip-free (x, y) at time t (s), m."""
        return self.belt_point(self.target_start, t)

    def obstacles_of(self, kind: str) -> tuple[ObstacleSpec, ...]:
        """The obstacles of one kind."""
        return tuple(o for o in self.obstacles if o.kind == kind)


@cache
def _home_boxes() -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """World axis-aligned bounds (lower (n, 3), upper (n, 3)) of the arm's OBBs at HOME_Q, m."""
    from seqspa.robot import HOME_Q, Robot

    boxes = Robot().obbs(HOME_Q)
    reach = np.einsum("nij,nj->ni", np.abs(boxes.rotations), boxes.half_extents)
    return boxes.centers - reach, boxes.centers + reach


def _static_clear_of_arm(center_xy: NDArray[np.float64], height: float, arm) -> bool:
    lower, upper = arm
    half = STATIC_SIDE_M / 2 + STATIC_ARM_CLEARANCE_M
    box_lower = np.array([center_xy[0] - half, center_xy[1] - half, 0.0])
    box_upper = np.array([center_xy[0] + half, center_xy[1] + half, height + STATIC_ARM_CLEARANCE_M])
    overlap = np.all((lower <= box_upper) & (upper >= box_lower), axis=1)
    return not bool(np.any(overlap[1:]))  # the base link sits at the origin, far from the annulus


def _static_box(rng: np.random.Generator, region: int, r: float, name: str, arm) -> ObstacleSpec:
    sector = STATIC_SECTORS_DEG[region]
    while True:
        azimuth = math.radians(rng.uniform(*sector))
        radius = rng.uniform(*STATIC_ANNULUS_M)
        height = rng.uniform(*STATIC_HEIGHT_M)
        center = np.array([radius * math.cos(azimuth), radius * math.sin(azimuth)])
        if abs(center[1] - r) > STATIC_BELT_KEEPOUT_M and _static_clear_of_arm(center, height, arm):
            break
    half = STATIC_SIDE_M / 2
    return ObstacleSpec("static", name, (half, half, height / 2), (center[0], center[1], height / 2))


def _belt_box(rng: np.random.Generator, target: tuple[float, float], name: str) -> ObstacleSpec:
    sides = rng.uniform(*BELT_BOX_SIDE_M, size=2)
    height = rng.uniform(*BELT_BOX_HEIGHT_M)
    dx = rng.choice([-1.0, 1.0]) * rng.uniform(*BELT_BOX_DX_M)
    dy = rng.uniform(*BELT_BOX_DY_M)
    return ObstacleSpec(
        "belt",
        name,
        (sides[0] / 2, sides[1] / 2, height / 2),
        (target[0] + dx, target[1] + dy, height / 2),
    )


def _external_profile(rng: np.random.Generator, speed_range: tuple[float, float]) -> SpeedProfile:
    """An external box's speed along x: a random direction, 1-3 steps (condition 4)."""
    direction = float(rng.choice([-1.0, 1.0]))
    speeds = [direction * rng.uniform(*speed_range)]
    count = int(rng.integers(EXTERNAL_STEPS[0], EXTERNAL_STEPS[1] + 1))
    times = np.sort(rng.uniform(*EXTERNAL_STEP_TIME_S, size=count))
    for _ in range(count):
        if rng.random() < EXTERNAL_REVERSAL_PROBABILITY:
            direction = -direction
        speeds.append(direction * rng.uniform(*speed_range))
    return SpeedProfile((0.0, *map(float, times)), tuple(map(float, speeds)))


def _external_box(
    rng: np.random.Generator,
    x0: float,
    r: float,
    name: str,
    arm,
    speed_range: tuple[float, float] = EXTERNAL_SPEED_M_S,
) -> ObstacleSpec:
    """The external box: size and start drawn again while the start is within
    ``STATIC_ARM_CLEARANCE_M`` of the arm's home-pose boxes ``arm`` (an episode must not start in
    collision; the first draw, kept whenever it is clear, is what it always was)."""
    lower, upper = arm
    while True:
        sides = rng.uniform(*EXTERNAL_SIDE_M, size=3)
        start = (
            x0 + rng.uniform(*EXTERNAL_DX_M),
            r + rng.uniform(*EXTERNAL_DY_M),
            rng.uniform(*EXTERNAL_HEIGHT_M),
        )
        reach = sides / 2 + STATIC_ARM_CLEARANCE_M
        if not np.any(_overlap(np.asarray(start) - reach, np.asarray(start) + reach, lower, upper)):
            break
    profile = _external_profile(rng, speed_range)
    half_x, half_y, half_z = (float(v) for v in sides / 2)
    return ObstacleSpec("external", name, (half_x, half_y, half_z), start, 0.0, profile)


def _overlap(lower_a, upper_a, lower_b, upper_b) -> NDArray[np.bool_]:
    """Which of the boxes b ((n, 3) bounds) overlap box a ((3,) bounds)."""
    return np.all((np.asarray(lower_b) <= upper_a) & (np.asarray(upper_b) >= lower_a), axis=-1)


def _clutter_box_ok(
    lower: NDArray[np.float64], upper: NDArray[np.float64], sweeping: bool, r: float, placed: list, arm
) -> bool:
    """Condition 9's placement rules for a box of bounds (3,) + (3,), m (see the module docstring)."""
    arm_lower, arm_upper = arm
    grow = CLUTTER_ARM_CLEARANCE_M
    track_lower, track_upper = lower - grow, upper + grow
    if sweeping:  # its whole track along x
        track_lower[0], track_upper[0] = -math.inf, math.inf
    if np.any(_overlap(track_lower, track_upper, arm_lower, arm_upper)):
        return False
    half_path = BELT_WIDTH_M / 2 + CLUTTER_PATH_MARGIN_M
    path_lower = np.array([-math.inf, r - half_path, -math.inf])
    path_upper = np.array([math.inf, r + half_path, CLUTTER_PATH_HEIGHT_M])
    if np.any(_overlap(lower, upper, path_lower, path_upper)):
        return False
    gap = CLUTTER_BOX_CLEARANCE_M
    return not any(_overlap(lower - gap, upper + gap, lo, up) for lo, up in placed)


def _clutter(rng: np.random.Generator, r: float, arm) -> list[ObstacleSpec]:
    """Condition 9's boxes: static ones first, then the sweeping ones (as ``external``)."""
    count = int(rng.integers(CLUTTER_BOXES[0], CLUTTER_BOXES[1] + 1))
    n_static = int(rng.integers(1, count))
    placed: list[tuple[NDArray[np.float64], NDArray[np.float64]]] = []
    boxes = []
    for index in range(count):
        sweeping = index >= n_static
        for _ in range(10_000):
            half = rng.uniform(*CLUTTER_SIDE_M, size=3) / 2
            z_range = CLUTTER_SWEEP_Z_M if sweeping else CLUTTER_STATIC_Z_M
            centre = np.array(
                [rng.uniform(*CLUTTER_X_M), r + rng.uniform(*CLUTTER_DY_M), rng.uniform(*z_range)]
            )
            if _clutter_box_ok(centre - half, centre + half, sweeping, r, placed, arm):
                break
        else:  # pragma: no cover - the rules leave most of the region free
            raise RuntimeError("condition 9: could not place a clutter box")
        placed.append((centre - half, centre + half))
        kind, number = ("external", index - n_static) if sweeping else ("static", index)
        profile = _external_profile(rng, EXTERNAL_SPEED_M_S) if sweeping else None
        half_t = (float(half[0]), float(half[1]), float(half[2]))
        start = (float(centre[0]), float(centre[1]), float(centre[2]))
        boxes.append(ObstacleSpec(kind, f"{kind}_{number}", half_t, start, 0.0, profile))
    return boxes


def _wander_path(rng: np.random.Generator) -> WanderPath:
    """Condition 10's path (see the module docstring), resampled until it is in reach."""
    while True:
        azimuth = math.radians(rng.uniform(*WANDER_CENTRE_AZIMUTH_DEG))
        radius = rng.uniform(*WANDER_CENTRE_RADIUS_M)
        a, b = (float(v) for v in rng.uniform(*WANDER_AXES_M, size=2))
        budget = 0.5 * min(a, b)  # sum_k k |harmonic_k| stays below this: no cusps
        shares = rng.dirichlet([1.0, 1.0, 1.0])[:2]  # the third share is left unused
        harmonics = []
        for k, share in zip((2, 3), shares, strict=True):
            size, angle = share * budget / k, rng.uniform(0.0, 2.0 * math.pi)
            phases = rng.uniform(0.0, 2.0 * math.pi, size=2)
            harmonics.append(
                (k, size * math.cos(angle), float(phases[0]), size * math.sin(angle), float(phases[1]))
            )
        mean = rng.uniform(*WANDER_SPEED_MEAN_M_S)
        room = min(mean - WANDER_SPEED_M_S[0], WANDER_SPEED_M_S[1] - mean) * rng.uniform(0.3, 1.0)
        split = rng.uniform(0.2, 0.8)
        terms = tuple(
            (
                float(room * w),
                float(rng.uniform(*WANDER_SPEED_OMEGA_RAD_S)),
                float(rng.uniform(0, 2 * math.pi)),
            )
            for w in (split, 1.0 - split)
        )
        path = WanderPath(
            centre=(radius * math.cos(azimuth), radius * math.sin(azimuth)),
            axes=(a, b),
            harmonics=tuple(harmonics),
            rotation_rad=float(rng.uniform(-math.pi, math.pi)),
            theta0=float(rng.uniform(0.0, 2.0 * math.pi)),
            direction=float(rng.choice([-1.0, 1.0])),
            speed_mean=float(mean),
            speed_terms=terms,
            table_margin_m=WANDER_TABLE_MARGIN_M,
        )
        if _wander_in_reach(path):
            return path


def _wander_in_reach(path: WanderPath) -> bool:
    """Every curve point within WANDER_REACH_M of the base axis, the table clear of the base."""
    lower, upper = path.bounds()
    radii = np.linalg.norm(path.curve(np.linspace(0.0, 2.0 * math.pi, 721)), axis=-1)
    if radii.min() < WANDER_REACH_M[0] or radii.max() > WANDER_REACH_M[1]:
        return False
    (cx, cy), (hx, hy) = path.table()
    nearest = np.maximum(np.abs([cx, cy]) - np.array([hx, hy]), 0.0)  # origin to the rectangle
    return float(np.linalg.norm(nearest)) >= WANDER_TABLE_BASE_CLEARANCE_M


def _object_index(object_name: str) -> int:
    """The object's word in the episode seed: a shipped object's index (0-4), else 5 + crc32(name)."""
    if object_name in OBJECT_NAMES:
        return OBJECT_NAMES.index(object_name)
    return len(OBJECT_NAMES) + zlib.crc32(object_name.encode())


def make_episode(condition: int, object_name: str, seed: int, belt: BeltPose | None = None) -> EpisodeSpec:
    """The seeded episode ``seed`` of working condition ``condition`` (:data:`CONDITIONS`) for one
    object (a name of :func:`seqspa.object_registry.object_names`: shipped or registered).

    ``belt`` puts a linear condition's belt at a user's pose (:class:`~seqspa.sim.belt_pose.BeltPose`):
    the episode is drawn on the default belt (the same random numbers) and its target, belt boxes,
    external boxes' lines and static boxes are mapped with the belt; the static boxes' arm clearance
    is checked where the arm is. None (or the default pose): the default belt, exactly as before.

    Raises:
        ValueError: an unknown condition or object name (naming how to register an object), a
            negative seed, a belt pose for the circular or wander condition, or a belt pose through
            the robot's base or out of the arm's reach (naming the field).
    """
    if condition not in CONDITIONS:
        raise ValueError(f"condition must be one of {CONDITIONS}, got {condition!r}")
    if belt is not None and condition in (7, 10) and belt != BeltPose():
        raise ValueError(f"belt: condition {condition} ({CONDITION_NAMES[condition]}) has no linear belt")
    object_entry(object_name)  # an unknown name: ObjectRegistryError (a ValueError) saying how to register
    if int(seed) != seed or seed < 0:
        raise ValueError(f"seed must be a non-negative integer, got {seed!r}")
    rng = np.random.default_rng([_SEED_SALT, condition, _object_index(object_name), int(seed)])
    yaw = rng.uniform(-math.pi, math.pi)

    if condition == 7:
        r = rng.uniform(*CIRCULAR_RADIUS_M)
        speed = rng.uniform(*LINEAR_SPEED_M_S) * rng.choice([-1.0, 1.0])
        angle = rng.uniform(-math.pi, math.pi)
        return EpisodeSpec(
            condition=condition,
            object_name=object_name,
            seed=int(seed),
            path="circular",
            belt_radius_m=float(r),
            start_offset_m=0.0,
            start_angle_rad=float(angle),
            target_start=(float(r * math.cos(angle)), float(r * math.sin(angle))),
            target_yaw_rad=float(yaw),
            profile=SpeedProfile((0.0,), (float(speed),)),
            obstacles=(),
        )

    if condition == 10:
        return _wander_episode(rng, object_name, int(seed), float(yaw))

    r = rng.uniform(*LINEAR_RADIUS_M)
    pose = None
    if belt is not None and not belt.is_canonical(float(r)):
        pose = belt.resolved(float(r))
        pose.check(BELT_LENGTH_M, BELT_WIDTH_M)
    length = rng.uniform(*(FAST_START_M if condition == 8 else LINEAR_START_M))
    speed = rng.uniform(*(FAST_SPEED_M_S if condition == 8 else LINEAR_SPEED_M_S)) * rng.choice([-1.0, 1.0])
    x0 = -math.copysign(length, speed)
    target = (float(x0), float(r))
    times, speeds = [0.0], [float(speed)]
    if condition == 6:
        for _ in range(int(rng.integers(VARYING_CHANGES[0], VARYING_CHANGES[1] + 1))):
            times.append(times[-1] + float(rng.uniform(*VARYING_INTERVAL_S)))
            speeds.append(math.copysign(float(rng.uniform(*LINEAR_SPEED_M_S)), speed))

    obstacles: list[ObstacleSpec] = []
    arm = _home_boxes() if pose is None else canonical_bounds(*_home_boxes(), pose, float(r), upright=True)
    if condition == 2:
        obstacles += [_static_box(rng, region, r, f"static_{region}", arm) for region in range(3)]
    if condition in (5, 8):
        obstacles.append(_static_box(rng, int(rng.integers(0, 3)), r, "static_0", arm))
    if condition in (3, 5, 8):
        obstacles.append(_belt_box(rng, target, "belt_0"))
    if condition in (4, 5):
        obstacles.append(_external_box(rng, x0, r, "external_0", arm))
    if condition == 8:
        obstacles.append(_external_box(rng, x0, r, "external_0", arm, FAST_EXTERNAL_SPEED_M_S))
    if condition == 9:
        arm = (
            _home_boxes() if pose is None else canonical_bounds(*_home_boxes(), pose, float(r), upright=False)
        )
        obstacles += _clutter(rng, r, arm)
    spec = EpisodeSpec(
        condition=condition,
        object_name=object_name,
        seed=int(seed),
        path="linear",
        belt_radius_m=float(r),
        start_offset_m=float(length),
        start_angle_rad=0.0,
        target_start=target,
        target_yaw_rad=float(yaw),
        profile=SpeedProfile(tuple(times), tuple(speeds)),
        obstacles=tuple(obstacles),
    )
    return spec if pose is None else on_belt(spec, pose)


def _wander_episode(rng: np.random.Generator, object_name: str, seed: int, yaw: float) -> EpisodeSpec:
    """Condition 10's episode: the target at the start of a wander path, on its table."""
    path = _wander_path(rng)
    start = path.position(0.0)
    _, (hx, hy) = path.table()
    return EpisodeSpec(
        condition=10,
        object_name=object_name,
        seed=seed,
        path="wander",
        belt_radius_m=float(math.hypot(*path.centre)),
        start_offset_m=0.0,
        start_angle_rad=0.0,
        target_start=(float(start[0]), float(start[1])),
        target_yaw_rad=yaw,
        profile=SpeedProfile((0.0,), (path.speed_mean,)),
        obstacles=(),
        belt_width_m=2.0 * hy,
        belt_length_m=2.0 * hx,
        wander=path,
    )
