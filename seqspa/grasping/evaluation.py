"""Physics evaluation of grasp candidates in pybullet (METHOD.md section 2.3).

A free-floating gripper (the project's URDF) is driven by a fixed constraint, as in Akinola et al.'s
``collect_good_grasps.py``; the two prismatic fingers are position-controlled with the URDF's force
limit (100 N) and speed. The object stands upright on a plane; its collision shape is its convex hull
(a concave object: its convex parts, so a rim or a handle can be held),
its mass and inertia those of the :class:`~seqspa.objects.ObjectModel`. Friction holds the
object: nothing glues it to the gripper.

Each trial, with fresh noise (defaults METHOD.md section 2.3): object position U[-5, 5] mm in x, y
and yaw U[-5, 5] deg; gripper position N(0, (2 mm)^2) per axis and an axis-angle rotation N(0, (2
deg)^2) per axis; object mass x U[0.8, 1.2]; lateral friction of the object and of the pads each
U[0.7, 1.0] (pybullet multiplies the two). Then: the gripper opens at the pregrasp (5 cm back along
-z_G), moves straight to the grasp in 0.5 s, closes, holds 0.3 s, lifts 0.2 m in 1 s, shakes +0.1 m /
-0.1 m (0.25 s each). Success: the object ends >= 0.15 m above its start and both pads touch it.

Every trial draws its noise from a generator seeded by (seed, candidate index) and starts from the
same saved world (``saveState`` / ``restoreState``: contact caches too), so results do not depend on
how candidates are spread over worker processes, nor on their order.
"""

from __future__ import annotations

import math
import tempfile
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from multiprocessing import get_context
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from seqspa.grasping.gripper import GripperModel, load_gripper
from seqspa.objects import ObjectModel
from seqspa.se3 import matrix_from_xyzw, quaternion_xyzw, rotation_about, rotvec_to_matrix
from seqspa.sim.pybullet_utils import PybulletSession


@dataclass(frozen=True)
class EvaluationSettings:
    """The lift test (METHOD.md section 2.3). Defaults: the spec's values."""

    n_trials: int = 20  # noisy lifts per candidate
    min_success: float = 0.5  # candidates below this success rate are dropped (early stop)
    early_stop: bool = True  # stop a candidate once it can no longer reach min_success
    time_step_s: float = 1.0 / 240.0  # physics step, s
    solver_iterations: int = 20  # pybullet constraint-solver iterations per step
    settle_s: float = 0.1  # object settles on the plane before the approach, s
    backoff_m: float = 0.05  # d_pre: the approach starts this far back along -z_G, m
    approach_s: float = 0.5  # straight approach to the grasp, s
    close_s: float = 0.35  # finger closing (full stroke at 0.15 m/s takes 0.28 s), s
    hold_s: float = 0.3  # wait after closing, s
    lift_m: float = 0.2  # lift height, m
    lift_s: float = 1.0  # lift duration, s
    shake_m: float = 0.1  # shake amplitude (up, then down), m
    shake_s: float = 0.25  # duration of each shake stroke, s
    success_drop_m: float = 0.05  # success: final height >= start + lift_m - this, m
    gripper_max_force_n: float = 500.0  # force limit of the constraint that drives the floating gripper, N
    object_position_noise_m: float = 0.005  # half range of the uniform x, y object noise, m
    object_yaw_noise_rad: float = math.radians(5.0)  # half range of the uniform yaw noise, rad
    gripper_position_noise_m: float = 0.002  # std of the gripper position noise per axis, m
    gripper_rotation_noise_rad: float = math.radians(2.0)  # std of the axis-angle noise per axis, rad
    mass_scale_range: tuple[float, float] = (0.8, 1.2)  # object mass multiplier, uniform
    friction_range: tuple[float, float] = (0.7, 1.0)  # lateral friction of object and pads, uniform
    plane_friction: float = 0.5  # lateral friction of the support plane

    def __post_init__(self) -> None:
        if self.n_trials < 1:
            raise ValueError(f"EvaluationSettings.n_trials must be >= 1, got {self.n_trials}")
        if not 0.0 < self.time_step_s <= 1.0 / 240.0:
            raise ValueError(
                f"EvaluationSettings.time_step_s must be in (0, 1/240] s, got {self.time_step_s}"
            )


def _min_jerk(tau: float) -> float:
    tau = min(max(tau, 0.0), 1.0)
    return tau**3 * (10.0 - 15.0 * tau + 6.0 * tau**2)


class GraspEvaluator(PybulletSession):
    """A pybullet world (own DIRECT client) with the floating gripper and one object.

    Args:
        obj: the object (convex hull collision, its mass and inertia).
        settings: the lift test.
        gripper: the gripper model (default the project's).

    Use as a context manager, or call :meth:`close`.
    """

    def __init__(
        self,
        obj: ObjectModel,
        settings: EvaluationSettings | None = None,
        gripper: GripperModel | None = None,
    ) -> None:
        from seqspa.sim.pybullet_utils import connect_direct, import_pybullet, joint_indices, silenced_output

        self.obj = obj
        self.settings = settings or EvaluationSettings()
        self.gripper = gripper or load_gripper()
        self._p = p = import_pybullet()
        self._client = c = connect_direct()
        s = self.settings
        p.setGravity(0.0, 0.0, -9.81, physicsClientId=c)
        p.setTimeStep(s.time_step_s, physicsClientId=c)
        p.setPhysicsEngineParameter(
            numSolverIterations=s.solver_iterations, deterministicOverlappingPairs=1, physicsClientId=c
        )
        plane_shape = p.createCollisionShape(p.GEOM_PLANE, physicsClientId=c)
        self._plane = p.createMultiBody(0.0, plane_shape, physicsClientId=c)
        p.changeDynamics(self._plane, -1, lateralFriction=s.plane_friction, physicsClientId=c)

        # Object: hull vertices in the principal inertia frame, so the body frame is the inertial one.
        eigenvalues, axes = np.linalg.eigh(obj.inertia)
        if np.linalg.det(axes) < 0:
            axes[:, 2] *= -1.0
        self._principal = np.eye(4)
        self._principal[:3, :3] = axes
        self._principal[:3, 3] = obj.center_of_mass
        shape = self._object_shape(axes)
        self._object = p.createMultiBody(obj.mass_kg, shape, basePosition=(0.0, 0.0, 1.0), physicsClientId=c)
        self._inertia_diagonal = np.maximum(eigenvalues, 1e-9)
        p.changeDynamics(
            self._object, -1, localInertiaDiagonal=self._inertia_diagonal.tolist(), physicsClientId=c
        )

        with silenced_output():
            self._body = p.loadURDF(str(self.gripper.urdf_path), (0.0, 0.0, 1.0), physicsClientId=c)
        joints = joint_indices(self._body, c)
        self._fingers = tuple(joints[name] for name in self.gripper.finger_joints)
        self._com_in_palm = np.asarray(p.getDynamicsInfo(self._body, -1, physicsClientId=c)[3])
        tcp_in_com = self.gripper.tcp_in_palm - self._com_in_palm
        self._constraint = p.createConstraint(
            self._body,
            -1,
            -1,
            -1,
            p.JOINT_FIXED,
            (0.0, 0.0, 0.0),
            tcp_in_com.tolist(),
            (0.0, 0.0, 1.0),
            physicsClientId=c,
        )
        # Every trial starts from this saved world (contact caches and solver warm starts included), so
        # a trial's outcome depends on its noise only, not on the trials this process ran before.
        self._start_state = p.saveState(physicsClientId=c)

    def _object_shape(self, axes: NDArray[np.float64]) -> int:
        """The object's collision shape in its principal inertia frame: its hull, or (concave) its convex
        parts, which pybullet loads from one OBJ file as a compound of hulls."""
        p, c, obj = self._p, self._client, self.obj
        if not obj.collision_parts:
            local = (obj.hull_vertices - obj.center_of_mass) @ axes
            return p.createCollisionShape(p.GEOM_MESH, vertices=local.tolist(), physicsClientId=c)
        from seqspa.decomposition import write_parts

        parts = [((v - obj.center_of_mass) @ axes, f) for v, f in obj.collision_parts]
        with tempfile.TemporaryDirectory(prefix="seqspa-lift-") as folder:
            path = write_parts(parts, Path(folder) / f"{obj.name}.collision.obj")
            return p.createCollisionShape(p.GEOM_MESH, fileName=str(path), physicsClientId=c)

    # -- one trial -------------------------------------------------------------------------------
    def _drive(self, position: NDArray[np.float64], quat: tuple[float, ...]) -> None:
        self._p.changeConstraint(
            self._constraint,
            position.tolist(),
            quat,
            maxForce=self.settings.gripper_max_force_n,
            physicsClientId=self._client,
        )

    def _steps(self, duration_s: float) -> int:
        return max(1, int(round(duration_s / self.settings.time_step_s)))

    def _move(self, start: NDArray[np.float64], end: NDArray[np.float64], duration_s: float, quat) -> None:
        p, c = self._p, self._client
        n = self._steps(duration_s)
        for k in range(1, n + 1):
            self._drive(start + (end - start) * _min_jerk(k / n), quat)
            p.stepSimulation(physicsClientId=c)

    def _hold(self, duration_s: float) -> None:
        p, c = self._p, self._client
        for _ in range(self._steps(duration_s)):
            p.stepSimulation(physicsClientId=c)

    def _object_height(self) -> float:
        return float(self._p.getBasePositionAndOrientation(self._object, physicsClientId=self._client)[0][2])

    def object_pose(self) -> NDArray[np.float64]:
        """The object's current pose T_WO (4, 4) in the evaluation world."""
        position, quat = self._p.getBasePositionAndOrientation(self._object, physicsClientId=self._client)
        body = np.eye(4)
        body[:3, :3] = matrix_from_xyzw(quat)
        body[:3, 3] = position
        return body @ np.linalg.inv(self._principal)

    def trial(self, T_OG: NDArray[np.float64], rng: np.random.Generator) -> bool:
        """One noisy grasp-and-lift of the grasp T_OG (4, 4, object frame); True on success."""
        p, c, s, gripper = self._p, self._client, self.settings, self.gripper
        # Noise.
        offset = rng.uniform(-1.0, 1.0, 2) * s.object_position_noise_m
        yaw = rng.uniform(-1.0, 1.0) * s.object_yaw_noise_rad
        grip_dp = rng.normal(0.0, s.gripper_position_noise_m, 3)
        grip_dr = rng.normal(0.0, s.gripper_rotation_noise_rad, 3)
        mass_scale = rng.uniform(*s.mass_scale_range)
        mu_object, mu_pads = rng.uniform(*s.friction_range, size=2)
        p.restoreState(self._start_state, physicsClientId=c)

        nominal = np.eye(4)
        nominal[2, 3] = -self.obj.bottom_z  # upright on the plane z = 0
        actual = nominal.copy()
        actual[:3, :3] = rotation_about((0.0, 0.0, 1.0), yaw)
        actual[:2, 3] += offset
        body = actual @ self._principal
        p.resetBasePositionAndOrientation(
            self._object, body[:3, 3].tolist(), quaternion_xyzw(body[:3, :3]), physicsClientId=c
        )
        p.resetBaseVelocity(self._object, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), physicsClientId=c)
        p.changeDynamics(
            self._object,
            -1,
            mass=self.obj.mass_kg * mass_scale,
            lateralFriction=float(mu_object),
            localInertiaDiagonal=(self._inertia_diagonal * mass_scale).tolist(),
            physicsClientId=c,
        )
        for finger in self._fingers:
            p.changeDynamics(self._body, finger, lateralFriction=float(mu_pads), physicsClientId=c)

        grasp = nominal @ T_OG
        rotation = rotvec_to_matrix(grip_dr) @ grasp[:3, :3]
        quat = quaternion_xyzw(rotation)
        target = grasp[:3, 3] + grip_dp
        pre = target - s.backoff_m * rotation[:, 2]
        palm_com = pre + rotation @ (self._com_in_palm - gripper.tcp_in_palm)
        p.resetBasePositionAndOrientation(self._body, palm_com.tolist(), quat, physicsClientId=c)
        p.resetBaseVelocity(self._body, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), physicsClientId=c)
        for finger in self._fingers:
            p.resetJointState(self._body, finger, gripper.max_stroke_m, 0.0, physicsClientId=c)
            p.setJointMotorControl2(
                self._body,
                finger,
                p.POSITION_CONTROL,
                targetPosition=gripper.max_stroke_m,
                force=gripper.finger_force_n,
                maxVelocity=gripper.finger_speed_m_s,
                physicsClientId=c,
            )
        self._drive(pre, quat)

        self._hold(s.settle_s)
        z0 = self._object_height()
        self._move(pre, target, s.approach_s, quat)
        for finger in self._fingers:
            p.setJointMotorControl2(
                self._body,
                finger,
                p.POSITION_CONTROL,
                targetPosition=0.0,
                force=gripper.finger_force_n,
                maxVelocity=gripper.finger_speed_m_s,
                physicsClientId=c,
            )
        self._hold(s.close_s + s.hold_s)
        strokes = [p.getJointState(self._body, f, physicsClientId=c)[0] for f in self._fingers]
        if sum(strokes) < 1e-3:  # closed on nothing
            return False
        up = target + np.array([0.0, 0.0, s.lift_m])
        self._move(target, up, s.lift_s, quat)
        threshold = z0 + s.lift_m - s.success_drop_m
        if self._object_height() < threshold:
            return False
        if s.shake_m > 0.0:
            high = up + np.array([0.0, 0.0, s.shake_m])
            self._move(up, high, s.shake_s, quat)
            self._move(high, up, s.shake_s, quat)
        if self._object_height() < threshold:
            return False
        return all(
            len(p.getContactPoints(self._body, self._object, f, -1, physicsClientId=c)) > 0
            for f in self._fingers
        )

    def evaluate(
        self, T_OG: NDArray[np.float64], seed: int, index: int, n_trials: int | None = None
    ) -> tuple[int, int]:
        """Run the noisy trials of one grasp; noise seeded by (seed, index).

        Returns:
            (successes, trials run). With ``early_stop``, trials stop once the success rate can no
            longer reach ``min_success``.
        """
        s = self.settings
        n = s.n_trials if n_trials is None else n_trials
        rng = np.random.default_rng(np.random.SeedSequence(entropy=int(seed), spawn_key=(int(index),)))
        max_failures = math.floor(n * (1.0 - s.min_success) + 1e-9)
        successes = failures = 0
        for _ in range(n):
            if self.trial(T_OG, rng):
                successes += 1
            else:
                failures += 1
                if s.early_stop and failures > max_failures:
                    break
        return successes, successes + failures


# -- process pool -------------------------------------------------------------------------------
_WORKER: GraspEvaluator | None = None


def _worker_init(obj: ObjectModel, settings: EvaluationSettings, urdf_path: str) -> None:
    global _WORKER
    _WORKER = GraspEvaluator(obj, settings, load_gripper(urdf_path))


def _worker_run(job: tuple[NDArray[np.float64], NDArray[np.int64], int, int | None]) -> NDArray[np.int64]:
    poses, indices, seed, n_trials = job
    assert _WORKER is not None
    return np.array(
        [_WORKER.evaluate(T, seed, int(i), n_trials) for T, i in zip(poses, indices, strict=True)],
        dtype=np.int64,
    ).reshape(-1, 2)


def evaluate_grasps(
    obj: ObjectModel,
    T_OG: NDArray[np.float64],
    indices: Sequence[int] | NDArray[np.int64],
    seed: int,
    settings: EvaluationSettings | None = None,
    workers: int = 1,
    chunk_size: int = 8,
    gripper: GripperModel | None = None,
    on_chunk: Callable[[NDArray[np.int64], NDArray[np.int64]], None] | None = None,
    n_trials: int | None = None,
) -> NDArray[np.int64]:
    """Evaluate grasps (n, 4, 4) in physics, over ``workers`` processes.

    Args:
        obj: the object.
        T_OG: (n, 4, 4) grasp poses in O.
        indices: (n,) candidate indices: with ``seed`` they seed each grasp's noise.
        seed: noise seed.
        settings: the lift test.
        workers: processes (1: in this process).
        chunk_size: grasps per job.
        gripper: the gripper model.
        on_chunk: called as ``on_chunk(indices, results)`` after each finished chunk (progress,
            checkpoints), in the calling process.
        n_trials: override ``settings.n_trials``.

    Returns:
        (n, 2) int array: successes and trials run per grasp, in input order.
    """
    settings = settings or EvaluationSettings()
    gripper = gripper or load_gripper()
    poses = np.asarray(T_OG, dtype=np.float64).reshape(-1, 4, 4)
    index = np.asarray(indices, dtype=np.int64).reshape(-1)
    if len(index) != len(poses):
        raise ValueError(f"indices ({len(index)}) and T_OG ({len(poses)}) differ in length")
    out = np.zeros((len(poses), 2), dtype=np.int64)
    starts = range(0, len(poses), max(1, chunk_size))
    if workers <= 1 or len(poses) <= chunk_size:
        with GraspEvaluator(obj, settings, gripper) as evaluator:
            for start in starts:
                sl = slice(start, start + chunk_size)
                out[sl] = [
                    evaluator.evaluate(T, seed, int(i), n_trials)
                    for T, i in zip(poses[sl], index[sl], strict=True)
                ]
                if on_chunk is not None:
                    on_chunk(index[sl], out[sl])
        return out
    context = get_context("spawn")  # pybullet clients must not be forked
    with ProcessPoolExecutor(
        max_workers=workers,
        mp_context=context,
        initializer=_worker_init,
        initargs=(obj, settings, str(gripper.urdf_path)),
    ) as pool:
        futures = {}
        for start in starts:
            sl = slice(start, start + chunk_size)
            futures[pool.submit(_worker_run, (poses[sl], index[sl], seed, n_trials))] = sl
        from concurrent.futures import as_completed

        for future in as_completed(futures):
            sl = futures[future]
            out[sl] = future.result()
            if on_chunk is not None:
                on_chunk(index[sl], out[sl])
    return out
