#pragma once
// Planning requests shared by the planner's C++ tests.

#include "seqspa/planner.hpp"
#include "test_robot.hpp"

namespace seqspa::test {

// Settings without a wall-clock budget, so that results do not depend on the machine's load.
inline PlannerSettings deterministic_settings() {
  PlannerSettings s;
  s.time_budget_s = 0.0;
  return s;
}

// object_T_tool: approach straight down (z_G = -z_O), `height` above the object's origin, the
// closing axis turned by `yaw` about the object's z axis.
inline Pose top_pregrasp(double height, double yaw = 0.0) {
  Pose T = Pose::Identity();
  T.linear() = Eigen::AngleAxisd(yaw, Vec3::UnitZ()).toRotationMatrix() * Vec3(1.0, -1.0, -1.0).asDiagonal();
  T.translation() = Vec3(0.0, 0.0, height);
  return T;
}

constexpr double kPregraspHeight = 0.12;  // m above the target's origin

// A target in front of the robot, below and beside the home tool position, drifting slowly along
// world x on a straight line; no obstacles.
inline PlanRequest simple_request(int n_pregrasps = 1) {
  RobotWorkspace ws = robot().make_workspace();
  const Vec3 tool = robot().tool_pose(home(), ws).translation();
  const Vec3 start = tool + Vec3(-0.08, 0.05, -0.15 - kPregraspHeight);
  const Vec3 velocity(0.03, 0.0, 0.0);
  Eigen::Matrix<double, 2, 3> line;
  line.row(0) = start.transpose();
  line.row(1) = (start + 10.0 * velocity).transpose();
  PlanRequest r;
  r.start.q = home();
  r.t_now = 0.0;
  r.target.motion = BodyMotion(line, 0.0, 10.0);
  for (int k = 0; k < n_pregrasps; ++k) r.pregrasps.push_back(top_pregrasp(kPregraspHeight, 0.3 * k));
  return r;
}

}  // namespace seqspa::test
