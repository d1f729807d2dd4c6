#pragma once
// The optimizer's objective J(x) (METHOD.md 8.1): the B-spline's free control points as a vector,
// the weighted sum of the cost terms and its exact gradient.

#include <vector>

#include "seqspa/bspline.hpp"
#include "seqspa/gradient_field.hpp"
#include "seqspa/planner_settings.hpp"

namespace seqspa {

/// Each weighted term of J and their sum.
struct CostBreakdown {
  double smoothness = 0, collision = 0, feasibility = 0, terminal = 0, joint_limits = 0, total = 0;
};

/// J(x) for one trajectory. Variables x: the control points Q_3..Q_{N-3} and the end acceleration
/// (exact terminal), or Q_3..Q_N (penalty terminal); Q_0..Q_2 come from the start state.
class TrajectoryCost {
 public:
  TrajectoryCost(const RobotModel& robot, const PlannerSettings& settings);

  /// Fixes the problem: start state, goal (rad, rad/s), knot span dt (s) and segment count, the
  /// absolute time (s) of the trajectory's t = 0, the obstacles (kept by pointer; must outlive use).
  void setup(const JointState& start, const Vec6& q_goal, const Vec6& qd_goal, double dt, int segments,
             double t_start, const std::vector<Obstacle>* obstacles);

  int num_variables() const { return num_variables_; }
  int num_points() const { return static_cast<int>(Q_.cols()); }
  double dt() const { return dt_; }
  double collision_weight() const { return collision_weight_; }
  void set_collision_weight(double w) { collision_weight_ = w; }
  /// Weight of the self-collision field (0 after setup: the planner turns it on for a trajectory that
  /// validation found too close to itself); its cost counts in CostBreakdown::collision.
  double self_collision_weight() const { return self_collision_weight_; }
  void set_self_collision_weight(double w) { self_collision_weight_ = w; }
  double feasibility_weight() const { return feasibility_weight_; }
  void set_feasibility_weight(double w) { feasibility_weight_ = w; }

  /// Variables of full control points Q (6 x (segments + 3)); `end_acceleration` for exact terminal.
  Eigen::VectorXd pack(const ControlPoints& Q, const Vec6& end_acceleration) const;
  /// Full control points of variables x.
  void unpack(const Eigen::VectorXd& x, ControlPoints& Q) const;

  /// J(x), its gradient into `grad` (resized to num_variables), the breakdown into breakdown().
  double evaluate(const Eigen::VectorXd& x, Eigen::VectorXd& grad);
  const CostBreakdown& breakdown() const { return breakdown_; }
  /// Absolute time (s) tied to control point i for the collision term: t_start + clamp((i-1) dt, 0, T).
  double point_time(int i) const;

 private:
  const RobotModel& robot_;
  const PlannerSettings& settings_;
  CollisionWorkspace collision_ws_;
  const std::vector<Obstacle>* obstacles_ = nullptr;
  JointState start_;
  Vec6 q_goal_ = Vec6::Zero(), qd_goal_ = Vec6::Zero();
  double dt_ = 0.1, t_start_ = 0.0, collision_weight_ = 0.0, feasibility_weight_ = 0.0;
  double self_collision_weight_ = 0.0;
  int num_variables_ = 0;
  ControlPoints Q_, dQ_, term_grad_;
  CostBreakdown breakdown_;
};

}  // namespace seqspa
