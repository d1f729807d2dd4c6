// The optimizer's initial guesses besides the min-jerk spline: through a raised arm at mid-time, with
// the tool held back along its approach axis, along a sampled (RRT-Connect) path, and a blend of the
// first two toward the plain spline that keeps the planning limits.
#include <algorithm>
#include <cmath>

#include "seqspa/intersection.hpp"
#include "seqspa/planner.hpp"
#include "seqspa/rrt_connect.hpp"

namespace seqspa {

Eigen::Matrix<double, kArmDof, Eigen::Dynamic> Planner::lifted_knots(
    const Eigen::Matrix<double, kArmDof, Eigen::Dynamic>& knots, const Intersection& hit) const {
  // At mid-time the upper arm stands vertical (q2 = -pi/2, the nearest turn) and the elbow bends
  // at most lifted_elbow_rad; the bump 64 s^3 (1 - s)^3 keeps the end states (position, velocity,
  // acceleration) and peaks at s = 1/2.
  Vec6 mid;
  for (int j = 0; j < kArmDof; ++j) mid[j] = hit.primitives[j].position(0.5 * hit.duration);
  Vec6 raise = Vec6::Zero();
  raise[1] = std::remainder(-0.5 * M_PI - mid[1], 2.0 * M_PI);
  raise[2] = std::copysign(std::min(std::abs(mid[2]), settings_.lifted_elbow_rad), mid[2]) - mid[2];
  Eigen::Matrix<double, kArmDof, Eigen::Dynamic> lifted = knots;
  const Eigen::Index K = knots.cols() - 1;
  for (Eigen::Index m = 0; m <= K; ++m) {
    const double u = static_cast<double>(m) / static_cast<double>(K);
    lifted.col(m) += 64.0 * std::pow(u * (1.0 - u), 3) * raise;
  }
  return lifted;
}

ControlPoints Planner::blend_within_limits(const ControlPoints& base, const ControlPoints& other, double dt) const {
  // Velocities and accelerations of the control points are linear in alpha: |d0 + alpha d1| <= cap.
  const PlannerSettings& s = settings_;
  const ControlPoints delta = other - base;
  double alpha = 1.0;
  const auto bound = [&alpha](double d0, double d1, double cap) {
    if (std::abs(d0) > cap) return;  // already beyond the cap in the base: not this blend's doing
    if (d1 > 0.0) alpha = std::min(alpha, (cap - d0) / d1);
    if (d1 < 0.0) alpha = std::min(alpha, (cap + d0) / -d1);
  };
  for (Eigen::Index i = 0; i + 1 < base.cols(); ++i) {
    for (int j = 0; j < kArmDof; ++j) {
      bound((base(j, i + 1) - base(j, i)) / dt, (delta(j, i + 1) - delta(j, i)) / dt, s.max_velocity);
      if (i + 2 < base.cols()) {
        const double d0 = (base(j, i + 2) - 2.0 * base(j, i + 1) + base(j, i)) / (dt * dt);
        const double d1 = (delta(j, i + 2) - 2.0 * delta(j, i + 1) + delta(j, i)) / (dt * dt);
        bound(d0, d1, s.max_acceleration);
      }
    }
  }
  return base + std::max(0.0, alpha) * delta;
}

Eigen::Matrix<double, kArmDof, Eigen::Dynamic> Planner::approach_knots(
    const Eigen::Matrix<double, kArmDof, Eigen::Dynamic>& knots, const Intersection& hit,
    RobotWorkspace& ws) const {
  // The joint step dq that moves the tool back by approach_guess_backoff_m along its approach axis
  // at the goal (damped least squares), weighted by the bump u^a (1 - u)^3 (end states kept) that
  // peaks at u* = 1 - lead / T (a = 3 u* / (1 - u*), u* >= 1/2).
  const PlannerSettings& s = settings_;
  Vec6 twist;
  twist << -s.approach_guess_backoff_m * hit.pregrasp.linear().col(2), Vec3::Zero();
  const Vec6 dq = dls_joint_velocity(robot_, ws, hit.q_goal, twist, s.dls_damping);
  const double peak = std::max(0.5, 1.0 - s.approach_guess_lead_s / hit.duration);
  const double a = 3.0 * peak / (1.0 - peak);
  const double height = std::pow(peak, a) * std::pow(1.0 - peak, 3.0);
  Eigen::Matrix<double, kArmDof, Eigen::Dynamic> held = knots;
  const Eigen::Index K = knots.cols() - 1;
  for (Eigen::Index m = 1; m < K; ++m) {
    const double u = static_cast<double>(m) / static_cast<double>(K);
    held.col(m) += (std::pow(u, a) * std::pow(1.0 - u, 3.0) / height) * dq;
  }
  return held;
}

std::optional<Eigen::Matrix<double, kArmDof, Eigen::Dynamic>> Planner::sampled_knots(
    const PlanRequest& request, const Intersection& hit, const std::vector<Obstacle>& obstacles, int K,
    RobotWorkspace& ws) const {
  const PlannerSettings& s = settings_;
  const Vec6& q0 = request.start.q;
  const Vec6& q_goal = hit.q_goal;
  // A configuration's time: the start's plus the duration times its share of the way (by joint-space
  // distance to both ends), when the trajectory passes it at about that share.
  const ConfigurationFree free = [&](const Vec6& q) {
    const double to_start = (q - q0).norm(), to_goal = (q - q_goal).norm();
    const double share = to_start + to_goal > 0 ? to_start / (to_start + to_goal) : 0.0;
    if (std::abs(std::sin(q[2])) < s.min_abs_sin_elbow) return false;  // keep off the straight elbow
    return !in_collision(q, request.t_now + share * hit.duration, obstacles, s.sampled_guess_inflation_m, ws) &&
           !self_blocked(q, ws);  // (in_collision placed the joints)
  };
  const JointLimits& limits = robot_.limits();
  const Vec6 spread = Vec6::Constant(s.sampled_guess_spread_rad);
  const Vec6 lower = q0.cwiseMin(q_goal) - spread, upper = q0.cwiseMax(q_goal) + spread;
  RrtSettings rrt;
  rrt.max_samples = s.sampled_guess_samples;
  rrt.time_budget_s = s.sampled_guess_time_budget_s;
  rrt.seed = s.sampled_guess_seed;
  const std::optional<std::vector<Vec6>> path =
      rrt_connect(q0, q_goal, lower.cwiseMax(limits.lower), upper.cwiseMin(limits.upper), free, rrt);
  if (!path || path->size() <= 2) return std::nullopt;  // none, or the straight line the plain guess is near
  // The knots along the path at the min-jerk share of its length, 10 u^3 - 15 u^4 + 6 u^5 at u = m / K.
  std::vector<double> length(path->size(), 0.0);
  for (std::size_t i = 1; i < path->size(); ++i) length[i] = length[i - 1] + ((*path)[i] - (*path)[i - 1]).norm();
  Eigen::Matrix<double, kArmDof, Eigen::Dynamic> knots(kArmDof, K + 1);
  std::size_t edge = 1;
  for (int m = 0; m <= K; ++m) {
    const double u = static_cast<double>(m) / K;
    const double at = length.back() * u * u * u * (10.0 - 15.0 * u + 6.0 * u * u);
    while (edge + 1 < path->size() && length[edge] < at) ++edge;
    const double span = length[edge] - length[edge - 1];
    const double w = span > 0 ? std::clamp((at - length[edge - 1]) / span, 0.0, 1.0) : 1.0;
    knots.col(m) = (*path)[edge - 1] + w * ((*path)[edge] - (*path)[edge - 1]);
  }
  return knots;
}

}  // namespace seqspa
