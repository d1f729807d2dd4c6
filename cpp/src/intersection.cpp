#include "seqspa/intersection.hpp"

#include <Eigen/Cholesky>

#include <cmath>
#include <functional>
#include <optional>

namespace seqspa {

Vec6 dls_joint_velocity(const RobotModel& robot, RobotWorkspace& ws, const Vec6& q, const Vec6& twist,
                        double damping) {
  const Mat6 J = robot.frame_jacobian(q, robot.tool_frame(), ws);
  const Mat6 JtJ = J.transpose() * J + damping * damping * Mat6::Identity();
  // (symmetric positive definite for damping > 0: Cholesky; without damping a singular J needs LDLT)
  const Vec6 rhs = J.transpose() * twist;
  const Eigen::LLT<Mat6> llt(JtJ);
  return llt.info() == Eigen::Success ? Vec6(llt.solve(rhs)) : Vec6(JtJ.ldlt().solve(rhs));
}

Pose TargetState::pose_at(double t, double t_now) const {
  Pose X = Pose::Identity();
  const double turn = yaw_rate() * (t - t_now);
  X.linear() = turn == 0.0 ? rotation : Mat3(Eigen::AngleAxisd(turn, Vec3::UnitZ()).toRotationMatrix() * rotation);
  X.translation() = motion.position(t);
  return X;
}

Vec6 TargetState::point_twist(const Vec3& lever, double t) const {
  const Vec3 omega(0.0, 0.0, yaw_rate());
  Vec6 twist;
  twist << velocity_at(t) + omega.cross(lever), omega;
  return twist;
}

namespace {

// Added to the score of a goal that is only Tight, so that the search takes any Clear meeting time
// over it and compares Tight ones among themselves.
constexpr double kTightGoalPenalty = 1e6;
// Added to the score of a meeting after TargetState::latest_arrival: any meeting time before it wins
// (even a Tight one), and late ones compare among themselves.
constexpr double kLateMeetingPenalty = 1e7;

// The IK solution for `pregrasp` nearest `seed`: the branch of the previous sample if it gives an
// acceptable one, else the nearest acceptable of all branches (updating `branch`).
std::optional<Vec6> pick_ik(const RobotModel& robot, const Pose& pregrasp, const Vec6& seed, int& branch,
                            const std::function<bool(const Vec6&)>& acceptable) {
  std::optional<Vec6> q = branch >= 0 ? robot.ik().solve_in_branch(pregrasp, branch, seed) : std::nullopt;
  if (q && acceptable(*q)) return q;
  q.reset();
  UrIk::Solutions solutions;
  UrIk::Branches branches;
  const int n = robot.ik().solve_all(pregrasp, solutions, branches, seed[5]);
  double best_distance = INFINITY;
  for (int k = 0; k < n; ++k) {
    Vec6 shifted = solutions[k];
    if (!robot.ik().shift_towards(shifted, seed) || !acceptable(shifted)) continue;
    const double distance = (shifted - seed).squaredNorm();
    if (distance < best_distance) {
      best_distance = distance;
      q = shifted;
      branch = branches[k];
    }
  }
  return q;
}

// Scores meeting time T; fills `candidate` when the sample is reachable and, if its score beats
// `best_score`, also checks feasibility. Returns false when IK fails at T. The goal's collision check
// (the expensive part) runs last, only for a sample that would win; if the followed branch's goal is
// not Clear there, the best-scoring branch that is (else the best one not Blocked) is taken instead.
bool try_meeting_time(const RobotModel& robot, RobotWorkspace& ws, const JointState& start, double t_now,
                      const TargetState& target, const Pose& object_T_tool, const PlannerSettings& s, double T,
                      Vec6& seed, int& branch, double best_score, const GoalCheck& goal_ok,
                      Intersection& candidate) {
  const double t = t_now + T;
  const Pose world_T_object = target.pose_at(t, t_now);
  const Pose pregrasp = world_T_object * object_T_tool;
  const auto away_from_singularity = [&](const Vec6& q) { return std::abs(std::sin(q[4])) >= s.min_abs_sin_wrist; };
  std::optional<Vec6> q = pick_ik(robot, pregrasp, seed, branch, away_from_singularity);
  if (!q) return false;
  // the pregrasp's twist, turning with the target
  const Vec6 tool_twist = target.point_twist(pregrasp.translation() - world_T_object.translation(), t);
  std::array<MinJerkAxis, kArmDof> primitives;
  Vec6 qd;
  const double v_cap = s.intersection_feasibility * s.max_velocity;
  const double a_cap = s.intersection_feasibility * s.max_acceleration;
  const JointLimits& limits = robot.limits();
  // Score of goal q (sets qd, primitives); whether it is within the limits (only checked for a score
  // that could win: false otherwise).
  const auto score_of = [&](const Vec6& goal, double& score) {
    qd = dls_joint_velocity(robot, ws, goal, tool_twist, s.dls_damping);
    score = s.intersection_time_weight * T + (t > target.latest_arrival ? kLateMeetingPenalty : 0.0);
    for (int j = 0; j < kArmDof; ++j) {
      primitives[j] = min_jerk_free_end(start.q[j], start.qd[j], start.qdd[j], goal[j], qd[j], T);
      score += primitives[j].cost();
    }
    if (score >= best_score && !s.intersection_earliest) return false;
    for (int j = 0; j < kArmDof; ++j) {
      if (std::abs(qd[j]) > v_cap || goal[j] < limits.lower[j] || goal[j] > limits.upper[j] ||
          primitives[j].max_abs_acceleration() > a_cap || !primitives[j].velocity_within(v_cap))
        return false;
    }
    return true;
  };
  candidate.found = false;
  candidate.tight = false;
  double score = 0.0;
  bool within_limits = score_of(*q, score);
  candidate.score = score;
  if (score >= best_score && !s.intersection_earliest) {
    seed = *q;
    return true;  // cannot win: skip the checks
  }
  // The best-scoring branch at this sample whose goal is Clear, else the best one not Blocked.
  const auto best_branch_goal = [&](int& chosen_branch, bool& tight) -> std::optional<Vec6> {
    UrIk::Solutions solutions;
    UrIk::Branches branches;
    const int n = robot.ik().solve_all(pregrasp, solutions, branches, seed[5]);
    std::array<std::pair<double, int>, UrIk::kMaxSolutions> order;
    int count = 0;
    for (int k = 0; k < n; ++k) {
      double branch_score = 0.0;
      // (score_of is false for a branch out of the limits or one whose score cannot win)
      if (!robot.ik().shift_towards(solutions[k], start.q) || !away_from_singularity(solutions[k]) ||
          !score_of(solutions[k], branch_score))
        continue;
      int i = count++;  // insertion keeps `order` sorted by score
      for (; i > 0 && order[i - 1].first > branch_score; --i) order[i] = order[i - 1];
      order[i] = {branch_score, k};
    }
    int fallback = -1;
    for (int i = 0; i < count; ++i) {
      const int k = order[i].second;
      const GoalClearance level = goal_ok(solutions[k], t);
      if (level == GoalClearance::Clear) {
        chosen_branch = branches[k];
        tight = false;
        return solutions[k];
      }
      if ((level == GoalClearance::Tight || level == GoalClearance::ToolTight) && fallback < 0) fallback = k;
    }
    if (fallback < 0) return std::nullopt;
    chosen_branch = branches[fallback];
    tight = true;
    return solutions[fallback];
  };
  const GoalClearance level = goal_ok && within_limits ? goal_ok(*q, t) : GoalClearance::Clear;
  if (level == GoalClearance::ToolBlocked) return true;  // the tool itself collides: no branch helps
  if (level == GoalClearance::ToolTight) {
    candidate.tight = true;  // every branch is at least as tight: keep the followed one
  } else if (level != GoalClearance::Clear) {
    q = best_branch_goal(branch, candidate.tight);
    if (!q) return true;  // reachable, but every branch within the limits collides: not a candidate
    within_limits = score_of(*q, score);  // (re)sets qd and the primitives for this goal
  }
  if (candidate.tight) score += kTightGoalPenalty;  // any Clear meeting time beats every Tight one
  candidate.score = score;
  seed = *q;
  if (!within_limits || (score >= best_score && !s.intersection_earliest)) return true;
  candidate.found = true;
  candidate.branch = branch;
  candidate.duration = T;
  candidate.q_goal = *q;
  candidate.qd_goal = qd;
  for (int j = 0; j < kArmDof; ++j) candidate.qdd_goal[j] = primitives[j].acceleration(T);
  candidate.pregrasp = pregrasp;
  candidate.pregrasp_velocity = tool_twist.head<3>();
  candidate.primitives = primitives;
  return true;
}

}  // namespace

Intersection find_intersection(const RobotModel& robot, RobotWorkspace& ws, const JointState& start,
                               double t_now, const TargetState& target, const Pose& object_T_tool,
                               const PlannerSettings& s, const GoalCheck& goal_ok, bool refine) {
  // Coarse pass every intersection_coarse_steps steps (then, with `refine`, the fine pass of
  // refine_intersection). The coarse pass stops once IK has failed intersection_ik_failures_to_stop
  // times in a row after a success (the target is leaving the workspace), or intersection_patience_s
  // after the best time so far while the score rises.
  Intersection best;
  best.score = INFINITY;
  const double coarse = s.intersection_coarse_steps * s.intersection_step_s;
  Vec6 seed = start.q;
  int branch = -1;
  bool had_success = false;
  int failures = 0, samples = 0;
  Intersection candidate;
  // The stop rule compares scores without the Tight penalty.
  const auto raw_score = [](const Intersection& i) { return i.score - (i.tight ? kTightGoalPenalty : 0.0); };
  for (double T = s.intersection_t_min_s; T <= s.intersection_t_max_s + 1e-9; T += coarse) {
    ++samples;
    if (!try_meeting_time(robot, ws, start, t_now, target, object_T_tool, s, T, seed, branch, best.score,
                          goal_ok, candidate)) {
      if (had_success && ++failures >= s.intersection_ik_failures_to_stop) break;
      continue;
    }
    had_success = true;
    failures = 0;
    if (candidate.found && candidate.score < best.score) {
      best = candidate;
      if (s.intersection_earliest) break;
    }
    if (best.found && T > best.duration + s.intersection_patience_s && raw_score(candidate) > raw_score(best)) break;
  }
  best.refined = !best.found || s.intersection_earliest;
  if (!best.found) best.score = 0.0;
  best.samples = samples;
  if (refine) refine_intersection(robot, ws, start, t_now, target, object_T_tool, s, goal_ok, best);
  return best;
}

void refine_intersection(const RobotModel& robot, RobotWorkspace& ws, const JointState& start, double t_now,
                         const TargetState& target, const Pose& object_T_tool, const PlannerSettings& s,
                         const GoalCheck& goal_ok, Intersection& best) {
  if (best.refined) return;
  const double center = best.duration;
  const int coarse_branch = best.branch;
  const Vec6 coarse_goal = best.q_goal;
  int samples = best.samples;
  Intersection candidate;
  // Halving steps around the best offset so far: +-2 then +-1 of a 3-step window (4 samples, not 6).
  int best_k = 0;
  for (int step = (fine_steps(s) + 1) / 2; step >= 1; step /= 2) {
    const int around = best_k;
    for (const int k : {around - step, around + step}) {
      const double T = center + k * s.intersection_step_s;
      if (std::abs(k) > fine_steps(s) || T < s.intersection_t_min_s - 1e-9 || T > s.intersection_t_max_s + 1e-9)
        continue;
      ++samples;
      Vec6 fine_seed = coarse_goal;
      int fine_branch = coarse_branch;
      if (try_meeting_time(robot, ws, start, t_now, target, object_T_tool, s, T, fine_seed, fine_branch,
                           best.score, goal_ok, candidate) &&
          candidate.found && candidate.score < best.score) {
        best = candidate;
        best_k = k;
      }
    }
  }
  best.refined = true;
  best.samples = samples;
}

}  // namespace seqspa
