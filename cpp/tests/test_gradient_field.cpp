#include <gtest/gtest.h>

#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/jacobian.hpp>
#include <pinocchio/algorithm/kinematics.hpp>

#include <cmath>
#include <random>

#include "seqspa/gradient_field.hpp"
#include "seqspa/robot_model.hpp"
#include "test_robot.hpp"

using namespace seqspa;
using seqspa::test::robot;

namespace {

Vec6 random_configuration(std::mt19937& rng) {
  // Within +-pi on every joint (inside the UR5 limits), away from nothing in particular.
  std::uniform_real_distribution<double> u(-M_PI, M_PI);
  Vec6 q;
  for (int j = 0; j < kArmDof; ++j) q[j] = u(rng);
  return q;
}

Mat3 random_rotation(std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  return Eigen::Quaterniond(n(rng), n(rng), n(rng), n(rng)).normalized().toRotationMatrix();
}

// An obstacle box placed so that sphere `m` of configuration q is at normalised violation about
// `violation` (0 = at the clearance, 1 = touching, > 1 = penetrating).
Obstacle box_near_sphere(std::mt19937& rng, const Vec6& q, std::size_t m, double violation) {
  RobotWorkspace ws = robot().make_workspace();
  robot().forward_kinematics(q, ws);
  Eigen::Matrix3Xd centers;
  robot().collision().world_sphere_centers(ws.data, centers);
  const ControlSphere& sphere = robot().collision().spheres()[m];
  std::uniform_real_distribution<double> size(0.03, 0.12);
  Obstacle o;
  o.half_extents = Vec3(size(rng), size(rng), size(rng));
  o.rotation = random_rotation(rng);
  o.clearance_m = 0.05;
  o.gripper_clearance_m = 0.02;
  const double s_f = sphere.gripper ? o.gripper_clearance_m : o.clearance_m;
  // Distance of the sphere centre to the box surface along a face normal.
  const int axis = static_cast<int>(rng() % 3);
  const double side = (rng() % 2) ? 1.0 : -1.0;
  const double gap = sphere.radius + s_f * (1.0 - violation);  // sd - r = s_f (1 - c)
  const Vec3 normal = side * o.rotation.col(axis);
  // Centre so that the sphere lies over the middle of a face, `gap` away from it.
  const Vec3 center = centers.col(static_cast<Eigen::Index>(m)) - normal * (o.half_extents[axis] + gap);
  o.motion = BodyMotion::fixed(center);
  return o;
}

// Central-difference gradient of collision_cost in q.
Vec6 fd_gradient(CollisionWorkspace& ws, const Vec6& q, double t, const std::vector<Obstacle>& obstacles,
                 double h) {
  Vec6 fd, unused;
  for (int j = 0; j < kArmDof; ++j) {
    Vec6 qp = q, qm = q;
    qp[j] += h;
    qm[j] -= h;
    fd[j] = (collision_cost(robot(), ws, qp, t, obstacles, unused) -
             collision_cost(robot(), ws, qm, t, obstacles, unused)) /
            (2 * h);
  }
  return fd;
}

}  // namespace

TEST(GradientField, ClearancePenaltyIsC1AndItsDerivativeMatchesFiniteDifferences) {
  double d = 0.0;
  EXPECT_EQ(clearance_penalty(-0.5, d), 0.0);
  EXPECT_EQ(d, 0.0);
  EXPECT_EQ(clearance_penalty(0.0, d), 0.0);
  EXPECT_EQ(d, 0.0);
  EXPECT_DOUBLE_EQ(clearance_penalty(0.5, d), 0.125);
  EXPECT_DOUBLE_EQ(d, 0.75);
  EXPECT_DOUBLE_EQ(clearance_penalty(2.0, d), 7.0);  // 3 * 4 - 6 + 1
  EXPECT_DOUBLE_EQ(d, 9.0);
  // Value and slope agree from both sides at the joins c = 0 and c = 1.
  for (double c : {0.0, 1.0}) {
    double d_lo = 0.0, d_hi = 0.0;
    const double e = 1e-9;
    EXPECT_NEAR(clearance_penalty(c - e, d_lo), clearance_penalty(c + e, d_hi), 1e-8);
    EXPECT_NEAR(d_lo, d_hi, 1e-7);
  }
  std::mt19937 rng(51);
  std::uniform_real_distribution<double> u(-1.0, 4.0);
  const double h = 1e-6;
  for (int k = 0; k < 1000; ++k) {
    const double c = u(rng);
    double derivative = 0.0, unused = 0.0;
    clearance_penalty(c, derivative);
    const double fd = (clearance_penalty(c + h, unused) - clearance_penalty(c - h, unused)) / (2 * h);
    EXPECT_NEAR(derivative, fd, 1e-6 * (1 + std::abs(derivative))) << "c = " << c;
  }
  // Monotone: it keeps growing with the violation.
  double previous = -1.0, unused = 0.0;
  for (int k = 0; k <= 400; ++k) {
    const double value = clearance_penalty(-1.0 + 0.0125 * k, unused);
    EXPECT_GE(value, previous);
    previous = value;
  }
}

TEST(GradientField, PointForcesToTorquesEqualsTheSumOfPinocchioPointJacobiansTransposed) {
  std::mt19937 rng(52);
  std::uniform_real_distribution<double> u(-0.3, 0.3), force(-5.0, 5.0);
  for (int trial = 0; trial < 20; ++trial) {
    const Vec6 q = random_configuration(rng);
    RobotWorkspace ws = robot().make_workspace();
    robot().forward_kinematics(q, ws);
    const int n = 1 + trial;
    Eigen::Matrix3Xd points(3, n), forces(3, n);
    std::vector<std::size_t> joints(static_cast<std::size_t>(n));
    pinocchio::Model model = robot().model();  // plus one operational frame per test point
    std::vector<pinocchio::FrameIndex> frames;
    for (int m = 0; m < n; ++m) {
      const std::size_t joint = 1 + static_cast<std::size_t>(rng() % kArmDof);
      joints[static_cast<std::size_t>(m)] = joint;
      const Vec3 local(u(rng), u(rng), u(rng));
      points.col(m) = ws.data.oMi[joint].act(local);
      forces.col(m) = Vec3(force(rng), force(rng), force(rng));
      pinocchio::SE3 placement = pinocchio::SE3::Identity();
      placement.translation() = local;
      frames.push_back(
          model.addFrame(pinocchio::Frame("test_point_" + std::to_string(m), joint, placement, pinocchio::OP_FRAME)));
    }
    pinocchio::Data data(model);
    pinocchio::computeJointJacobians(model, data, q);
    pinocchio::updateFramePlacements(model, data);
    Vec6 reference = Vec6::Zero();
    for (int m = 0; m < n; ++m) {
      Eigen::Matrix<double, 6, Eigen::Dynamic> J = Eigen::Matrix<double, 6, Eigen::Dynamic>::Zero(6, model.nv);
      pinocchio::getFrameJacobian(model, data, frames[static_cast<std::size_t>(m)], pinocchio::LOCAL_WORLD_ALIGNED, J);
      ASSERT_LT((data.oMf[frames[static_cast<std::size_t>(m)]].translation() - points.col(m)).norm(), 1e-12);
      reference += J.topRows<3>().transpose() * forces.col(m);
    }
    const Vec6 tau = point_forces_to_torques(robot().joint_axes(), ws.data, points, forces, joints);
    EXPECT_LT((tau - reference).cwiseAbs().maxCoeff(), 1e-9) << "trial " << trial;
  }
}

TEST(GradientField, CollisionCostGradientMatchesFiniteDifferencesNearBoxes) {
  std::mt19937 rng(53);
  std::uniform_real_distribution<double> violation(0.05, 1.8);
  CollisionWorkspace ws(robot());
  const std::size_t n_spheres = robot().collision().spheres().size();
  ASSERT_GT(n_spheres, 10u);
  int checked = 0, kinks = 0;
  for (int trial = 0; trial < 60; ++trial) {
    const Vec6 q = random_configuration(rng);
    std::vector<Obstacle> obstacles = {box_near_sphere(rng, q, rng() % n_spheres, violation(rng))};
    if (trial % 3 == 0) obstacles.push_back(box_near_sphere(rng, q, rng() % n_spheres, violation(rng)));
    Vec6 g;
    const double cost = collision_cost(robot(), ws, q, 0.0, obstacles, g);
    ASSERT_GT(cost, 0.0) << "trial " << trial;
    ASSERT_GT(g.norm(), 0.0);
    // Where a step of h crosses a region boundary (nearest face, nearest obstacle) the cost has a
    // kink; two step sizes disagree there. Check the smooth majority to 1e-5.
    const Vec6 fd = fd_gradient(ws, q, 0.0, obstacles, 1e-6);
    const Vec6 fd_fine = fd_gradient(ws, q, 0.0, obstacles, 1e-7);
    if ((fd - fd_fine).norm() > 1e-5 * fd.norm()) {
      ++kinks;
      continue;
    }
    ++checked;
    EXPECT_LT((g - fd).norm() / g.norm(), 1e-5) << "trial " << trial;
  }
  EXPECT_GE(checked, 50);
  EXPECT_LE(kinks, 10);
}

TEST(GradientField, CollisionGradientIsMinusTheRepulsiveTorques) {
  std::mt19937 rng(54);
  CollisionWorkspace ws(robot());
  const std::size_t n_spheres = robot().collision().spheres().size();
  for (int trial = 0; trial < 20; ++trial) {
    const Vec6 q = random_configuration(rng);
    const std::vector<Obstacle> obstacles = {box_near_sphere(rng, q, rng() % n_spheres, 0.5)};
    Vec6 g;
    collision_cost(robot(), ws, q, 0.0, obstacles, g);
    // ws now holds the sphere centres and their forces.
    const Vec6 tau = point_forces_to_torques(robot().joint_axes(), ws.robot.data, ws.points, ws.forces, ws.joints);
    EXPECT_LT((g + tau).cwiseAbs().maxCoeff(), 1e-12);
    // A small step along the torques (descent) lowers the cost: the field pushes the arm away.
    Vec6 unused;
    const double before = collision_cost(robot(), ws, q, 0.0, obstacles, unused);
    const double after = collision_cost(robot(), ws, q + 1e-4 * tau / tau.norm(), 0.0, obstacles, unused);
    EXPECT_LT(after, before) << "trial " << trial;
  }
}

TEST(GradientField, FarObstaclesCostNothingAndTheCostFollowsTheObstacleMotion) {
  std::mt19937 rng(55);
  CollisionWorkspace ws(robot());
  const Vec6 q = random_configuration(rng);
  Obstacle far;
  far.motion = BodyMotion::fixed(Vec3(5.0, 5.0, 5.0));
  Vec6 g = Vec6::Constant(1.0);
  EXPECT_EQ(collision_cost(robot(), ws, q, 0.0, {far}, g), 0.0);
  EXPECT_TRUE(g == Vec6::Zero());
  g.setConstant(1.0);
  EXPECT_EQ(collision_cost(robot(), ws, q, 0.0, {}, g), 0.0);
  EXPECT_TRUE(g == Vec6::Zero());

  // The same box, static at the sphere versus arriving there at t = 2 s from far away.
  const Obstacle near = box_near_sphere(rng, q, 3, 0.7);
  const Vec3 there = near.motion.position(0.0);
  Eigen::Matrix<double, 2, 3> line;
  line.row(0) = (there + Vec3(3.0, 0.0, 0.0)).transpose();
  line.row(1) = there.transpose();
  Obstacle moving = near;
  moving.motion = BodyMotion(line, 0.0, 2.0);
  Vec6 g_static, g_moving;
  const double at_static = collision_cost(robot(), ws, q, 2.0, {near}, g_static);
  EXPECT_GT(at_static, 0.0);
  EXPECT_DOUBLE_EQ(collision_cost(robot(), ws, q, 2.0, {moving}, g_moving), at_static);
  EXPECT_LT((g_static - g_moving).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_EQ(collision_cost(robot(), ws, q, 0.0, {moving}, g_moving), 0.0);
}

TEST(GradientField, ObstaclesMarkedIgnoreGripperOnlyAffectArmSpheres) {
  RobotWorkspace rws = robot().make_workspace();
  Vec6 q;
  q << 0.0, -M_PI_2, M_PI_2, -M_PI_2, -M_PI_2, 0.0;
  const Pose tool = robot().tool_pose(q, rws);
  // A box between the open fingers, nearly as wide as the opening along the closing axis y_G: only
  // gripper spheres are near it, the wrist is more than 0.1 m away.
  Obstacle target;
  target.half_extents = Vec3(0.01, 0.035, 0.01);
  target.rotation = tool.linear();
  target.motion = BodyMotion::fixed(tool.translation());
  target.clearance_m = 0.01;
  target.gripper_clearance_m = 0.02;
  CollisionWorkspace ws(robot());
  Vec6 g;
  const double seen = collision_cost(robot(), ws, q, 0.0, {target}, g);
  EXPECT_GT(seen, 0.0);
  target.ignore_gripper = true;
  const double ignored = collision_cost(robot(), ws, q, 0.0, {target}, g);
  EXPECT_EQ(ignored, 0.0);
  EXPECT_TRUE(g == Vec6::Zero());
  // An arm-only clearance large enough to reach the wrist brings a cost back.
  target.clearance_m = 0.3;
  EXPECT_GT(collision_cost(robot(), ws, q, 0.0, {target}, g), 0.0);
}

TEST(GradientField, SphereGapsMeasureTheViolationAndStartOffsetsRemoveIt) {
  std::mt19937 rng(71);
  std::uniform_real_distribution<double> violation(0.2, 1.5);
  CollisionWorkspace ws(robot());
  const auto& spheres = robot().collision().spheres();
  int offset_checked = 0;
  for (int trial = 0; trial < 30; ++trial) {
    const Vec6 q = random_configuration(rng);
    const std::size_t m = rng() % spheres.size();
    const double v = violation(rng);
    std::vector<Obstacle> obstacles = {box_near_sphere(rng, q, m, v)};
    Obstacle& box = obstacles[0];
    std::vector<double> arm, gripper;
    sphere_gaps(robot(), ws, q, 0.0, obstacles, arm, gripper);
    const double s_f = spheres[m].gripper ? box.gripper_clearance_m : box.clearance_m;
    const double gap = spheres[m].gripper ? gripper[0] : arm[0];
    EXPECT_LE(gap, s_f * (1.0 - v) + 1e-9) << "trial " << trial;  // sphere m's gap, or a smaller one
    // Offsets that put every sphere just beyond its clearance leave no collision cost at q.
    box.distance_offset_m = std::max(0.0, box.clearance_m - arm[0] + 1e-4);
    box.gripper_distance_offset_m = std::max(0.0, box.gripper_clearance_m - gripper[0] + 1e-4);
    Vec6 g;
    EXPECT_EQ(collision_cost(robot(), ws, q, 0.0, obstacles, g), 0.0) << "trial " << trial;
    EXPECT_EQ(g.norm(), 0.0);
    // Half those offsets: a cost remains, and its gradient still matches finite differences.
    box.distance_offset_m *= 0.5;
    box.gripper_distance_offset_m *= 0.5;
    if (collision_cost(robot(), ws, q, 0.0, obstacles, g) == 0.0) continue;
    const Vec6 fd = fd_gradient(ws, q, 0.0, obstacles, 1e-6);
    const Vec6 fd_fine = fd_gradient(ws, q, 0.0, obstacles, 1e-7);
    if ((fd - fd_fine).norm() > 1e-5 * fd.norm()) continue;  // a kink (see above)
    ++offset_checked;
    EXPECT_LT((g - fd).norm() / g.norm(), 1e-5) << "trial " << trial;
  }
  EXPECT_GE(offset_checked, 15);
}
