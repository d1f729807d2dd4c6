"""A numpy implementation of the optimizer's cost J(x) and its gradient (METHOD 8), as the C++ core's oracle.

Independent of the C++ code except for the robot's data (the collision spheres' placement): forward
kinematics and joint Jacobians come from Pinocchio's Python API, obstacle positions from the Python
:class:`Motion`, and the collision torques from the Jacobian-transpose sum sum_m J_m^T F_m (the C++
core uses the equivalent backward force recursion). Slow; for tests and the benchmark's reference.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from seqspa.collision_check import reduced_pinocchio_model
from seqspa.planning.obstacles import Obstacle
from seqspa.planning.settings import PlannerSettings
from seqspa.robot import Robot

FIRST_FREE = 3  # Q_0..Q_2 are fixed by the start state


def end_points_for_state(q: NDArray, qd: NDArray, qdd: NDArray, dt: float) -> NDArray[np.float64]:
    """The three control points (3, 6) giving state (q, qd, qdd) at a spline end (METHOD 8.1)."""
    return np.array([q - qd * dt + qdd * dt**2 / 3, q - qdd * dt**2 / 6, q + qd * dt + qdd * dt**2 / 3])


def clearance_penalty(c: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """EGO's C1 penalty phi(c) and phi'(c), elementwise."""
    phi = np.where(c <= 0, 0.0, np.where(c <= 1, c**3, 3 * c**2 - 3 * c + 1))
    dphi = np.where(c <= 0, 0.0, np.where(c <= 1, 3 * c**2, 6 * c - 3))
    return phi, dphi


def _over_one(r: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    excess = np.abs(r) - 1.0
    active = excess > 0
    return np.where(active, excess**2, 0.0), np.where(active, 2 * excess * np.sign(r), 0.0)


def box_signed_distance(
    x: NDArray[np.float64], center: NDArray, rotation: NDArray, half: NDArray
) -> tuple[float, NDArray[np.float64]]:
    """Signed distance (m) of point x to a box and its gradient (unit vector)."""
    y = rotation.T @ (x - center)
    e = np.abs(y) - half
    sign = np.where(y < 0, -1.0, 1.0)
    if e.max() > 0:
        outside = np.maximum(e, 0.0)
        distance = float(np.linalg.norm(outside))
        return distance, rotation @ (sign * outside / distance)
    axis = int(np.argmax(e)) if np.any(y != 0) else 2
    return float(e[axis]), rotation[:, axis] * sign[axis]


class ReferenceCost:
    """J(x) of one trajectory problem, with the same variables and terms as the C++ TrajectoryCost."""

    def __init__(
        self,
        robot: Robot,
        settings: PlannerSettings,
        obstacles: Sequence[Obstacle],
        start: tuple[NDArray, NDArray, NDArray],
        q_goal: NDArray,
        qd_goal: NDArray,
        dt: float,
        segments: int,
        t_start: float,
    ) -> None:
        import pinocchio as pin

        self._pin = pin
        self.settings = settings
        self.obstacles = list(obstacles)
        self.dt, self.segments, self.t_start = float(dt), int(segments), float(t_start)
        self.q_goal, self.qd_goal = np.asarray(q_goal, float), np.asarray(qd_goal, float)
        q0, qd0, qdd0 = (np.asarray(v, float) for v in start)
        self.fixed = end_points_for_state(q0, qd0, qdd0, self.dt)
        self.lower, self.upper = robot.limits.lower, robot.limits.upper
        self.model, _ = reduced_pinocchio_model(robot)
        self.data = self.model.createData()
        spheres = robot.spheres()
        self.sphere_centers, self.sphere_radii = spheres.centers, spheres.radii
        self.sphere_joints, self.sphere_gripper = spheres.joint, spheres.gripper
        self.n_points = self.segments + 3
        free = self.n_points - 6 if settings.exact_terminal else self.n_points - 3
        self.num_variables = 6 * (free + (1 if settings.exact_terminal else 0))
        self.collision_weight = settings.collision_weight

    # -- variables -------------------------------------------------------------------------------

    def unpack(self, x: NDArray[np.float64]) -> NDArray[np.float64]:
        """Control points (n, 6) of variables x."""
        Q = np.zeros((self.n_points, 6))
        Q[:3] = self.fixed
        if self.settings.exact_terminal:
            free = self.n_points - 6
            Q[3 : 3 + free] = x[: 6 * free].reshape(free, 6)
            Q[-3:] = end_points_for_state(self.q_goal, self.qd_goal, x[-6:], self.dt)
        else:
            Q[3:] = x.reshape(-1, 6)
        return Q

    def _to_variables(self, dQ: NDArray[np.float64]) -> NDArray[np.float64]:
        if not self.settings.exact_terminal:
            return dQ[3:].ravel()
        dt2 = self.dt**2
        end = dt2 / 3 * dQ[-3] - dt2 / 6 * dQ[-2] + dt2 / 3 * dQ[-1]
        return np.concatenate([dQ[3:-3].ravel(), end])

    # -- terms (value, gradient on Q) -------------------------------------------------------------

    def smoothness(self, Q: NDArray) -> tuple[float, NDArray]:
        s, dt = self.settings, self.dt
        jerk = (Q[3:] - 3 * Q[2:-1] + 3 * Q[1:-2] - Q[:-3]) / dt**3
        scale = dt / s.jerk_reference**2
        g = 2 * scale * jerk / dt**3
        dQ = np.zeros_like(Q)
        dQ[:-3] -= g
        dQ[1:-2] += 3 * g
        dQ[2:-1] -= 3 * g
        dQ[3:] += g
        return float(scale * np.sum(jerk**2)), dQ

    def feasibility(self, Q: NDArray) -> tuple[float, NDArray]:
        s, dt = self.settings, self.dt
        dQ = np.zeros_like(Q)
        V = np.diff(Q, axis=0)[FIRST_FREE - 1 :] / dt
        pv, dv = _over_one(V / s.max_velocity)
        gv = dv / (s.max_velocity * dt)
        dQ[FIRST_FREE:] += gv
        dQ[FIRST_FREE - 1 : -1] -= gv
        A = (Q[2:] - 2 * Q[1:-1] + Q[:-2])[FIRST_FREE - 2 :] / dt**2
        pa, da = _over_one(A / s.max_acceleration)
        ga = da / (s.max_acceleration * dt**2)
        dQ[FIRST_FREE:] += ga
        dQ[FIRST_FREE - 1 : -1] -= 2 * ga
        dQ[FIRST_FREE - 2 : -2] += ga
        return float(pv.sum() + pa.sum()), dQ

    def joint_limits(self, Q: NDArray) -> tuple[float, NDArray]:
        mid, half = (self.lower + self.upper) / 2, (self.upper - self.lower) / 2
        p, d = _over_one((Q[FIRST_FREE:] - mid) / half)
        dQ = np.zeros_like(Q)
        dQ[FIRST_FREE:] = d / half
        return float(p.sum()), dQ

    def terminal(self, Q: NDArray) -> tuple[float, NDArray]:
        s, dt = self.settings, self.dt
        p_err = (Q[-3] + 4 * Q[-2] + Q[-1]) / 6 - self.q_goal
        v_err = (Q[-1] - Q[-3]) / (2 * dt) - self.qd_goal
        wp, wv = 1 / s.terminal_position_sigma**2, 1 / s.terminal_velocity_sigma**2
        gp, gv = 2 * wp * p_err / 6, 2 * wv * v_err / (2 * dt)
        dQ = np.zeros_like(Q)
        dQ[-3] += gp - gv
        dQ[-2] += 4 * gp
        dQ[-1] += gp + gv
        return float(wp * p_err @ p_err + wv * v_err @ v_err), dQ

    def collision_at(self, q: NDArray[np.float64], t: float) -> tuple[float, NDArray[np.float64]]:
        """J_c(q) with the obstacles at time t, and dJ_c/dq = -sum_m J_m^T F_m."""
        pin = self._pin
        if not self.obstacles:
            return 0.0, np.zeros(6)
        pin.computeJointJacobians(self.model, self.data, q)
        boxes = [(o.center(t), np.asarray(o.rotation), np.asarray(o.half_extents)) for o in self.obstacles]
        cost, torque = 0.0, np.zeros(6)
        for center_local, radius, joint, gripper in zip(
            self.sphere_centers, self.sphere_radii, self.sphere_joints, self.sphere_gripper, strict=True
        ):
            M = self.data.oMi[int(joint)]
            x = M.rotation @ center_local + M.translation
            worst, clearance, normal = 0.0, 1.0, np.zeros(3)
            for obstacle, (c, R, h) in zip(self.obstacles, boxes, strict=True):
                if gripper and obstacle.ignore_gripper:
                    continue
                s_f = obstacle.gripper_clearance_m if gripper else obstacle.clearance_m
                d, n = box_signed_distance(x, c, R, h)
                violation = (s_f - (d - radius)) / s_f
                if violation > worst:
                    worst, clearance, normal = violation, s_f, n
            phi, dphi = clearance_penalty(np.array(worst))
            cost += float(phi)
            if dphi > 0:
                force = float(dphi) / clearance * normal
                J = pin.getJointJacobian(self.model, self.data, int(joint), pin.LOCAL_WORLD_ALIGNED)
                r = x - M.translation
                J_point = J[:3] - np.cross(r, J[3:].T).T  # v_x = v_o + w x r
                torque += J_point.T @ force
        return cost, -torque

    def point_time(self, i: int) -> float:
        return self.t_start + float(np.clip((i - 1) * self.dt, 0.0, self.dt * self.segments))

    def __call__(self, x: NDArray[np.float64]) -> tuple[float, NDArray[np.float64], dict[str, float]]:
        """(J, dJ/dx, weighted breakdown) at x."""
        s = self.settings
        Q = self.unpack(np.asarray(x, float))
        dQ = np.zeros_like(Q)
        parts: dict[str, float] = {}
        terms = [
            ("smoothness", s.smoothness_weight, self.smoothness),
            ("feasibility", s.feasibility_weight, self.feasibility),
            ("joint_limits", s.joint_limit_weight, self.joint_limits),
        ]
        if not s.exact_terminal:
            terms.append(("terminal", s.terminal_weight, self.terminal))
        for name, weight, term in terms:
            value, grad = term(Q)
            parts[name] = weight * value
            dQ += weight * grad
        parts.setdefault("terminal", 0.0)
        collision = 0.0
        for i in range(FIRST_FREE, self.n_points):
            value, grad = self.collision_at(Q[i], self.point_time(i))
            collision += value
            dQ[i] += self.collision_weight * grad
        parts["collision"] = self.collision_weight * collision
        parts["total"] = sum(
            parts[k] for k in ("smoothness", "feasibility", "joint_limits", "terminal", "collision")
        )
        return parts["total"], self._to_variables(dQ), parts
