"""The pybullet world of one episode: UR5 + gripper, conveyor, target object and obstacles.

Built from an :class:`~seqspa.sim.conditions.EpisodeSpec` (METHOD.md 12.1). World frame = UR5
``base_link`` (z up), belt top at z = 0 (a linear belt at a user's pose:
:attr:`~seqspa.sim.conditions.EpisodeSpec.belt`, its top plane there), SI units; poses are 4x4
matrices.

- **Conveyor**: a heavy dynamic slab (linear: 2.0 x 0.30 m along x at y = r, or at the belt's pose;
  circular: a ring of box segments about the base z axis, centre radius r, width 0.30 m; wander: a
  table under the wander path, :meth:`~seqspa.sim.wander.WanderPath.table`). Before every physics
  step it is put back at its pose and given its surface velocity (linear: v along the belt's
  direction, (v, 0, 0) by default; circular: angular rate v / r about z; wander: the path's
  velocity), so it moves bodies resting on it **by friction** only; bodies are never teleported.
- **Target**: the object's URDF (:func:`seqspa.object_registry.object_urdf`: ``assets/objects`` for
  the shipped ones; convex hull collision), resting upright, started at the belt's velocity, with the
  registered friction (default ``WorldSettings.object_friction``).
- **Obstacles**: static boxes (fixed), belt boxes (dynamic, carried by the belt like the target) and
  external boxes (kinematic: placed on their piecewise-constant path before every physics step; they
  collide with the robot only, so they never shove the bodies on the belt: our choice).
- **Robot**: joint position motors (with optional velocity feed-forward) with the UR5's
  torque limits; the fingers are position-controlled prismatic joints with a 100 N force limit, and a
  grasp holds by finger friction alone.
- Physics at 240 Hz (``WorldSettings.time_step_s``). :meth:`World.step` advances whole physics steps.

Self-contacts of the arm are found on the exact meshes of the checked pairs
(:mod:`seqspa.sim.self_contact`; pybullet's own self-collision works on convex hulls that reach
past the UR5's concave links). Robot-obstacle and robot-self contacts are recorded at every physics
step (:attr:`World.contact_log`), so brief
touches inside a long :meth:`World.step` are not missed. True poses are for the harness's success checks
only; the planner must use :mod:`seqspa.sim.observations`.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike, NDArray

from seqspa.object_registry import object_entry, object_model, object_urdf
from seqspa.robot import HOME_Q, Robot
from seqspa.se3 import quaternion_xyzw, rot_y, rot_z
from seqspa.sim.conditions import EpisodeSpec, ObstacleSpec
from seqspa.sim.conveyor import build_conveyor
from seqspa.sim.observations import BodyState, Camera
from seqspa.sim.pybullet_utils import (
    PybulletSession,
    connect_direct,
    import_pybullet,
    joint_indices,
    silenced_output,
)
from seqspa.sim.self_contact import SelfContactMonitor

if TYPE_CHECKING:
    from seqspa.sim.depth_observations import DepthObservations

log = logging.getLogger("seqspa")

FINGERS_LOCKED_M = 1e-4  # an opening this near the model's locked one counts as locked, m


@dataclass(frozen=True)
class WorldSettings:
    """Physics and model parameters of the world."""

    time_step_s: float = 1.0 / 240.0  # physics step, s
    solver_iterations: int = 50  # pybullet constraint-solver iterations per step
    gravity_m_s2: float = 9.81  # gravity, m/s^2
    belt_mass_kg: float = 200.0  # conveyor slab mass (it is reset every step; heavy = stiff), kg
    belt_friction: float = 0.9  # lateral friction of the belt surface (pybullet multiplies pairs)
    object_friction: float = 0.9  # lateral friction of the target and the belt boxes
    pad_friction: float = 1.2  # lateral friction of the finger pads
    belt_box_mass_kg: float = 0.3  # mass of a box riding the belt, kg
    arm_torque_nm: tuple[float, ...] = (150.0, 150.0, 150.0, 28.0, 28.0, 28.0)  # UR5 torque limits, Nm
    position_gain: float = 0.3  # pybullet position-motor gain (error to velocity), per step
    velocity_gain: float = 1.0  # pybullet position-motor velocity gain
    finger_force_n: float = 100.0  # finger force limit, N
    finger_speed_m_s: float = 0.15  # finger speed limit, m/s
    finger_stroke_m: float = 0.0425  # finger joint value when open, m (opening = 2 x stroke)
    contact_tolerance_m: float = 5e-4  # a contact point with distance below this is a contact, m
    floor_z_m: float = -0.4  # a floor below the belt catches dropped bodies, m


@dataclass(frozen=True)
class Contact:
    """A robot-obstacle (or robot-self) contact seen at one physics step.

    Attributes:
        time_s: simulated time, s.
        robot_link: the robot link's name.
        obstacle: the obstacle's name (``"belt_surface"`` for the conveyor, ``"floor"``; the other
            robot link for a self-contact).
        kind: ``"static"``, ``"belt"``, ``"external"``, ``"belt_surface"``, ``"floor"`` or ``"self"``.
        distance_m: the contact distance (negative = penetration), m.
    """

    time_s: float
    robot_link: str
    obstacle: str
    kind: str
    distance_m: float


def _pose(position: ArrayLike, quat_xyzw: Sequence[float], pybullet) -> NDArray[np.float64]:
    pose = np.eye(4)
    pose[:3, :3] = np.reshape(pybullet.getMatrixFromQuaternion(list(quat_xyzw)), (3, 3))
    pose[:3, 3] = position
    return pose


class World(PybulletSession):
    """One episode's pybullet world (own client; DIRECT unless ``gui``).

    Args:
        spec: the episode.
        settings: physics parameters.
        robot: the robot model (its URDF and joint names); default :class:`seqspa.Robot`.
        gui: open the pybullet GUI instead of DIRECT.
        q_start: (6,) initial arm joints, rad (default HOME_Q).
        visual_shapes: load the robot's and the target's visual meshes (for pictures and the GUI).
            Without them a world builds in ~0.05 s instead of ~0.5 s (the UR5's COLLADA meshes);
            they take no part in the physics, which is the same either way.

    Use as a context manager or call :meth:`close`.
    """

    def __init__(
        self,
        spec: EpisodeSpec,
        settings: WorldSettings | None = None,
        robot: Robot | None = None,
        gui: bool = False,
        q_start: ArrayLike | None = None,
        visual_shapes: bool = True,
    ) -> None:
        self.spec = spec
        self.settings = s = settings or WorldSettings()
        self.robot = robot or Robot()
        self._p = p = import_pybullet()
        if gui:
            with silenced_output():
                self._client = p.connect(p.GUI)
        else:
            self._client = connect_direct()
        c = self._client
        self._urdf_flags = 0 if visual_shapes or gui else p.URDF_IGNORE_VISUAL_SHAPES
        self._step_count = 0
        # per-step reads, kept for the physics step they were made at: (step count, values)
        self._arm_memo: tuple[int, NDArray[np.float64], NDArray[np.float64]] | None = None
        self._target_memo: tuple[int, NDArray[np.float64]] | None = None
        self._quaternions: dict[float, tuple[float, ...]] = {}  # yaw (rad) -> xyzw
        self._cameras: list[Camera | DepthObservations] = []
        self.contact_log: list[Contact] = []
        p.setGravity(0.0, 0.0, -s.gravity_m_s2, physicsClientId=c)
        p.setTimeStep(s.time_step_s, physicsClientId=c)
        p.setPhysicsEngineParameter(numSolverIterations=s.solver_iterations, physicsClientId=c)

        floor_shape = p.createCollisionShape(p.GEOM_PLANE, physicsClientId=c)
        self._floor = p.createMultiBody(0.0, floor_shape, basePosition=(0, 0, s.floor_z_m), physicsClientId=c)
        self._build_robot(q_start)
        self._belt_direction = spec.belt.direction if spec.path == "linear" else np.array([1.0, 0.0, 0.0])
        self._build_belt()
        self._names: dict[int, tuple[str, str]] = {self._floor: ("floor", "floor")}
        for belt in self._belts:
            self._names[belt] = ("belt_surface", "belt_surface")
        self._build_target()
        self._obstacles: dict[str, tuple[int, ObstacleSpec]] = {}
        for obstacle in spec.obstacles:
            self._add_obstacle(obstacle)

    # -- construction ---------------------------------------------------------------------------
    def _build_robot(self, q_start: ArrayLike | None) -> None:
        p, c, s = self._p, self._client, self.settings
        with silenced_output():
            self._robot = p.loadURDF(
                str(self.robot.urdf_path), useFixedBase=True, flags=self._urdf_flags, physicsClientId=c
            )
        assert c is not None
        joints = joint_indices(self._robot, c)
        self._arm = [joints[name] for name in self.robot.joint_names]
        self._fingers = [joints[name] for name in self.robot.spec.finger_joints]
        self._link_names = {-1: p.getBodyInfo(self._robot, physicsClientId=c)[0].decode()}
        for j in range(p.getNumJoints(self._robot, physicsClientId=c)):
            self._link_names[j] = p.getJointInfo(self._robot, j, physicsClientId=c)[12].decode()
        self._arm_forces = list(s.arm_torque_nm)
        self._position_gains, self._velocity_gains = [s.position_gain] * 6, [s.velocity_gain] * 6
        self._self_contacts = SelfContactMonitor.of(self.robot, s.contact_tolerance_m)
        self._link_index = {name: j for j, name in self._link_names.items()}
        self._tcp_link = next(j for j, n in self._link_names.items() if n == self.robot.spec.tool_frame)
        for j in self._link_names:
            p.changeDynamics(self._robot, j, linearDamping=0.0, angularDamping=0.0, physicsClientId=c)
        for finger in self._fingers:
            p.changeDynamics(self._robot, finger, lateralFriction=s.pad_friction, physicsClientId=c)
        self.reset_arm(HOME_Q if q_start is None else q_start)
        self._finger_target = s.finger_stroke_m
        for finger in self._fingers:
            p.resetJointState(self._robot, finger, s.finger_stroke_m, 0.0, physicsClientId=c)
        self._drive_fingers()

    def _build_belt(self) -> None:
        self._belts, self._belt_position, self._belt_quaternion = build_conveyor(
            self._p, self._client, self.spec, self.settings.belt_mass_kg, self.settings.belt_friction
        )
        self._drive_belt(0.0)

    def _surface_velocity(self, xy: Sequence[float] | NDArray[np.float64], t: float) -> NDArray[np.float64]:
        """The belt surface velocity (3,) at point (x, y) and time t, m/s."""
        if self.spec.wander is not None:
            return np.array([*self.spec.wander.velocity(t), 0.0])
        v = self.spec.profile.speed(t)
        if self.spec.path == "linear" and not self.spec.belt_canonical:
            return v * self._belt_direction
        if self.spec.path == "linear":
            return np.array([v, 0.0, 0.0])
        omega = v / self.spec.belt_radius_m
        return np.array([-omega * xy[1], omega * xy[0], 0.0])

    def _surface_spin(self) -> list[float]:
        """The belt surface's angular velocity (3,) now, rad/s (zero but for the ring)."""
        if self.spec.path != "circular":
            return [0.0, 0.0, 0.0]
        return [0.0, 0.0, self.spec.profile.speed(self.time) / self.spec.belt_radius_m]

    def _build_target(self) -> None:
        p, c, s, spec = self._p, self._client, self.settings, self.spec
        entry = object_entry(spec.object_name)
        self.object_model = model = object_model(entry)  # once per process (hull and bounds: ~0.1 s)
        with silenced_output():
            self._target = p.loadURDF(str(object_urdf(entry)), flags=self._urdf_flags, physicsClientId=c)
        friction = s.object_friction if entry.friction is None else entry.friction
        p.changeDynamics(self._target, -1, lateralFriction=friction, physicsClientId=c)
        info = p.getDynamicsInfo(self._target, -1, physicsClientId=c)
        self._target_inertial = (list(info[3]), list(info[4]))  # O_T_inertial (position, xyzw)
        # the half sizes of the target's planning box (its axes in O: LoopContext.target_box_rotation)
        self.target_half_extents = model.planning_box[0]
        pose = np.eye(4)
        pose[:3, :3] = rot_z(spec.target_yaw_rad)
        pose[:3, 3] = [*spec.target_start, -model.bottom_z + 5e-4]
        if spec.path == "linear" and not spec.belt_canonical:  # upright on the belt's top, on its slope
            belt = spec.belt
            tilt = rot_y(-belt.slope_rad) if belt.slope_rad else np.eye(3)
            pose[:3, :3] = rot_z(belt.yaw_rad) @ tilt @ rot_z(spec.target_yaw_rad - belt.yaw_rad)
            surface = np.array([*spec.target_start, belt.surface_z(spec.target_start)])
            pose[:3, 3] = surface + (-model.bottom_z + 5e-4) * belt.normal
        self.set_target_pose(pose)
        self._names[self._target] = ("target", "target")

    def _add_obstacle(self, obstacle: ObstacleSpec) -> int:
        p, c, s = self._p, self._client, self.settings
        half = list(obstacle.half_extents)
        shape = p.createCollisionShape(p.GEOM_BOX, halfExtents=half, physicsClientId=c)
        color = {"static": [0.6, 0.3, 0.3, 1], "belt": [0.3, 0.6, 0.3, 1], "external": [0.3, 0.3, 0.8, 1]}
        visual = p.createVisualShape(
            p.GEOM_BOX, halfExtents=half, rgbaColor=color[obstacle.kind], physicsClientId=c
        )
        quat = p.getQuaternionFromEuler([0.0, obstacle.pitch_rad, obstacle.yaw])  # R = Rz(yaw) Ry(pitch)
        mass = s.belt_box_mass_kg if obstacle.kind == "belt" else 0.0
        start = list(obstacle.start)
        if obstacle.kind == "belt" and self.spec.belt_canonical:
            start[2] += 5e-4
        elif obstacle.kind == "belt":  # lifted off the belt along its normal
            start = (np.asarray(start) + 5e-4 * self.spec.belt.normal).tolist()
        body = p.createMultiBody(mass, shape, visual, start, quat, physicsClientId=c)
        if obstacle.kind == "belt":
            p.changeDynamics(body, -1, lateralFriction=s.object_friction, physicsClientId=c)
            velocity = self._surface_velocity(obstacle.start, 0.0)
            p.resetBaseVelocity(body, velocity.tolist(), self._surface_spin(), physicsClientId=c)
        if obstacle.kind == "external":  # collides with the robot only
            for other in (*self._belts, self._floor, self._target, *(b for b, _ in self._obstacles.values())):
                p.setCollisionFilterPair(body, other, -1, -1, 0, physicsClientId=c)
        for other, other_spec in self._obstacles.values():
            if other_spec.kind == "external":
                p.setCollisionFilterPair(body, other, -1, -1, 0, physicsClientId=c)
        self._obstacles[obstacle.name] = (body, obstacle)
        self._names[body] = (obstacle.name, obstacle.kind)
        return body

    def add_box(
        self,
        name: str,
        center: ArrayLike,
        half_extents: ArrayLike,
        kind: str = "static",
        yaw: float = 0.0,
    ) -> None:
        """Add a fixed box obstacle (for scripted scenes and tests): centre (3,) m, half sizes (3,) m."""
        if name in self._obstacles:
            raise ValueError(f"an obstacle named {name!r} exists already")
        if kind != "static":
            raise ValueError(f"add_box adds static boxes only, got kind {kind!r}")
        cx, cy, cz = (float(v) for v in np.asarray(center, dtype=np.float64).reshape(3))
        hx, hy, hz = (float(v) for v in np.asarray(half_extents, dtype=np.float64).reshape(3))
        self._add_obstacle(ObstacleSpec(kind, name, (hx, hy, hz), (cx, cy, cz), float(yaw)))

    @property
    def client(self) -> int:
        """The pybullet client id (for rendering and debugging)."""
        if self._client is None:
            raise RuntimeError("the world is closed")
        return self._client

    @property
    def time(self) -> float:
        """Simulated time, s."""
        return self._step_count * self.settings.time_step_s

    # -- stepping -------------------------------------------------------------------------------
    def _drive_belt(self, t: float) -> None:
        p, c, spec = self._p, self._client, self.spec
        angular = [0.0, 0.0, 0.0]
        if spec.path == "circular":
            linear = [0.0, 0.0, 0.0]
            angular[2] = spec.profile.speed(t) / spec.belt_radius_m
        elif spec.wander is not None:
            vx, vy = spec.wander.velocity(t)
            linear = [float(vx), float(vy), 0.0]
        else:
            linear = [float(v) for v in self._surface_velocity(self._belt_position[:2], t)]
        for belt in self._belts:
            p.resetBasePositionAndOrientation(
                belt, self._belt_position, self._belt_quaternion, physicsClientId=c
            )
            p.resetBaseVelocity(belt, linear, angular, physicsClientId=c)

    def _drive_externals(self, t: float) -> None:
        p, c = self._p, self._client
        for body, obstacle in self._obstacles.values():
            if obstacle.kind == "external":
                center = obstacle.nominal_center(t)
                quat = self._yaw_quaternion(obstacle.yaw)
                p.resetBasePositionAndOrientation(body, center.tolist(), quat, physicsClientId=c)

    def _yaw_quaternion(self, yaw: float) -> tuple[float, ...]:
        """pybullet's quaternion (xyzw) of a rotation by yaw (rad) about z (kept per yaw)."""
        quat = self._quaternions.get(yaw)
        if quat is None:
            quat = self._quaternions[yaw] = tuple(self._p.getQuaternionFromEuler([0.0, 0.0, yaw]))
        return quat

    def observed_bodies(self) -> dict[str, tuple[int, str, NDArray[np.float64]]]:
        """name -> (pybullet body id, kind, box half sizes (3,) m) of the target and every obstacle:
        what a segmenting camera tells apart (:mod:`seqspa.sim.depth_observations`)."""
        bodies = {"target": (self._target, "target", np.asarray(self.target_half_extents, dtype=np.float64))}
        for name, (body, obstacle) in self._obstacles.items():
            bodies[name] = (body, obstacle.kind, np.asarray(obstacle.half_extents, dtype=np.float64))
        return bodies

    def attach_camera(self, camera: Camera | DepthObservations) -> None:
        """Let ``camera`` capture true states whenever a frame is due (checked every physics step)."""
        self._cameras.append(camera)
        self._capture(camera)

    def _capture(self, camera: Camera | DepthObservations) -> None:
        while camera.next_capture_s <= self.time + 1e-9:
            camera.capture(self.time, self.true_states())

    def step(self, dt: float) -> None:
        """Advance the world by dt (s), rounded to whole physics steps (at least one)."""
        p, c, h = self._p, self._client, self.settings.time_step_s
        for _ in range(max(1, int(round(dt / h)))):
            t = self.time
            self._drive_belt(t)
            self._drive_externals(t + h)
            p.stepSimulation(physicsClientId=c)
            self._step_count += 1
            self.contact_log.extend(self.robot_obstacle_contacts())
            self.contact_log.extend(self.robot_self_contacts())
            for camera in self._cameras:
                self._capture(camera)

    # -- robot ----------------------------------------------------------------------------------
    def reset_arm(self, q: ArrayLike, qd: ArrayLike | None = None) -> None:
        """Teleport the arm to q (6,) rad with velocity qd (6,) rad/s and hold it there (setup only)."""
        q = np.asarray(q, dtype=np.float64)
        qd = np.zeros(6) if qd is None else np.asarray(qd, dtype=np.float64)
        for joint, value, rate in zip(self._arm, q, qd, strict=True):
            self._p.resetJointState(
                self._robot, joint, float(value), float(rate), physicsClientId=self._client
            )
        self._arm_memo = None
        self.command_positions(q)

    def arm_state(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Measured joint positions (6,) rad and velocities (6,) rad/s."""
        memo = self._arm_memo
        if memo is None or memo[0] != self._step_count:  # read once per physics step
            states = self._p.getJointStates(self._robot, self._arm, physicsClientId=self._client)
            q, qd = np.array([st[0] for st in states]), np.array([st[1] for st in states])
            memo = self._arm_memo = (self._step_count, q, qd)
        return memo[1].copy(), memo[2].copy()

    def command_positions(self, q: ArrayLike, qd: ArrayLike | None = None) -> None:
        """Joint position targets q (6,) rad, with optional velocity feed-forward qd (6,) rad/s."""
        q = np.asarray(q, dtype=np.float64)
        qd = np.zeros(6) if qd is None else np.asarray(qd, dtype=np.float64)
        if q.shape != (6,) or qd.shape != (6,):
            raise ValueError(f"q and qd must have shape (6,), got {q.shape} and {qd.shape}")
        self._p.setJointMotorControlArray(
            self._robot,
            self._arm,
            self._p.POSITION_CONTROL,
            targetPositions=q.tolist(),
            targetVelocities=qd.tolist(),
            forces=self._arm_forces,
            positionGains=self._position_gains,
            velocityGains=self._velocity_gains,
            physicsClientId=self._client,
        )

    def _drive_fingers(self) -> None:
        s = self.settings
        for finger in self._fingers:
            self._p.setJointMotorControl2(
                self._robot,
                finger,
                self._p.POSITION_CONTROL,
                targetPosition=self._finger_target,
                force=s.finger_force_n,
                maxVelocity=s.finger_speed_m_s,
                physicsClientId=self._client,
            )

    def gripper_open(self) -> None:
        """Open the fingers fully (0.085 m), at the finger speed limit."""
        self._finger_target = self.settings.finger_stroke_m
        self._drive_fingers()

    def gripper_close(self) -> None:
        """Close the fingers with the force limit (they stop on whatever is between them)."""
        self._finger_target = 0.0
        self._drive_fingers()

    def gripper_opening(self) -> float:
        """Current distance between the finger joints' zero positions, m (0 = closed, 0.085 = open)."""
        states = self._p.getJointStates(self._robot, self._fingers, physicsClientId=self._client)
        return float(sum(st[0] for st in states))

    def tcp_pose(self) -> NDArray[np.float64]:
        """True tool-centre pose (4, 4) in the world."""
        state = self._p.getLinkState(
            self._robot, self._tcp_link, computeForwardKinematics=True, physicsClientId=self._client
        )
        return _pose(state[4], state[5], self._p)

    # -- true state (harness only) --------------------------------------------------------------
    def target_pose(self) -> NDArray[np.float64]:
        """True pose (4, 4) of the target's object frame O (centre of its bounds)."""
        memo = self._target_memo
        if memo is None or memo[0] != self._step_count:  # read once per physics step
            p, c = self._p, self._client
            position, quat = p.getBasePositionAndOrientation(self._target, physicsClientId=c)
            inv_pos, inv_quat = p.invertTransform(*self._target_inertial)
            position, quat = p.multiplyTransforms(position, quat, inv_pos, inv_quat)
            memo = self._target_memo = (self._step_count, _pose(position, quat, p))
        return memo[1].copy()

    def set_target_pose(self, pose: ArrayLike, velocity: ArrayLike | None = None) -> None:
        """Place the target's frame O at pose (4, 4) with linear velocity (3,) m/s (default: the belt's)."""
        p, c = self._p, self._client
        self._target_memo = None
        pose = np.asarray(pose, dtype=np.float64)
        rotation = pose[:3, :3]
        quat = list(quaternion_xyzw(rotation))
        position, quat = p.multiplyTransforms(pose[:3, 3].tolist(), quat, *self._target_inertial)
        p.resetBasePositionAndOrientation(self._target, position, quat, physicsClientId=c)
        if velocity is None:
            velocity = self._surface_velocity(pose[:2, 3], self.time)
        linear = [float(v) for v in np.asarray(velocity, dtype=np.float64).reshape(3)]
        p.resetBaseVelocity(self._target, linear, self._surface_spin(), physicsClientId=c)

    def target_velocity(self) -> NDArray[np.float64]:
        """True linear velocity (3,) of the target's centre of mass, m/s."""
        return np.asarray(self._p.getBaseVelocity(self._target, physicsClientId=self._client)[0])

    def target_height_above_belt(self) -> float:
        """Height of the target's lowest point (its convex hull) above the belt's top plane, m (along
        the plane's normal; the default belt: above z = 0)."""
        pose = self.target_pose()
        if self.spec.path != "linear" or self.spec.belt_canonical:
            return float(np.min(self.object_model.hull_vertices @ pose[2, :3] + pose[2, 3]))
        belt = self.spec.belt
        normal = belt.normal
        heights = self.object_model.hull_vertices @ (normal @ pose[:3, :3]) + normal @ (
            pose[:3, 3] - belt.origin
        )
        return float(np.min(heights))

    def target_tilt(self) -> float:
        """Angle between the target's z axis and the belt's normal (world z on the default belt), rad
        (knocked over when large)."""
        z_axis = self.target_pose()[:3, 2]
        up = (
            z_axis[2]
            if self.spec.path != "linear" or self.spec.belt_canonical
            else z_axis @ self.spec.belt.normal
        )
        return float(math.acos(max(-1.0, min(1.0, float(up)))))

    def obstacle_pose(self, name: str) -> NDArray[np.float64]:
        """True pose (4, 4) of an obstacle's box centre."""
        body, _ = self._obstacles[name]
        position, quat = self._p.getBasePositionAndOrientation(body, physicsClientId=self._client)
        return _pose(position, quat, self._p)

    def true_states(self) -> dict[str, BodyState]:
        """True states of the target and every obstacle (what the camera sees before noise)."""
        target = self.target_pose()
        states = {"target": BodyState("target", target[:3, 3], target[:3, :3], self.target_half_extents)}
        for name, (_, obstacle) in self._obstacles.items():
            pose = self.obstacle_pose(name)
            states[name] = BodyState(
                obstacle.kind, pose[:3, 3], pose[:3, :3], np.asarray(obstacle.half_extents, dtype=np.float64)
            )
        return states

    # -- contacts -------------------------------------------------------------------------------
    def robot_self_contacts(self) -> list[Contact]:
        """Current contacts between two robot links (kind ``"self"``, the other link's name as
        ``obstacle``), on the checked pairs' exact meshes (:mod:`seqspa.sim.self_contact`)."""
        p, c, tolerance = self._p, self._client, self.settings.contact_tolerance_m
        out = []

        def locked() -> bool:
            return abs(self.gripper_opening() - self.robot.spec.finger_opening_m) <= FINGERS_LOCKED_M

        for link, other, distance in self._self_contacts.touching(self.arm_state()[0], locked):
            if distance is None:  # a finger pair, the fingers moved: pybullet holds their boxes exactly
                a, b = self._link_index[link], self._link_index[other]
                points = p.getClosestPoints(self._robot, self._robot, tolerance, a, b, physicsClientId=c)
                if not points:
                    continue
                distance = min(float(point[8]) for point in points)
            out.append(Contact(self.time, link, other, "self", float(distance)))
        return out

    def robot_obstacle_contacts(self) -> list[Contact]:
        """Current contacts between any robot link and any obstacle, the belt surface or the floor.

        Contacts with the target are not listed (grasping touches it)."""
        p, c = self._p, self._client
        out = []
        for point in p.getContactPoints(bodyA=self._robot, physicsClientId=c):
            other = point[2]
            if other == self._target or other == self._robot or other not in self._names:
                continue
            if point[8] > self.settings.contact_tolerance_m:
                continue
            name, kind = self._names[other]
            out.append(Contact(self.time, self._link_names[point[3]], name, kind, float(point[8])))
        return out

    def target_robot_contact(self) -> bool:
        """Whether any robot link touches the target now."""
        return bool(
            self._p.getContactPoints(bodyA=self._robot, bodyB=self._target, physicsClientId=self._client)
        )

    def min_clearance(self, max_distance_m: float = 0.3) -> float:
        """Smallest distance between the robot and any obstacle box (not the belt or floor), m.

        ``max_distance_m`` if nothing is nearer; negative when penetrating."""
        p, c = self._p, self._client
        best = max_distance_m
        for body, _ in self._obstacles.values():
            for point in p.getClosestPoints(self._robot, body, max_distance_m, physicsClientId=c):
                best = min(best, float(point[8]))
        return best
