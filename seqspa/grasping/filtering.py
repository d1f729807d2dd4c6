"""Online collision filtering and ranking of pregrasps (METHOD.md section 5), called every replan.

:class:`PregraspFilter` is built once per object from its pregrasps. Everything that does not move
with the obstacles is precomputed: the collision boxes of the open gripper (palm and two fingers) and
of the wrist stand-in (0.09 x 0.09 x 0.20 m behind the flange) in each pregrasp's frame, and the
test against the target itself (coal: the gripper and wrist boxes against the object's hull or convex parts,
margin 0), which is the same in every target pose because the boxes move with the target. Per call,
steps 1-3 are one C++ call (``seqspa._core.PregraspBoxes``), then the ranking (numpy) and one IK call
per survivor.
:meth:`PregraspFilter.filter_and_rank` then, for a target pose T_WO:

1. places every pregrasp (and, with ``check_grasp_pose``, its grasp: the gripper must also fit at the
   end of the approach) on the target: T_WP = T_WO T_OP;
2. drops those with a box below the belt top (an analytic test on the box's lowest corner);
3. drops those whose boxes touch an obstacle OBB inflated by m_c = 0.01 m (its half extents grown by
   m_c, so the inflated obstacle is again a box): bounding spheres first, then the exact
   separating-axis test (15 axes) on the pairs that pass;
4. picks the symmetry variant (T_WP or T_WP S) nearer the current end-effector orientation and tests
   IK at the target's current pose (``Robot.ik_nearest``, the other variant if the first fails):
   unreachable ones are dropped (default; no-prediction modes) or penalised by w_IK;
5. ranks the rest by f (lower is better; ties broken by pregrasp index):

   f_k = |p_WP,k - p_EE| + rho_f theta_s(R_WP,k, R_EE) + w_s (1 - s_k) + w_z (1 + z_P,k . e_z)/2
         + w_IK 1[IK fails].
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from seqspa import _core
from seqspa.grasping.gripper import GripperModel, load_gripper
from seqspa.grasping.pregrasp import Pregrasp
from seqspa.objects import ObjectModel
from seqspa.se3 import SYMMETRY_POSE, rotation_about, symmetric_traces

REJECT_TARGET = "target"
REJECT_BELT = "belt"
REJECT_OBSTACLE = "obstacle"
REJECT_IK = "ik"


@dataclass(frozen=True)
class FilterSettings:
    """Collision filter and ranking metric f (METHOD.md section 5); defaults are the spec's."""

    obstacle_margin_m: float = 0.01  # m_c: obstacle OBBs are inflated by this, m
    belt_height_m: float | None = 0.0  # belt top surface z in the world, m; None: no belt test
    belt_margin_m: float = 0.0  # boxes must stay this far above the belt top, m
    check_grasp_pose: bool = True  # also test the open gripper at the grasp pose (end of the approach)
    include_wrist: bool = True  # test the wrist stand-in box behind the flange
    drop_unreachable: bool = True  # IK failure drops the pregrasp (else: the soft penalty w_ik)
    check_ik: bool = True  # run the IK test when a robot is given
    rho_f: float = 0.10  # weight of the orientation distance, m/rad
    w_success: float = 0.10  # weight of (1 - success rate), m
    w_approach: float = 0.05  # weight of the approach-from-below term, m
    w_ik: float = 0.5  # penalty of an IK failure (when not dropped), m

    def __post_init__(self) -> None:
        if self.obstacle_margin_m < 0.0 or self.belt_margin_m < 0.0:
            raise ValueError("FilterSettings: margins must be >= 0")


@dataclass(frozen=True)
class RankedPregrasp:
    """A pregrasp that passed the filter, placed on the target.

    Attributes:
        pregrasp: the object-frame pregrasp.
        T_WP: (4, 4) the pregrasp TCP pose in the world, the symmetry variant nearer the end effector.
        T_WG: (4, 4) the grasp TCP pose in the world (same variant).
        f: the ranking metric, m (lower is better).
        q: (6,) the IK solution nearest the seed (rad), or None when unreachable / not tested.
        flipped: whether T_WP is the S variant of T_WO T_OP.
    """

    pregrasp: Pregrasp
    T_WP: NDArray[np.float64]
    T_WG: NDArray[np.float64]
    f: float
    q: NDArray[np.float64] | None
    flipped: bool

    @property
    def index(self) -> int:
        """The pregrasp's index."""
        return self.pregrasp.index


@dataclass(frozen=True)
class RankResult:
    """The ranked survivors (best first) and why the others were dropped (index -> reason)."""

    ranked: tuple[RankedPregrasp, ...]
    rejected: dict[int, str]

    def __len__(self) -> int:
        return len(self.ranked)

    @property
    def indices(self) -> list[int]:
        """Pregrasp indices in rank order."""
        return [r.index for r in self.ranked]


def predicted_target_pose(motion, t: float, rotation: ArrayLike | None = None) -> NDArray[np.float64]:
    """T_WO (4, 4) at time t (s) from a :class:`seqspa.Motion` (positions only are predicted).

    The orientation is held (METHOD.md section 4, omega_O = 0): ``rotation`` (3, 3) when given, else
    the yaw of the latest observation when the motion carries yaw, else identity.
    """
    out = np.eye(4)
    out[:3, 3] = np.asarray(motion.position(float(t)), dtype=np.float64)
    if rotation is not None:
        out[:3, :3] = np.asarray(rotation, dtype=np.float64)
    elif motion.yaw_ref is not None:
        out[:3, :3] = rotation_about((0.0, 0.0, 1.0), float(motion.yaw_ref))
    return out


_NO_BOXES = (np.zeros((0, 3)), np.zeros((0, 3, 3)), np.zeros((0, 3)))  # centres, rotations, half extents


class PregraspFilter:
    """Filter and rank one object's pregrasps, fast enough for every replan.

    Args:
        pregrasps: the object's pregrasps (object frame).
        obj: the object; when given, pregrasps whose gripper or wrist touch it (its convex hull, or
            a concave object's convex parts) are dropped once, here.
        settings: filter and ranking settings.
        gripper: the gripper model (default the project's).
    """

    def __init__(
        self,
        pregrasps: Sequence[Pregrasp],
        obj: ObjectModel | None = None,
        settings: FilterSettings | None = None,
        gripper: GripperModel | None = None,
    ) -> None:
        self.settings = s = settings or FilterSettings()
        self.gripper = gripper = gripper or load_gripper()
        self.pregrasps = tuple(pregrasps)
        n = len(self.pregrasps)
        centers, halves = gripper.boxes(gripper.max_stroke_m, wrist=s.include_wrist)
        b = len(halves)
        self._T_OP = np.array([p.T_OP for p in self.pregrasps], dtype=np.float64).reshape(n, 4, 4)
        self._T_OG = np.array([p.T_OG for p in self.pregrasps], dtype=np.float64).reshape(n, 4, 4)
        stack = np.stack([self._T_OP, self._T_OG] if s.check_grasp_pose else [self._T_OP], axis=1)
        m = stack.shape[1]  # poses tested per pregrasp: the pregrasp (and the grasp)
        # Every box of every tested pose, flattened to N = n * m * b rows (pregrasp-major), in O.
        self._box_R_O = np.repeat(stack[:, :, :3, :3].reshape(n * m, 3, 3), b, axis=0)  # (N, 3, 3)
        self._box_c_O = (
            np.einsum("nmij,bj->nmbi", stack[:, :, :3, :3], centers) + stack[:, :, None, :3, 3]
        ).reshape(-1, 3)  # (N, 3)
        self._box_h = np.tile(halves, (n * m, 1))  # (N, 3)
        self._box_owner = np.repeat(np.arange(n), m * b)  # (N,) pregrasp of each box
        self._boxes = _core.PregraspBoxes(
            self._box_c_O, self._box_R_O, self._box_h, self._box_owner.tolist(), n
        )
        self._success = np.array([p.success_rate for p in self.pregrasps], dtype=np.float64)
        self._index = np.array([p.index for p in self.pregrasps], dtype=np.int64)
        self._target_clear = np.ones(n, dtype=bool)
        if obj is not None and n:
            self._target_clear = self._clear_of_object(obj)
        self._target_rejected = {
            int(self._index[i]): REJECT_TARGET for i in np.flatnonzero(~self._target_clear)
        }

    def _clear_of_object(self, obj: ObjectModel) -> NDArray[np.bool_]:
        """Which pregrasps keep every box off the object (its hull or convex parts; once, here)."""
        from seqspa.grasping.object_collider import ObjectCollider

        collider = ObjectCollider(obj)
        clear = np.ones(len(self.pregrasps), dtype=bool)
        for row in range(len(self._box_owner)):
            owner = self._box_owner[row]
            if clear[owner] and collider.box_touches(
                self._box_h[row], self._box_R_O[row], self._box_c_O[row]
            ):
                clear[owner] = False
        return clear

    def filter_and_rank(
        self,
        T_WO: ArrayLike,
        obstacles=None,
        ee_pose: ArrayLike | None = None,
        q_seed: ArrayLike | None = None,
        robot=None,
        support: ArrayLike | None = None,
    ) -> RankResult:
        """Place the pregrasps on the target, drop the colliding / unreachable ones, rank the rest.

        Args:
            T_WO: (4, 4) target pose in the world (e.g. :func:`predicted_target_pose`).
            obstacles: a :class:`seqspa.OrientedBoxes` (centres (n, 3) m, rotations (n, 3, 3), half
                extents (n, 3) m), or None.
            ee_pose: (4, 4) the current (or commanded) TCP pose; default: no distance terms.
            q_seed: (6,) joint values for ``ik_nearest``, rad (default the robot's home).
            robot: a :class:`seqspa.Robot` for the IK test; None skips it.
            support: (4, 4) the belt's top-plane frame in the world (z its normal, the top at its
                z = 0; a turned, raised or sloped belt: :meth:`seqspa.sim.belt_pose.BeltPose.frame`),
                replacing ``settings.belt_height_m``; None: the plane z = ``belt_height_m``.

        Returns:
            :class:`RankResult`, survivors sorted by f (ties: pregrasp index).

        Raises:
            ValueError: a pose that is not a finite 4x4 matrix, obstacle arrays of mismatched shapes.
        """
        s = self.settings
        T = np.asarray(T_WO, dtype=np.float64)
        if T.shape != (4, 4) or not math.isfinite(float(T.sum())):  # a sum is non-finite iff an entry is
            raise ValueError(f"T_WO must be a finite 4x4 pose, got shape {T.shape}")
        alive = self._target_clear.copy()
        rejected = dict(self._target_rejected)
        if obstacles is not None and len(obstacles.centers):
            o_c = np.asarray(obstacles.centers, dtype=np.float64).reshape(-1, 3)
            o_R = np.asarray(obstacles.rotations, dtype=np.float64).reshape(-1, 3, 3)
            o_h = np.asarray(obstacles.half_extents, dtype=np.float64).reshape(-1, 3) + s.obstacle_margin_m
            if not len(o_c) == len(o_R) == len(o_h):
                raise ValueError(
                    f"obstacles: {len(o_c)} centres, {len(o_R)} rotations, {len(o_h)} half extents"
                )
        else:
            o_c, o_R, o_h = _NO_BOXES
        belt_top = math.nan if s.belt_height_m is None else s.belt_height_m + s.belt_margin_m
        T_test = T
        if support is not None:  # test in the support's frame, where the belt's top is z = 0
            B = np.asarray(support, dtype=np.float64)
            if B.shape != (4, 4) or not np.isfinite(B).all():
                raise ValueError(f"support must be a finite 4x4 pose, got shape {B.shape}")
            R_B, p_B = B[:3, :3], B[:3, 3]
            T_test = np.eye(4)
            T_test[:3, :3], T_test[:3, 3] = R_B.T @ T[:3, :3], R_B.T @ (T[:3, 3] - p_B)
            o_c, o_R = (o_c - p_B) @ R_B, np.matmul(R_B.T, o_R)
            belt_top = math.nan if s.belt_height_m is None else s.belt_margin_m
        # the gripper boxes on the target against the belt's top and the inflated obstacles (C++)
        blocked = self._boxes.blocked(T_test, o_c, o_R, o_h, belt_top, alive.tolist())
        for i in np.flatnonzero(blocked):
            rejected[int(self._index[i])] = REJECT_BELT if blocked[i] == 1 else REJECT_OBSTACLE
        alive &= blocked == 0

        survivors = np.flatnonzero(alive)
        T_WP = np.matmul(T, self._T_OP[survivors])  # (k, 4, 4)
        T_WG = np.matmul(T, self._T_OG[survivors])
        f = s.w_success * (1.0 - self._success[survivors]) + s.w_approach * 0.5 * (1.0 + T_WP[:, 2, 2])
        flipped = np.zeros(len(survivors), dtype=bool)
        if ee_pose is not None:
            ee = np.asarray(ee_pose, dtype=np.float64)
            plain, flip = symmetric_traces(T_WP[:, :3, :3], ee[:3, :3])
            flipped = flip > plain
            angle = np.arccos(np.clip(0.5 * (np.maximum(plain, flip) - 1.0), -1.0, 1.0))
            f += np.linalg.norm(T_WP[:, :3, 3] - ee[:3, 3], axis=1) + s.rho_f * angle
            if flipped.any():  # S keeps z_G, so the approach term is unchanged
                T_WP[flipped] = T_WP[flipped] @ SYMMETRY_POSE
                T_WG[flipped] = T_WG[flipped] @ SYMMETRY_POSE
        solutions: list[NDArray[np.float64] | None] = [None] * len(survivors)
        if robot is not None and s.check_ik and len(survivors):
            seed = np.asarray(q_seed if q_seed is not None else _home_q(), dtype=np.float64)
            if seed.shape != (6,) or not np.isfinite(seed).all():
                raise ValueError(f"q_seed must be 6 finite joint values (rad), got {seed}")
            # The poses are finite (T_WO was checked) and the seed is checked once: skip the per-call
            # checks when the robot offers that, which halves the per-survivor cost of ik_nearest.
            ik = getattr(robot, "ik_nearest_checked_inputs", robot.ik_nearest)
            keep = np.ones(len(survivors), dtype=bool)
            for j in range(len(survivors)):
                q = ik(T_WP[j], seed)
                if q is None:  # the other symmetry variant may be reachable
                    other = T_WP[j] @ SYMMETRY_POSE
                    q = ik(other, seed)
                    if q is not None:
                        T_WP[j], T_WG[j] = other, T_WG[j] @ SYMMETRY_POSE
                        flipped[j] = not flipped[j]
                if q is None:
                    if s.drop_unreachable:
                        keep[j] = False
                        rejected[int(self._index[survivors[j]])] = REJECT_IK
                    else:
                        f[j] += s.w_ik
                solutions[j] = q
            if not keep.all():
                idx = np.flatnonzero(keep)
                survivors, T_WP, T_WG, f, flipped = survivors[idx], T_WP[idx], T_WG[idx], f[idx], flipped[idx]
                solutions = [solutions[j] for j in idx]
        order = np.lexsort((self._index[survivors], f))
        ranked = tuple(
            RankedPregrasp(
                pregrasp=self.pregrasps[survivors[j]],
                T_WP=T_WP[j],
                T_WG=T_WG[j],
                f=float(f[j]),
                q=solutions[j],
                flipped=bool(flipped[j]),
            )
            for j in order
        )
        return RankResult(ranked=ranked, rejected=rejected)


def _home_q() -> NDArray[np.float64]:
    return np.array([0.0, -math.pi / 2, math.pi / 2, -math.pi / 2, -math.pi / 2, 0.0])
