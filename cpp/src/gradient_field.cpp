#include "seqspa/gradient_field.hpp"

#include <pinocchio/algorithm/kinematics.hpp>

#include <algorithm>
#include <cmath>

namespace seqspa {

double clearance_penalty(double c, double& derivative) {
  if (c <= 0.0) {
    derivative = 0.0;
    return 0.0;
  }
  if (c <= 1.0) {
    derivative = 3.0 * c * c;
    return c * c * c;
  }
  derivative = 6.0 * c - 3.0;
  return 3.0 * c * c - 3.0 * c + 1.0;
}

Vec6 point_forces_to_torques(const std::array<Vec3, kArmDof>& axes, const pinocchio::Data& data,
                             const Eigen::Matrix3Xd& points, const Eigen::Matrix3Xd& forces,
                             const std::vector<std::size_t>& joints) {
  // Per joint: the summed force and its moment about the world origin of the links it carries.
  Eigen::Matrix<double, 3, kArmDof + 1> force_sum = Eigen::Matrix<double, 3, kArmDof + 1>::Zero();
  Eigen::Matrix<double, 3, kArmDof + 1> moment_sum = Eigen::Matrix<double, 3, kArmDof + 1>::Zero();
  for (Eigen::Index m = 0; m < points.cols(); ++m) {
    const std::size_t j = joints[static_cast<std::size_t>(m)];
    force_sum.col(j) += forces.col(m);
    moment_sum.col(j) += points.col(m).cross(forces.col(m));
  }
  Vec6 tau = Vec6::Zero();
  Vec3 f = Vec3::Zero(), n = Vec3::Zero();  // force and moment (about the origin) on links k..6
  for (int k = kArmDof; k >= 1; --k) {
    const auto joint = static_cast<std::size_t>(k);
    f += force_sum.col(k);
    n += moment_sum.col(k);
    const auto& M = data.oMi[joint];
    const Vec3 axis = M.rotation() * axes[joint - 1];
    tau[k - 1] = axis.dot(n - M.translation().cross(f));  // moment about joint k's origin, on its axis
  }
  return tau;
}

CollisionWorkspace::CollisionWorkspace(const RobotModel& robot) : robot(robot.make_workspace()) {
  const auto& spheres = robot.collision().spheres();
  points.resize(3, static_cast<Eigen::Index>(spheres.size()));
  forces.resize(3, static_cast<Eigen::Index>(spheres.size()));
  for (const auto& sphere : spheres) joints.push_back(sphere.joint);
}

double collision_cost(const RobotModel& robot, CollisionWorkspace& ws, const Vec6& q, double t,
                      const std::vector<Obstacle>& obstacles, Vec6& gradient) {
  gradient.setZero();
  if (obstacles.empty()) return 0.0;
  pinocchio::forwardKinematics(robot.model(), ws.robot.data, q);
  ws.boxes.resize(obstacles.size());
  for (std::size_t k = 0; k < obstacles.size(); ++k) ws.boxes[k] = obstacles[k].at(t);
  const auto& spheres = robot.collision().spheres();
  ws.points.resize(3, static_cast<Eigen::Index>(spheres.size()));  // filled per body, when needed
  double cost = 0.0;
  bool any_force = false;
  ws.forces.setZero();
  for (const SphereGroup& group : robot.collision().sphere_groups()) {
    // Obstacles farther than their clearance from the body's enclosing sphere cannot push any of its
    // spheres (each lies inside it): test them once per body.
    const auto& M = ws.robot.data.oMi[group.joint];
    const Vec3 body_center = M.rotation() * group.center + M.translation();
    ws.near.clear();
    for (std::size_t k = 0; k < obstacles.size(); ++k) {
      if (group.gripper && obstacles[k].ignore_gripper) continue;
      const double s_f = group.gripper ? obstacles[k].gripper_clearance_m : obstacles[k].clearance_m;
      const double offset = group.gripper ? obstacles[k].gripper_distance_offset_m : obstacles[k].distance_offset_m;
      const Obb& box = ws.boxes[k];
      const Vec3 excess = (box.rotation.transpose() * (body_center - box.center)).cwiseAbs() - box.half_extents;
      if (excess.maxCoeff() - group.radius + offset < s_f) ws.near.push_back(k);
    }
    if (ws.near.empty()) {  // no force on this body's spheres: only their (unused) centres are kept
      for (std::size_t m = group.first; m < group.first + group.count; ++m) {
        ws.points.col(static_cast<Eigen::Index>(m)) = M.translation();
      }
      continue;
    }
    for (std::size_t m = group.first; m < group.first + group.count; ++m) {
      const Vec3 x = M.rotation() * spheres[m].center + M.translation();
      ws.points.col(static_cast<Eigen::Index>(m)) = x;
      double worst = 0.0, clearance = 1.0;
      Vec3 worst_normal = Vec3::Zero();
      for (const std::size_t k : ws.near) {
        const double s_f = spheres[m].gripper ? obstacles[k].gripper_clearance_m : obstacles[k].clearance_m;
        const double offset =
            spheres[m].gripper ? obstacles[k].gripper_distance_offset_m : obstacles[k].distance_offset_m;
        const Obb& box = ws.boxes[k];
        // Cheap rejection: the largest per-axis excess is a lower bound of the distance to the box.
        const Vec3 excess = (box.rotation.transpose() * (x - box.center)).cwiseAbs() - box.half_extents;
        if (excess.maxCoeff() - spheres[m].radius + offset >= s_f * (1.0 - worst)) continue;
        Vec3 normal;
        const double d = box_signed_distance(box, x, normal) - spheres[m].radius + offset;
        const double c = (s_f - d) / s_f;
        if (c > worst) {
          worst = c;
          clearance = s_f;
          worst_normal = normal;
        }
      }
      double derivative = 0.0;
      cost += clearance_penalty(worst, derivative);
      ws.forces.col(static_cast<Eigen::Index>(m)) = (derivative / clearance) * worst_normal;
      any_force = any_force || derivative > 0.0;
    }
  }
  if (any_force) {
    gradient = -point_forces_to_torques(robot.joint_axes(), ws.robot.data, ws.points, ws.forces, ws.joints);
  }
  return cost;
}

double self_collision_cost(const RobotModel& robot, CollisionWorkspace& ws, const Vec6& q, double clearance_m,
                           Vec6& gradient) {
  gradient.setZero();
  const SelfCollisionModel& self = robot.self_collision();
  pinocchio::forwardKinematics(robot.model(), ws.robot.data, q);
  ws.self_joints.clear();
  double cost = 0.0;
  Eigen::Index n = 0;
  for (std::size_t p = 0; p < self.pairs().size(); ++p) {
    if (self.sphere_gap(ws.robot.data, p) >= clearance_m) continue;  // (else one signed GJK, not two)
    const PairGapTable* table = self.table(p);
    if (table != nullptr && table->at(q) >= clearance_m) continue;
    const SelfDistance d = self.hull_distance(ws.robot.data, p);
    double derivative = 0.0;
    cost += clearance_penalty((clearance_m - d.distance) / clearance_m, derivative);
    if (derivative <= 0.0) continue;
    if (ws.self_points.cols() < n + 2) {
      ws.self_points.conservativeResize(3, n + 2);
      ws.self_forces.conservativeResize(3, n + 2);
    }
    const Vec3 force = (derivative / clearance_m) * d.normal;  // on the farther link; minus on the nearer
    ws.self_points.col(n) = d.on_far;
    ws.self_forces.col(n) = force;
    ws.self_joints.push_back(self.bodies()[self.pairs()[p].far].joint);
    ws.self_points.col(n + 1) = d.on_near;
    ws.self_forces.col(n + 1) = -force;
    ws.self_joints.push_back(self.bodies()[self.pairs()[p].near].joint);
    n += 2;
  }
  if (n > 0) {
    gradient = -point_forces_to_torques(robot.joint_axes(), ws.robot.data, ws.self_points.leftCols(n),
                                        ws.self_forces.leftCols(n), ws.self_joints);
  }
  return cost;
}

void sphere_gaps(const RobotModel& robot, CollisionWorkspace& ws, const Vec6& q, double t,
                 const std::vector<Obstacle>& obstacles, std::vector<double>& arm, std::vector<double>& gripper) {
  arm.assign(obstacles.size(), INFINITY);
  gripper.assign(obstacles.size(), INFINITY);
  pinocchio::forwardKinematics(robot.model(), ws.robot.data, q);
  for (std::size_t k = 0; k < obstacles.size(); ++k) {
    const Obb box = obstacles[k].at(t);
    for (const ControlSphere& sphere : robot.collision().spheres()) {
      if (sphere.gripper && obstacles[k].ignore_gripper) continue;
      const auto& M = ws.robot.data.oMi[sphere.joint];
      Vec3 normal;
      const double gap = box_signed_distance(box, M.rotation() * sphere.center + M.translation(), normal) - sphere.radius;
      double& smallest = sphere.gripper ? gripper[k] : arm[k];
      smallest = std::min(smallest, gap);
    }
  }
}

}  // namespace seqspa
