"""Which pairs of the robot's own collision geometries can touch: the self-collision pair set.

Derived once from the robot model (the URDF's collision geometry as Pinocchio/coal load it, fingers
locked as in :class:`seqspa.Robot`), never from a hand list. For two geometries, the joints that move
one relative to the other are the joints on the kinematic path between them (the symmetric difference
of their ancestor joints). A pair is **not** checked when

- **attached**: no joint moves one relative to the other (the gripper's palm and fingers on wrist 3);
- **adjacent**: one joint does (links on either side of a joint; the mechanism's own clearance,
  pybullet's parent-child exclusion generalised to links without geometry in between, as
  ``wrist_2_link`` / ``gripper_palm`` across ``tool0``);
- **never touching**: a certificate over the joint limits shows that their distance stays above
  :data:`CERTIFY_MARGIN_M` (plus the travel of a finger, which the simulator moves and the model
  locks). The distance of a pair is Lipschitz in the joints of its path: a change of joint k by
  ``dq`` moves any point of the far geometry by at most ``R_k |dq|`` (``R_k``: the chain length from
  joint k to that geometry's joint plus the geometry's reach about its joint origin; about the axis
  for the geometry's own joint). Seeded random configurations of the path's joints look for a touch
  first (:data:`SAMPLES`, coal's collision test with the margin); a pair with none goes to a branch
  and bound over the path's joint box (each revolute range capped at one turn): a cell of centre
  ``c`` and half widths ``w`` is cleared when coal's exact distance at ``c`` minus ``sum_k R_k w_k``
  exceeds the margin, else it is halved along its largest ``R_k w_k``. A pair that is neither
  cleared within :data:`MAX_CELLS` cells nor seen touching is checked (conservative).

For the UR5 + gripper (10 geometries, 45 pairs): 6 attached, 9 adjacent, 4 never touching (wrist 1
against wrist 3, the palm and both fingers, certified >= 5 mm), 26 checked.

Every other pair is checked, with its Lipschitz constants (:attr:`SelfCollisionPairs.lipschitz`),
which bound how fast its distance can change along a trajectory (the verifier's carried bound).
"""

from __future__ import annotations

import hashlib
import heapq
import json
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

__all__ = [
    "CERTIFY_MARGIN_M",
    "MAX_CELLS",
    "SAMPLES",
    "SelfCollisionPairs",
    "cached_pair_names",
    "certified_pair_names",
    "self_collision_pairs",
]

CERTIFY_MARGIN_M = 0.005  # a pair is "never touching" only if it provably keeps this distance, m
SAMPLES = 200  # seeded random configurations tried per pair before the certificate
SEED = 0  # seed of those configurations
MAX_CELLS = 10000  # branch-and-bound cells per pair before giving up (the pair is then checked)
VERSION = 1  # of the computation below (part of the file cache's key)


@dataclass(frozen=True)
class SelfCollisionPairs:
    """The self-collision pairs of one robot model (see the module docstring).

    Attributes:
        pairs: checked geometry index pairs (i, j), i < j, into the checker's geometry list.
        bodies: their link names, as pairs.
        lipschitz: (n_pairs, n_joints) bound on the change of each pair's distance per rad of each
            joint, m/rad (0 for the joints off the pair's path).
        reach_m: (n_geometry,) largest distance of each geometry's points from its own frame origin, m.
        excluded: every unchecked pair of link names -> "attached", "adjacent" or
            "never_touching (>= D m)" with D the certified lower bound.
    """

    pairs: tuple[tuple[int, int], ...]
    bodies: tuple[tuple[str, str], ...]
    lipschitz: NDArray[np.float64]
    reach_m: NDArray[np.float64]
    excluded: dict[tuple[str, str], str]

    def __len__(self) -> int:
        return len(self.pairs)


_CACHE: dict[tuple[str, float], SelfCollisionPairs] = {}


def self_collision_pairs(checker) -> SelfCollisionPairs:
    """The pair set of an :class:`~seqspa.collision_check.ExactCollisionChecker`'s robot.

    Computed once per URDF and finger opening (about 6 s of CPU for the UR5) and kept in a JSON file
    next to the composed URDF, keyed by the URDF's text and this module's constants."""
    key = (str(checker.urdf_path), float(checker.finger_opening_m))
    if key not in _CACHE:
        path = _cache_file(checker)
        pairs = _read(path, checker.bodies)
        if pairs is None:
            pairs = _compute(checker)
            _write(path, pairs, checker.bodies)
        _CACHE[key] = pairs
    return _CACHE[key]


def certified_pair_names(robot) -> tuple[tuple[str, str], ...]:
    """The checked pairs' link names for a robot's ``urdf_path`` and ``spec`` (the list the C++ model
    takes): from the file cache (:func:`cached_pair_names`), else computed (:func:`self_collision_pairs`)."""
    names = cached_pair_names(robot)
    if names is None:
        from seqspa.collision_check import ExactCollisionChecker

        names = _unique(self_collision_pairs(ExactCollisionChecker(robot)).bodies)
    return names


def cached_pair_names(robot) -> tuple[tuple[str, str], ...] | None:
    """The checked pairs' link names from the file cache, without loading a model; None if not cached."""
    try:
        record = json.loads(_cache_path(robot.urdf_path, robot.spec.finger_opening_m).read_text())
        return _unique((str(a), str(b)) for a, b in record["bodies"])
    except (OSError, ValueError, KeyError, TypeError):
        return None


def _unique(names) -> tuple[tuple[str, str], ...]:
    return tuple(dict.fromkeys(names))  # (a link with several geometries appears once per pair)


def _cache_file(checker) -> Path:
    return _cache_path(checker.urdf_path, checker.finger_opening_m)


def _cache_path(urdf_path, finger_opening_m: float) -> Path:
    urdf = Path(urdf_path)
    constants = (float(finger_opening_m), CERTIFY_MARGIN_M, SAMPLES, SEED, MAX_CELLS, VERSION)
    digest = hashlib.sha256((urdf.read_text() + repr(constants)).encode()).hexdigest()[:16]
    return urdf.with_name(f"{urdf.stem}.self-collision-{digest}.json")


def _read(path: Path, bodies: tuple[str, ...]) -> SelfCollisionPairs | None:
    try:
        record = json.loads(path.read_text())
        if tuple(record["geometry_bodies"]) != bodies:
            return None
        return SelfCollisionPairs(
            pairs=tuple((int(i), int(j)) for i, j in record["pairs"]),
            bodies=tuple((str(a), str(b)) for a, b in record["bodies"]),
            lipschitz=np.array(record["lipschitz"], dtype=np.float64).reshape(len(record["pairs"]), -1),
            reach_m=np.array(record["reach_m"], dtype=np.float64),
            excluded={(str(a), str(b)): str(why) for a, b, why in record["excluded"]},
        )
    except (OSError, ValueError, KeyError, TypeError):
        return None


def _write(path: Path, pairs: SelfCollisionPairs, bodies: tuple[str, ...]) -> None:
    record = {
        "geometry_bodies": list(bodies),
        "pairs": [list(p) for p in pairs.pairs],
        "bodies": [list(b) for b in pairs.bodies],
        "lipschitz": pairs.lipschitz.tolist(),
        "reach_m": pairs.reach_m.tolist(),
        "excluded": [[a, b, why] for (a, b), why in pairs.excluded.items()],
    }
    try:
        tmp = path.with_suffix(f".{os.getpid()}.tmp")
        tmp.write_text(json.dumps(record))
        tmp.replace(path)
    except OSError:  # an unwritable cache folder: compute again next time
        pass


def _geometry_points(obj) -> NDArray[np.float64]:
    """Points (n, 3) whose convex hull holds a coal geometry, in the geometry's frame, m."""
    geometry = obj.geometry
    if hasattr(geometry, "halfSide"):
        half = np.asarray(geometry.halfSide)
        corners = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)])
        return corners * half
    vertices = np.asarray(geometry.vertices())
    if vertices.ndim != 2 or vertices.shape[1] != 3:
        raise ValueError(f"seqspa: cannot bound the collision geometry {obj.name!r} for self-collision")
    return vertices


def _axis_reach(model, joint: int, points: NDArray[np.float64], fallback: float) -> float:
    """Largest distance (m) of points (n, 3) in a joint's frame from its rotation axis (``fallback``
    for a joint that is not a revolute joint about a frame axis)."""
    axes = {"JointModelRX": 0, "JointModelRY": 1, "JointModelRZ": 2}
    if joint == 0 or model.joints[joint].shortname() not in axes:
        return fallback
    off_axis = np.delete(points, axes[model.joints[joint].shortname()], axis=1)
    return float(np.max(np.linalg.norm(off_axis, axis=1)))


def _ancestors(model, joint: int) -> list[int]:
    out = []
    while joint != 0:
        out.append(joint)
        joint = model.parents[joint]
    return out


def _compute(checker) -> SelfCollisionPairs:
    model, objects = checker.model, checker.geometry.geometryObjects
    n = len(objects)
    points = [_geometry_points(obj) for obj in objects]
    reach = np.array([float(np.max(np.linalg.norm(pts, axis=1))) for pts in points])
    # reach about the geometry's joint origin (points placed in the joint frame)
    in_joint = [
        pts @ obj.placement.rotation.T + obj.placement.translation
        for pts, obj in zip(points, objects, strict=True)
    ]
    joint_reach = np.array([float(np.max(np.linalg.norm(pts, axis=1))) for pts in in_joint])
    # about the geometry's own joint axis (that joint turns it in place)
    axis_reach = np.array(
        [
            _axis_reach(model, obj.parentJoint, pts, reach_)
            for obj, pts, reach_ in zip(objects, in_joint, joint_reach, strict=True)
        ]
    )
    link_length = np.array(
        [np.linalg.norm(model.jointPlacements[k].translation) for k in range(model.njoints)]
    )
    play = checker.finger_play_m
    pairs, bodies, lipschitz = [], [], []
    excluded: dict[tuple[str, str], str] = {}
    for i in range(n):
        for j in range(i + 1, n):
            names = (checker.bodies[i], checker.bodies[j])
            up_i = _ancestors(model, objects[i].parentJoint)
            up_j = _ancestors(model, objects[j].parentJoint)
            path = sorted(set(up_i) ^ set(up_j))
            if len(path) == 0:
                excluded[names] = "attached"
                continue
            if len(path) == 1:
                excluded[names] = "adjacent"
                continue
            rates = np.zeros(model.nq)
            for k in path:
                # the joint moves the geometry on whose side of the common ancestor it lies
                side, tip = (up_j, j) if k in up_j else (up_i, i)
                chain = [m for m in side if m > k]
                tip_reach = axis_reach[tip] if k == objects[tip].parentJoint else joint_reach[tip]
                rates[model.joints[k].idx_q] = float(np.sum(link_length[chain]) + tip_reach)
            margin = CERTIFY_MARGIN_M + play[i] + play[j]
            bound = _certify(checker, i, j, path, rates, margin)
            if bound is not None:
                excluded[names] = f"never_touching (>= {bound:.4f} m)"
                continue
            pairs.append((i, j))
            bodies.append(names)
            lipschitz.append(rates)
    return SelfCollisionPairs(
        tuple(pairs), tuple(bodies), np.array(lipschitz).reshape(len(pairs), model.nq), reach, excluded
    )


def _certify(checker, i: int, j: int, path: list[int], rates, margin: float) -> float | None:
    """A certified lower bound (m) of the pair's distance over the joint limits if it exceeds
    ``margin``, else None (a configuration closer than the margin was found, or the budget ran out)."""
    model = checker.model
    index = [model.joints[k].idx_q for k in path]
    lower = model.lowerPositionLimit[index]
    width = np.minimum(model.upperPositionLimit[index] - lower, 2.0 * np.pi)
    rate = rates[index]
    q = np.zeros(model.nq)

    def touches(q_path: NDArray[np.float64]) -> bool:
        q[index] = q_path
        checker.update(q)
        return checker.pair_collides(i, j, margin)[0]

    def distance(q_path: NDArray[np.float64]) -> float | None:
        q[index] = q_path
        checker.update(q)
        d = checker.pair_distance(i, j)
        return None if d <= margin else d

    rng = np.random.default_rng(SEED)
    if any(touches(q_path) for q_path in lower + width * rng.random((SAMPLES, len(index)))):
        return None
    centre, half = lower + width / 2, width / 2
    d = distance(centre)
    if d is None:
        return None
    cells = [(d - float(rate @ half), 0, centre, half)]
    counter = 1
    while cells:
        bound, _, centre, half = heapq.heappop(cells)
        if bound > margin:  # the lowest cell is cleared: so are all the others
            return bound
        if counter >= MAX_CELLS:
            return None
        axis = int(np.argmax(rate * half))
        half = half.copy()
        half[axis] /= 2
        for sign in (-1.0, 1.0):
            child = centre.copy()
            child[axis] += sign * half[axis]
            d = distance(child)
            counter += 1
            if d is None:
                return None
            heapq.heappush(cells, (d - float(rate @ half), counter, child, half))
    return None  # not reached: a cell is popped until one clears or the budget ends
