#pragma once
// The approximate joint-space repulsive gradient field (METHOD.md 8.3): each collision sphere meets
// its most-violated obstacle, gets a repulsive force, and the forces become joint torques through the
// serial-chain force recursion. The collision cost's gradient is minus those torques.

#include <array>
#include <vector>

#include "seqspa/obstacles.hpp"
#include "seqspa/robot_model.hpp"

namespace seqspa {

/// EGO-Planner's C1 penalty of the normalised violation c = (clearance - distance) / clearance:
/// 0 (c <= 0), c^3 (0 < c <= 1), 3 c^2 - 3 c + 1 (c > 1). Returns phi(c) and writes phi'(c).
double clearance_penalty(double c, double& derivative);

/// Preallocated buffers of collision_cost for one thread.
struct CollisionWorkspace {
  explicit CollisionWorkspace(const RobotModel& robot);
  RobotWorkspace robot;
  std::vector<Obb> boxes;          // obstacles at the query time
  Eigen::Matrix3Xd points;         // world sphere centres, m
  Eigen::Matrix3Xd forces;         // repulsive force per sphere, N (penalty units per m)
  std::vector<std::size_t> joints; // joint of each sphere
  std::vector<std::size_t> near;   // obstacles near the body being processed
  Eigen::Matrix3Xd self_points;    // the self-collision field's closest points, m
  Eigen::Matrix3Xd self_forces;    // ... and forces on them
  std::vector<std::size_t> self_joints;  // ... and the joints they are fixed to
};

/// Collision cost J_c(q) = sum over spheres of phi(c) of one configuration q (rad), with the
/// obstacles placed at absolute time t (s); each sphere counts its most-violated obstacle only. Writes
/// dJ_c/dq (= -tau_rep) to `gradient`. Spheres on gripper bodies use gripper_clearance_m and skip
/// obstacles marked ignore_gripper. On return ws.robot.data holds the joint placements of q.
double collision_cost(const RobotModel& robot, CollisionWorkspace& ws, const Vec6& q, double t,
                      const std::vector<Obstacle>& obstacles, Vec6& gradient);

/// Self-collision cost of configuration q (rad): over the robot's checked link pairs whose hulls are
/// nearer than `clearance_m` (m), phi((clearance - d) / clearance) of the hulls' signed distance d. The
/// closest points of each such pair are pushed apart along the distance's gradient (equal and
/// opposite forces), turned into joint torques by the same force recursion; writes dJ/dq to
/// `gradient`. On return ws.robot.data holds the joint placements of q.
double self_collision_cost(const RobotModel& robot, CollisionWorkspace& ws, const Vec6& q, double clearance_m,
                           Vec6& gradient);

/// The smallest sphere gap (distance to the box minus radius, m; < 0: overlap) of the arm spheres
/// (`arm`) and of the gripper spheres (`gripper`) to each obstacle at q (rad) and absolute time t (s),
/// without the obstacles' distance offsets; +inf where no sphere is tested (ignore_gripper).
void sphere_gaps(const RobotModel& robot, CollisionWorkspace& ws, const Vec6& q, double t,
                 const std::vector<Obstacle>& obstacles, std::vector<double>& arm, std::vector<double>& gripper);

/// The repulsive joint torques tau = sum_m J_m^T F_m of point forces F (3 x n, N) applied at world
/// points x (3 x n, m) fixed to joints `joints` (1..6), by the backward force/torque recursion over
/// the joint placements in `data` (after forward kinematics); `axes` are the joints' local axes.
Vec6 point_forces_to_torques(const std::array<Vec3, kArmDof>& axes, const pinocchio::Data& data,
                             const Eigen::Matrix3Xd& points, const Eigen::Matrix3Xd& forces,
                             const std::vector<std::size_t>& joints);

}  // namespace seqspa
