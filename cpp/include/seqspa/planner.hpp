#pragma once
// Multi-pregrasp motion generation (METHOD.md 7-9): for each pregrasp, intersection estimate ->
// B-spline from the primitives -> L-BFGS on the gradient-field cost -> independent validation; the
// fastest valid trajectory wins.

#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "seqspa/gradient_field.hpp"
#include "seqspa/grasp_stages.hpp"
#include "seqspa/intersection.hpp"
#include "seqspa/lbfgs.hpp"
#include "seqspa/obstacles.hpp"
#include "seqspa/trajectory_cost.hpp"

namespace seqspa {

enum class PlanStatus {
  Ok,                ///< valid: collision-free (OBB check), within limits, reaches the pregrasp
  NoIntersection,    ///< no meeting time with a reachable, feasible pregrasp
  StartInCollision,  ///< the start configuration already overlaps an obstacle, or the arm touches itself
  Collision,         ///< the optimized trajectory still collides (local minimum)
  LimitViolation,    ///< joint position, velocity or acceleration limits broken
  TerminalMismatch,  ///< the end state misses the pregrasp pose or velocity
  NotPlanned,        ///< an intersection exists, but a valid candidate that it cannot beat was found
                     ///< first (PlannerSettings::plan_all = false); its trajectory is not optimized, and
                     ///< its meeting time may be the coarse search's (Intersection::refined)
  StageCollision,    ///< the meeting is reachable, but APPROACH, CLOSE or LIFT after it would hit a box
                     ///< (PlanRequest::stages); not optimized
  SelfCollision,     ///< the optimized trajectory brings two links of the arm too close (local minimum)
};
std::string to_string(PlanStatus status);

/// One planning problem: the arm's state at absolute time t_now (s), the target's predicted motion,
/// the pregrasps (object_T_tool, gripper open) to try, and the obstacles with their motions.
struct PlanRequest {
  JointState start;
  double t_now = 0.0;
  TargetState target;
  std::vector<Pose> pregrasps;
  std::vector<Obstacle> obstacles;
  GraspStages stages;  ///< checked at each candidate's meeting before it is optimized (inactive: no boxes)
};

/// The outcome for one pregrasp.
struct Candidate {
  PlanStatus status = PlanStatus::NoIntersection;
  std::size_t pregrasp_index = 0;
  Intersection intersection;
  UniformBspline trajectory;  ///< t = 0 at t_now; empty unless an intersection was found
  CostBreakdown cost;
  LbfgsStop stop = LbfgsStop::Iterations;
  int iterations = 0;
  int evaluations = 0;
  double solve_time_s = 0.0;         ///< wall time of this candidate, s
  double intersection_time_s = 0.0;  ///< of which the intersection search, s
  double optimization_time_s = 0.0;  ///< of which L-BFGS (and its restart), s
  double validation_time_s = 0.0;    ///< of which validation, s
  double stage_check_time_s = 0.0;   ///< of which the grasp-stage check, s
  double arrival_time = 0.0;  ///< absolute meeting time t_now + T*, s
};

struct PlanResult {
  std::vector<Candidate> candidates;  ///< one per pregrasp, in request order
  int best = -1;                      ///< index of the earliest valid arrival, -1 if none
  double wall_time_s = 0.0;
};

/// Preallocated per-thread state of the planner.
struct PlannerWorkspace {
  PlannerWorkspace(const RobotModel& robot, const PlannerSettings& settings)
      : robot(robot.make_workspace()), collision(robot), cost(robot, settings) {}
  RobotWorkspace robot;
  CollisionWorkspace collision;  // goal checks of the intersection search, clearance offsets
  std::vector<Obstacle> obstacles;  // the request's, with the current candidate's goal offsets
  std::vector<double> stage_times;  // the grasp-stage check's goal times, s
  std::vector<Pose> stage_goals;    // ... and TCP goals
  TrajectoryCost cost;
  Lbfgs lbfgs;
};

class Planner {
 public:
  /// Throws Error for settings out of range.
  Planner(const RobotModel& robot, const PlannerSettings& settings);
  Planner(const Planner&) = delete;  // its workspaces refer to its settings
  Planner& operator=(const Planner&) = delete;

  const PlannerSettings& settings() const { return settings_; }
  const RobotModel& robot() const { return robot_; }

  /// Finds the fastest valid trajectory over the pregrasps (settings.threads threads). With
  /// settings.plan_all every candidate is optimized; otherwise candidates are optimized in order of
  /// their meeting time, and those that can no longer win (a valid one arrives more than 0.05 s
  /// earlier, or one within 0.05 s comes earlier in the request) stay NotPlanned: same winner, less work.
  /// Throws Error for invalid input (non-finite or out-of-limit start, bad obstacles, no pregrasps).
  PlanResult plan(const PlanRequest& request) const;

  /// Plans pregrasp `index` of a request already checked by validate_request.
  Candidate plan_one(const PlanRequest& request, std::size_t index, PlannerWorkspace& ws) const;

  /// The intersection search of pregrasp `index` (status NoIntersection, or NotPlanned until optimized);
  /// without `refine`, only its coarse pass (refine() or optimize() run the fine pass).
  Candidate intersect(const PlanRequest& request, std::size_t index, PlannerWorkspace& ws,
                      bool refine = true) const;

  /// The fine pass of a candidate's intersection search, if it has not run (updates arrival_time).
  void refine(const PlanRequest& request, Candidate& candidate, PlannerWorkspace& ws) const;

  /// The grasp-stage check of a candidate whose intersection was found (refined first): true, with
  /// status StageCollision, when APPROACH, CLOSE or LIFT after its meeting hit one of request.stages'
  /// boxes (their goals followed through IK from the goal, link OBBs grown by stages.margin_m).
  bool stages_blocked(const PlanRequest& request, Candidate& candidate, PlannerWorkspace& ws) const;

  /// Later meetings for a candidate whose meeting's stages are blocked: up to stage_retries times, the
  /// earliest feasible meeting from stage_retry_step_s after the last one, until its stages are clear
  /// (true: the candidate, met then, may be optimized) or it can no longer win (`can_win`, if given),
  /// has no meeting left, or the retries are spent (false; status StageCollision).
  bool meet_later(const PlanRequest& request, Candidate& candidate, PlannerWorkspace& ws,
                  const std::function<bool(const Candidate&)>& can_win = nullptr) const;

  /// Spline fit, L-BFGS and validation of a candidate whose intersection was found (refined first);
  /// `rescue`: again, with the rescue's effort (PlannerSettings::rescue_max_iterations), from the guesses.
  void optimize(const PlanRequest& request, Candidate& candidate, PlannerWorkspace& ws, bool rescue = false) const;

  /// When no candidate is valid: the optimized ones that failed (collision, self-collision, limits)
  /// optimized again with the rescue's effort, in order of arrival, while they can still win.
  void rescue(const PlanRequest& request, std::vector<Candidate>& candidates, PlannerWorkspace& ws) const;

  /// Throws Error naming the offending field.
  void validate_request(const PlanRequest& request) const;

  /// The knots of the lifted second guess: `knots` (the min-jerk path, kArmDof x (K + 1)) raised at
  /// mid-time (PlannerSettings::lifted_guess).
  Eigen::Matrix<double, kArmDof, Eigen::Dynamic> lifted_knots(
      const Eigen::Matrix<double, kArmDof, Eigen::Dynamic>& knots, const Intersection& hit) const;

  /// base + alpha (other - base) with the largest alpha in [0, 1] that keeps the control points'
  /// velocities and accelerations within max_velocity and max_acceleration (where base is).
  ControlPoints blend_within_limits(const ControlPoints& base, const ControlPoints& other, double dt) const;

  /// The knots of the approach-axis guess: `knots` plus a bump that holds the tool back by
  /// approach_guess_backoff_m along the pregrasp's approach axis approach_guess_lead_s before the end.
  Eigen::Matrix<double, kArmDof, Eigen::Dynamic> approach_knots(
      const Eigen::Matrix<double, kArmDof, Eigen::Dynamic>& knots, const Intersection& hit,
      RobotWorkspace& ws) const;

  /// The knots (kArmDof x (K + 1)) of the sampled guess: an RRT-Connect path from the start to the
  /// goal among `obstacles` (each configuration checked at the time the trajectory would pass it, link
  /// OBBs grown by sampled_guess_inflation_m, the arm against itself, the elbow min_abs_sin_elbow off
  /// straight), followed at the min-jerk pace;
  /// nullopt when none was found or the straight line is free.
  std::optional<Eigen::Matrix<double, kArmDof, Eigen::Dynamic>> sampled_knots(
      const PlanRequest& request, const Intersection& hit, const std::vector<Obstacle>& obstacles, int K,
      RobotWorkspace& ws) const;

  /// A copy of the request whose obstacles get distance offsets where the start's spheres lie inside
  /// their clearance; nullopt when none does.
  std::optional<PlanRequest> offset_start_clearance(const PlanRequest& request, CollisionWorkspace& ws) const;

  /// Raises the obstacles' distance offsets so that every sphere at q (time t, s) lies just beyond
  /// its clearance (offset = clearance - gap + kOffsetSlack, never lowered); true if any changed.
  bool offset_clearance_at(const Vec6& q, double t, std::vector<Obstacle>& obstacles, CollisionWorkspace& ws) const;

  /// An offset end's gap counts as this much beyond the clearance, m.
  static constexpr double kOffsetSlack = 0.001;

  /// A body whose bounding sphere keeps this far from an obstacle (beyond the margin) is certified by
  /// the sphere's gap; nearer, by the exact separation of the boxes, m.
  static constexpr double kSphereGapEnough = 0.02;

  /// The validation's sweep first checks the knots of this last fraction of the trajectory, from its
  /// end back [R]: on the request corpus 9 in 10 rejected trajectories collide there (mean at 0.89 of
  /// the duration), the left finger against the target's box, after ~150 samples of the sweep.
  static constexpr double kEndFirstFraction = 0.3;

  /// The independent validation of METHOD 9: limits, terminal accuracy, and an OBB sweep by
  /// conservative advancement (each sample certifies the time its gap covers; knots near the end first).
  PlanStatus validate(const UniformBspline& trajectory, const PlanRequest& request,
                      const Intersection& intersection, RobotWorkspace& ws) const;

  /// A lower bound (m) of self-collision pair p's distance beyond self_collision_margin_m at the joint
  /// placements in ws.data (SelfCollisionModel::gap_bound: the cheapest bound that reaches `enough`, m);
  /// with `exact`, the meshes' distance where that bound is below validation_min_gap_m.
  double self_gap(std::size_t pair, bool exact, double enough, RobotWorkspace& ws,
                  const coal::DistanceRequest* warm = nullptr, const Vec6* q = nullptr) const;

  /// True when two checked links of the arm at q (rad) touch (their meshes, where the hulls do).
  bool self_touching(const Vec6& q, RobotWorkspace& ws) const;

  /// True when the hulls of some checked pair of links at q (rad; its joint placements in ws.data) come within
  /// self_collision_margin_m + validation_min_gap_m, the least gap validation certifies (conservative
  /// where concave links' hulls overlap and their meshes do not).
  bool self_blocked(const Vec6& q, RobotWorkspace& ws) const;

  /// A lower bound (m) of the gap between the arm's bodies grown by validation_margin_m at q and the
  /// obstacles at time t (bounding spheres first, then the separating-axis gap of the boxes, then the
  /// link's convex hull where the boxes are nearer than validation_min_gap_m), or -1 when that gap is
  /// below validation_min_gap_m (the trajectory is rejected as in collision).
  double clearance_bound(const Vec6& q, double t, const std::vector<Obstacle>& obstacles,
                         RobotWorkspace& ws) const;

  /// How goal q (rad) stands against the obstacles at time t (s): link OBBs overlapping one (Blocked),
  /// a control sphere inside the optimizer's clearance (Tight; with the offsets), else Clear; Tool*
  /// when only the bodies on the last joint cause it (the same at every IK branch of the tool pose).
  GoalClearance goal_clearance(const Vec6& q, double t, const std::vector<Obstacle>& obstacles,
                               RobotWorkspace& ws) const;

  /// Follows tool poses (at `times`, s) through IK, each the branch nearest the previous solution
  /// (from `seed`; at an unreachable pose the arm is taken to stay at the last configuration it reached,
  /// and is checked there at that pose's time), and returns the first time >= t_from (s) at which
  /// the link OBBs grown by inflation_m overlap an obstacle, the arm comes within its self-collision
  /// margin (self_blocked) or its elbow within min_abs_sin_elbow of straight; inf if none happens.
  /// With any_hit, some time of a hit (not always the first; sooner found when one exists); inf all
  /// the same.
  double first_hit_along(const std::vector<Pose>& poses, const std::vector<double>& times, const Vec6& seed,
                         double t_from, const std::vector<Obstacle>& obstacles, double inflation_m,
                         RobotWorkspace& ws, bool any_hit = false) const;

  /// The first times[k] at which the arm at qs[k] overlaps an obstacle (placed then) by OBBs grown by
  /// inflation_m; inf if none does.
  double first_hit(const std::vector<Vec6>& qs, const std::vector<double>& times,
                   const std::vector<Obstacle>& obstacles, double inflation_m, RobotWorkspace& ws) const;

  /// True when the arm at q overlaps an obstacle (placed at time t) by OBBs grown by inflation_m.
  bool in_collision(const Vec6& q, double t, const std::vector<Obstacle>& obstacles, double inflation_m,
                    RobotWorkspace& ws) const;

 private:
  /// A workspace from the pool kept between calls (a new one when the pool is empty), and back.
  std::unique_ptr<PlannerWorkspace> take_workspace() const;
  void give_workspace(std::unique_ptr<PlannerWorkspace> ws) const;

  /// The gap (m) beyond validation_margin_m of collision body `body` (index into the collision model's
  /// OBBs, at placement M, its OBB's world centre `center`) to `box`: the OBBs' separating-axis gap,
  /// or where that is below validation_min_gap_m, the link hull's distance (GJK), the larger.
  double body_gap(std::size_t body, const pinocchio::SE3& M, const Vec3& center, const Obb& box) const;

  const RobotModel& robot_;
  PlannerSettings settings_;
  std::vector<int> hull_of_body_;  ///< per collision-model OBB: its link's self-collision body (hull), or -1
  Vec6 lever_arm_;  ///< per joint: the farthest any collision body reaches from the joint origin, m
  mutable std::mutex pool_mutex_;
  mutable std::vector<std::unique_ptr<PlannerWorkspace>> pool_;  ///< at most one per thread ever used
};

}  // namespace seqspa
