// The planner's checks of configurations and trajectories against the obstacles and the arm itself
// (METHOD.md 9): OBB overlap, the grasp stages' first hit, a goal's clearance, the certified gaps, the
// validation sweep, and the clearance offsets of a start or goal inside an obstacle's clearance.
#include <pinocchio/algorithm/kinematics.hpp>

#include <algorithm>
#include <cmath>
#include <optional>

#include "seqspa/planner.hpp"

namespace seqspa {

bool Planner::in_collision(const Vec6& q, double t, const std::vector<Obstacle>& obstacles,
                           double inflation_m, RobotWorkspace& ws) const {
  pinocchio::forwardKinematics(robot_.model(), ws.data, q);
  const auto& bodies = robot_.collision().obbs();
  for (const auto& obstacle : obstacles) {
    const Obb box = obstacle.at(t);
    for (const auto& body : bodies) {
      if (body.gripper && obstacle.ignore_gripper) continue;
      if (boxes_overlap(placed_box(body.box, ws.data.oMi[body.joint]), box, inflation_m)) return true;
    }
  }
  return false;
}

double Planner::first_hit(const std::vector<Vec6>& qs, const std::vector<double>& times,
                          const std::vector<Obstacle>& obstacles, double inflation_m, RobotWorkspace& ws) const {
  for (std::size_t k = 0; k < qs.size(); ++k)
    if (in_collision(qs[k], times[k], obstacles, inflation_m, ws)) return times[k];
  return INFINITY;
}

double Planner::first_hit_along(const std::vector<Pose>& poses, const std::vector<double>& times,
                                const Vec6& seed, double t_from, const std::vector<Obstacle>& obstacles,
                                double inflation_m, RobotWorkspace& ws, bool any_hit) const {
  // The previous pose's branch answers a small step (no other branch comes that near, except where
  // branches meet at a singularity, and there they agree); a larger one takes the nearest of all.
  constexpr double kSmallStepRad = 0.2;
  Vec6 q = seed;
  int branch = -1;
  // (for any_hit, the configurations first: a hit lasts a while, so every 8th sample is checked
  // first, then every 4th, 2nd and the rest)
  std::vector<std::pair<std::size_t, Vec6>> path;
  // (an IK branch that folds the arm into itself blocks the stage too; in_collision placed the joints)
  // (and so does one whose elbow comes within min_abs_sin_elbow of straight: at the reach's edge the
  // tracker's DLS cannot follow the TCP path, and the arm swings off it)
  const auto hit = [&](const Vec6& q_k, double t_k) {
    return std::abs(std::sin(q_k[2])) < settings_.min_abs_sin_elbow ||
           in_collision(q_k, t_k, obstacles, inflation_m, ws) || self_blocked(q_k, ws);
  };
  for (std::size_t k = 0; k < poses.size(); ++k) {
    std::optional<Vec6> solution = branch >= 0 ? robot_.ik().solve_in_branch(poses[k], branch, q) : std::nullopt;
    if (!solution || (*solution - q).cwiseAbs().maxCoeff() > kSmallStepRad)
      solution = robot_.ik().solve_nearest(poses[k], q, Vec6::Ones(), &branch);
    // out of reach: the arm stays at the last configuration it could follow (the tracker stops at the
    // edge of the workspace), and is checked there at this pose's time
    if (solution) q = *solution;
    if (times[k] < t_from - 1e-9) continue;
    if (any_hit) {
      path.emplace_back(k, q);
    } else if (hit(q, times[k])) {
      return times[k];
    }
  }
  for (std::size_t stride = 8; stride >= 1; stride /= 2) {
    for (std::size_t i = 0; i < path.size(); i += stride) {
      if (stride < 8 && i % (2 * stride) == 0) continue;  // checked at the coarser stride
      if (hit(path[i].second, times[path[i].first])) return times[path[i].first];
    }
  }
  return INFINITY;
}

GoalClearance Planner::goal_clearance(const Vec6& q, double t, const std::vector<Obstacle>& obstacles,
                                     RobotWorkspace& ws) const {
  pinocchio::forwardKinematics(robot_.model(), ws.data, q);
  const CollisionModel& model = robot_.collision();
  const auto tool_fixed = [](std::size_t joint) { return joint == static_cast<std::size_t>(kArmDof); };
  // The largest per-axis excess of a point over the box: a lower bound of its distance to the box.
  const auto excess = [](const Obb& box, const Vec3& x) {
    return ((box.rotation.transpose() * (x - box.center)).cwiseAbs() - box.half_extents).maxCoeff();
  };
  // Blocked: a body nearer the box than the validation certifies (its OBB's gap, refined by its link's
  // hull): every trajectory ends here, so none to this goal could validate.
  const double margin = settings_.validation_margin_m, min_gap = settings_.validation_min_gap_m;
  bool blocked = false, arm_tight = false, tool_tight = false;
  for (const auto& obstacle : obstacles) {
    const Obb box = obstacle.at(t);
    for (std::size_t b = 0; b < model.obbs().size(); ++b) {
      const BodyObb& body = model.obbs()[b];
      if (body.gripper && obstacle.ignore_gripper) continue;
      const auto& M = ws.data.oMi[body.joint];
      const Vec3 center = M.rotation() * body.box.center + M.translation();
      if (excess(box, center) > body.box.half_extents.norm() + margin + min_gap) continue;
      if (body_gap(b, M, center, box) >= min_gap) continue;
      if (tool_fixed(body.joint)) return GoalClearance::ToolBlocked;
      blocked = true;
    }
    if (blocked) continue;
    for (const SphereGroup& group : model.sphere_groups()) {  // Tight: a sphere inside the clearance
      if (group.gripper && obstacle.ignore_gripper) continue;
      bool& tight = tool_fixed(group.joint) ? tool_tight : arm_tight;
      const double clearance = group.gripper ? obstacle.gripper_clearance_m : obstacle.clearance_m;
      const double offset = group.gripper ? obstacle.gripper_distance_offset_m : obstacle.distance_offset_m;
      const auto& M = ws.data.oMi[group.joint];
      if (tight || excess(box, M.rotation() * group.center + M.translation()) - group.radius + offset >= clearance)
        continue;
      for (std::size_t m = group.first; m < group.first + group.count && !tight; ++m) {
        const ControlSphere& sphere = model.spheres()[m];
        Vec3 normal;
        const double gap = box_signed_distance(box, M.rotation() * sphere.center + M.translation(), normal) -
                           sphere.radius + offset;
        tight = gap < clearance;
      }
    }
  }
  if (blocked || self_blocked(q, ws)) return GoalClearance::Blocked;  // (self: at this IK branch)
  if (arm_tight) return GoalClearance::Tight;
  return tool_tight ? GoalClearance::ToolTight : GoalClearance::Clear;
}

double Planner::self_gap(std::size_t pair, bool exact, double enough, RobotWorkspace& ws,
                         const coal::DistanceRequest* warm, const Vec6* q) const {
  const SelfCollisionModel& self = robot_.self_collision();
  const PlannerSettings& s = settings_;
  const double gap =
      self.gap_bound(ws.data, pair, enough + s.self_collision_margin_m, warm, q) - s.self_collision_margin_m;
  if (!exact || gap >= s.validation_min_gap_m) return gap;
  return self.exact_distance(ws.data, robot_.collision_geometry(), pair) - s.self_collision_margin_m;
}

bool Planner::self_touching(const Vec6& q, RobotWorkspace& ws) const {
  pinocchio::forwardKinematics(robot_.model(), ws.data, q);
  const SelfCollisionModel& self = robot_.self_collision();
  for (std::size_t p = 0; p < self.pairs().size(); ++p) {
    if (self.gap_bound(ws.data, p, 0.0) > 0.0) continue;
    if (self.exact_distance(ws.data, robot_.collision_geometry(), p) <= 0.0) return true;
  }
  return false;
}

bool Planner::self_blocked(const Vec6& q, RobotWorkspace& ws) const {
  const SelfCollisionModel& self = robot_.self_collision();
  const double least = settings_.self_collision_margin_m + settings_.validation_min_gap_m;  // as validation
  for (std::size_t p = 0; p < self.pairs().size(); ++p) {
    if (self.gap_bound(ws.data, p, least, nullptr, &q) < least) return true;
  }
  return false;
}

double Planner::clearance_bound(const Vec6& q, double t, const std::vector<Obstacle>& obstacles,
                                RobotWorkspace& ws) const {
  const PlannerSettings& s = settings_;
  pinocchio::forwardKinematics(robot_.model(), ws.data, q);
  double gap = INFINITY;
  for (const auto& obstacle : obstacles) {
    const Obb box = obstacle.at(t);
    for (std::size_t b = 0; b < robot_.collision().obbs().size(); ++b) {
      const BodyObb& body = robot_.collision().obbs()[b];
      if (body.gripper && obstacle.ignore_gripper) continue;
      const auto& M = ws.data.oMi[body.joint];
      const Vec3 center = M.rotation() * body.box.center + M.translation();
      const Vec3 excess = (box.rotation.transpose() * (center - box.center)).cwiseAbs() - box.half_extents;
      const double sphere_gap =
          excess.cwiseMax(0.0).norm() - body.box.half_extents.norm() - s.validation_margin_m;
      if (sphere_gap >= kSphereGapEnough) {
        gap = std::min(gap, sphere_gap);
        continue;
      }
      const double box_gap = body_gap(b, M, center, box);
      if (box_gap < s.validation_min_gap_m) return -1.0;
      gap = std::min(gap, box_gap);
    }
  }
  return gap;
}

double Planner::body_gap(std::size_t body, const pinocchio::SE3& M, const Vec3& center, const Obb& box) const {
  const BodyObb& obb = robot_.collision().obbs()[body];
  const double boxes = boxes_separation(placed_box(obb.box, M, center), box) - settings_.validation_margin_m;
  if (boxes >= settings_.validation_min_gap_m || hull_of_body_[body] < 0) return boxes;
  const SelfCollisionBody& link = robot_.self_collision().bodies()[static_cast<std::size_t>(hull_of_body_[body])];
  return std::max(boxes, hull_box_gap(link, M, box) - settings_.validation_margin_m);
}

PlanStatus Planner::validate(const UniformBspline& trajectory, const PlanRequest& request,
                             const Intersection& intersection, RobotWorkspace& ws) const {
  const PlannerSettings& s = settings_;
  const JointLimits& lim = robot_.limits();
  const ControlPoints& Q = trajectory.points();
  const double dt = trajectory.dt();
  // A non-finite optimum (overflowing costs) passes none of the comparisons below: reject it here.
  if (!Q.allFinite() || !std::isfinite(dt)) return PlanStatus::LimitViolation;
  // Limits through the convex hull of the control points and their differences.
  for (Eigen::Index i = 0; i < Q.cols(); ++i) {
    if ((Q.col(i).array() < lim.lower.array()).any() || (Q.col(i).array() > lim.upper.array()).any())
      return PlanStatus::LimitViolation;
  }
  const Vec6 v_cap = lim.velocity.cwiseMin(Vec6::Constant(s.limit_tolerance * s.max_velocity));
  const Vec6 a_cap = lim.acceleration.cwiseMin(Vec6::Constant(s.limit_tolerance * s.max_acceleration));
  for (Eigen::Index i = 0; i + 1 < Q.cols(); ++i) {
    if ((((Q.col(i + 1) - Q.col(i)) / dt).cwiseAbs().array() > v_cap.array()).any())
      return PlanStatus::LimitViolation;
  }
  for (Eigen::Index i = 0; i + 2 < Q.cols(); ++i) {
    const Vec6 a = (Q.col(i + 2) - 2.0 * Q.col(i + 1) + Q.col(i)) / (dt * dt);
    if ((a.cwiseAbs().array() > a_cap.array()).any()) return PlanStatus::LimitViolation;
  }
  // Terminal accuracy: pose and velocity of the tool at the end.
  const JointState end = trajectory.evaluate(trajectory.duration());
  const Pose reached = robot_.tool_pose(end.q, ws);
  const double angle = Eigen::AngleAxisd(reached.linear().transpose() * intersection.pregrasp.linear()).angle();
  const Mat6 J = robot_.frame_jacobian(end.q, robot_.tool_frame(), ws);
  const Vec3 tool_velocity = (J * end.qd).head<3>();
  if ((reached.translation() - intersection.pregrasp.translation()).norm() > s.terminal_position_tolerance_m ||
      angle > s.terminal_angle_tolerance_rad ||
      (tool_velocity - intersection.pregrasp_velocity).norm() > s.terminal_velocity_tolerance_mps) {
    return PlanStatus::TerminalMismatch;
  }
  // Collision sweep by conservative advancement: a sample at time t certifies [t, t + w] when every
  // point of the arm and of the obstacles moves less than the gap found at t (a bound of the arm's
  // speed from the control-point differences and the joints' lever arms, plus the obstacles' speed).
  // Gaps come from the bodies' bounding spheres, and from the exact separation of the boxes for a
  // body whose sphere comes within kSphereGapEnough of an obstacle; a gap below validation_min_gap_m
  // is not certified (the trajectory is rejected as colliding), which also bounds the samples.
  const double duration = trajectory.duration();
  // Most collisions come just before the meeting (the gripper closing in on the target's box): the
  // knots of that stretch are checked first, from the end back, for a quick rejection.
  for (int k = trajectory.segments(); k >= 0 && k * dt >= (1.0 - kEndFirstFraction) * duration; --k) {
    const double t = std::min(k * dt, duration);
    if (clearance_bound(trajectory.evaluate(t).q, request.t_now + t, request.obstacles, ws) < 0.0)
      return PlanStatus::Collision;
  }
  double obstacle_speed = 0.0;
  for (const auto& o : request.obstacles) obstacle_speed = std::max(obstacle_speed, o.motion.max_speed());
  const auto segment_joint_speed = [&](int m) {
    Vec6 v_max = Vec6::Zero();
    for (int i = m; i < m + 3; ++i) v_max = v_max.cwiseMax(((Q.col(i + 1) - Q.col(i)) / dt).cwiseAbs());
    return v_max;
  };
  // Self-collision in the same sweep: a pair's distance changes at most by the lever arms of the
  // joints between its links times their speeds. A pair whose hulls are already within the margin at
  // the start is measured on its meshes (hulls overlap where concave links do not touch).
  const SelfCollisionModel& self = robot_.self_collision();
  const std::size_t n_pairs = self.pairs().size();
  std::vector<char> on_meshes(n_pairs, 0);
  const Vec6 q_start = trajectory.evaluate(0.0).q;
  pinocchio::forwardKinematics(robot_.model(), ws.data, q_start);
  for (std::size_t p = 0; p < n_pairs; ++p) {
    on_meshes[p] = self_gap(p, false, s.validation_min_gap_m, ws, nullptr, &q_start) < s.validation_min_gap_m;
  }
  // Per pair, a lower bound of its gap carried from the sample that measured it (less the most it can
  // have closed since): a pair that cannot shorten the step is not measured again.
  std::vector<double> carried(n_pairs, -INFINITY), closing(n_pairs, 0.0);
  const std::vector<coal::DistanceRequest> warm(n_pairs, SelfCollisionModel::warm_request());  // GJK's last answers
  double t_previous = 0.0;
  for (double t = 0.0;;) {
    int m = static_cast<int>(t / dt);
    if ((m + 1) * dt <= t) ++m;  // t on a knot: the segment that starts there
    m = std::clamp(m, 0, trajectory.segments() - 1);
    const Vec6 q = trajectory.evaluate(t).q;
    const double gap = clearance_bound(q, request.t_now + t, request.obstacles, ws);
    if (gap < 0.0) return PlanStatus::Collision;
    const Vec6 v_max = segment_joint_speed(m);
    double window = std::min(gap / (v_max.dot(lever_arm_) + obstacle_speed + 1e-9), s.validation_max_step_s);
    for (std::size_t p = 0; p < n_pairs; ++p) {  // (clearance_bound placed the joints for t)
      carried[p] -= closing[p] * (t - t_previous);  // the last step stayed in the last sample's segment
      closing[p] = v_max.dot(self.pairs()[p].lever) + 1e-9;
      const double need = std::max(s.validation_min_gap_m, window * closing[p]);
      if (carried[p] >= need) {
        window = std::min(window, carried[p] / closing[p]);
        continue;
      }
      // a tabulated pair certifies the whole window at once: its two angles stay within the segment's
      // speed bound times the window
      const PairGapTable* table = self.table(p);
      if (table != nullptr && table->within(q, window * v_max[table->joint_a()], window * v_max[table->joint_b()]) -
                                      s.self_collision_margin_m >=
                                  s.validation_min_gap_m) {
        continue;
      }
      carried[p] = self_gap(p, on_meshes[p] != 0, need, ws, &warm[p], &q);
      if (carried[p] < s.validation_min_gap_m) return PlanStatus::SelfCollision;
      window = std::min(window, carried[p] / closing[p]);
    }
    t_previous = t;
    if (t >= duration) break;
    // Stay within the segment whose speed bound is used (at least a minimal step forward).
    const double next = std::min(t + window, m + 1 < trajectory.segments() ? (m + 1) * dt : duration);
    t = std::min(duration, std::max(next, t + 1e-6));
  }
  return PlanStatus::Ok;
}

bool Planner::offset_clearance_at(const Vec6& q, double t, std::vector<Obstacle>& obstacles,
                                  CollisionWorkspace& ws) const {
  std::vector<double> arm, gripper;
  sphere_gaps(robot_, ws, q, t, obstacles, arm, gripper);
  bool changed = false;
  for (std::size_t k = 0; k < obstacles.size(); ++k) {
    Obstacle& o = obstacles[k];
    const double arm_offset = o.clearance_m - arm[k] + kOffsetSlack;
    const double gripper_offset = o.gripper_clearance_m - gripper[k] + kOffsetSlack;
    if (arm[k] < o.clearance_m && arm_offset > o.distance_offset_m) {
      o.distance_offset_m = arm_offset;
      changed = true;
    }
    if (gripper[k] < o.gripper_clearance_m && gripper_offset > o.gripper_distance_offset_m) {
      o.gripper_distance_offset_m = gripper_offset;
      changed = true;
    }
  }
  return changed;
}

std::optional<PlanRequest> Planner::offset_start_clearance(const PlanRequest& request,
                                                           CollisionWorkspace& ws) const {
  std::vector<double> arm, gripper;  // copy the request only when some start sphere is inside a clearance
  sphere_gaps(robot_, ws, request.start.q, request.t_now, request.obstacles, arm, gripper);
  bool inside = false;
  for (std::size_t k = 0; k < request.obstacles.size(); ++k) {
    const Obstacle& o = request.obstacles[k];
    inside = inside || arm[k] < o.clearance_m || gripper[k] < o.gripper_clearance_m;
  }
  if (!inside) return std::nullopt;
  PlanRequest offset = request;
  offset_clearance_at(request.start.q, request.t_now, offset.obstacles, ws);
  return offset;
}

}  // namespace seqspa
