#include "seqspa/trajectory_cost.hpp"

#include <algorithm>

#include "seqspa/costs.hpp"

namespace seqspa {

namespace {
constexpr int kFirstFree = 3;  // Q_0..Q_2 are fixed by the start state
}

TrajectoryCost::TrajectoryCost(const RobotModel& robot, const PlannerSettings& settings)
    : robot_(robot), settings_(settings), collision_ws_(robot) {}

void TrajectoryCost::setup(const JointState& start, const Vec6& q_goal, const Vec6& qd_goal, double dt,
                           int segments, double t_start, const std::vector<Obstacle>* obstacles) {
  if (segments < 4) throw Error("a trajectory needs at least 4 segments");
  start_ = start;
  q_goal_ = q_goal;
  qd_goal_ = qd_goal;
  dt_ = dt;
  t_start_ = t_start;
  obstacles_ = obstacles;
  collision_weight_ = settings_.collision_weight;
  self_collision_weight_ = 0.0;
  feasibility_weight_ = settings_.feasibility_weight;
  const int n_points = segments + 3;
  Q_.setZero(kArmDof, n_points);
  dQ_.setZero(kArmDof, n_points);
  term_grad_.setZero(kArmDof, n_points);
  Q_.leftCols<3>() = end_points_for_state(start, dt);
  const int free_points = settings_.exact_terminal ? n_points - 6 : n_points - 3;
  num_variables_ = kArmDof * (free_points + (settings_.exact_terminal ? 1 : 0));
}

Eigen::VectorXd TrajectoryCost::pack(const ControlPoints& Q, const Vec6& end_acceleration) const {
  Eigen::VectorXd x(num_variables_);
  const int n_points = static_cast<int>(Q_.cols());
  const int free_points = settings_.exact_terminal ? n_points - 6 : n_points - 3;
  for (int i = 0; i < free_points; ++i) x.segment<kArmDof>(kArmDof * i) = Q.col(kFirstFree + i);
  if (settings_.exact_terminal) x.tail<kArmDof>() = end_acceleration;
  return x;
}

void TrajectoryCost::unpack(const Eigen::VectorXd& x, ControlPoints& Q) const {
  Q = Q_;
  const int n_points = static_cast<int>(Q_.cols());
  const int free_points = settings_.exact_terminal ? n_points - 6 : n_points - 3;
  for (int i = 0; i < free_points; ++i) Q.col(kFirstFree + i) = x.segment<kArmDof>(kArmDof * i);
  if (settings_.exact_terminal) {
    JointState end;
    end.q = q_goal_;
    end.qd = qd_goal_;
    end.qdd = x.tail<kArmDof>();
    Q.rightCols<3>() = end_points_for_state(end, dt_);
  }
}

double TrajectoryCost::point_time(int i) const {
  const double duration = dt_ * (static_cast<double>(Q_.cols()) - 3.0);
  return t_start_ + std::clamp((i - 1) * dt_, 0.0, duration);
}

double TrajectoryCost::evaluate(const Eigen::VectorXd& x, Eigen::VectorXd& grad) {
  unpack(x, Q_);
  dQ_.setZero();
  const PlannerSettings& s = settings_;
  CostBreakdown& b = breakdown_;
  // Each term writes its gradient into term_grad_, which is added with the term's weight.
  const auto accumulate = [&](double weight, double value) {
    dQ_ += weight * term_grad_;
    term_grad_.setZero();
    return weight * value;
  };
  term_grad_.setZero();
  b.smoothness = accumulate(s.smoothness_weight, smoothness_cost(Q_, dt_, s.jerk_reference, term_grad_));
  b.feasibility = accumulate(
      feasibility_weight_,
      feasibility_cost(Q_, dt_, s.max_velocity, s.max_acceleration, kFirstFree, term_grad_));
  b.joint_limits = accumulate(
      s.joint_limit_weight,
      joint_limit_cost(Q_, robot_.limits().lower, robot_.limits().upper, kFirstFree, term_grad_));
  b.terminal = s.exact_terminal ? 0.0
                                : accumulate(s.terminal_weight,
                                             terminal_cost(Q_, dt_, q_goal_, qd_goal_, s.terminal_position_sigma,
                                                           s.terminal_velocity_sigma, term_grad_));
  double collision = 0.0;
  if (obstacles_ != nullptr && !obstacles_->empty()) {
    Vec6 gq;
    for (int i = kFirstFree; i < Q_.cols(); ++i) {
      collision += collision_cost(robot_, collision_ws_, Q_.col(i), point_time(i), *obstacles_, gq);
      dQ_.col(i) += collision_weight_ * gq;
    }
  }
  b.collision = collision_weight_ * collision;
  if (self_collision_weight_ > 0.0) {
    Vec6 gq;
    double self = 0.0;
    for (int i = kFirstFree; i < Q_.cols(); ++i) {
      self += self_collision_cost(robot_, collision_ws_, Q_.col(i), settings_.self_collision_clearance_m, gq);
      dQ_.col(i) += self_collision_weight_ * gq;
    }
    b.collision += self_collision_weight_ * self;
  }
  b.total = b.smoothness + b.feasibility + b.joint_limits + b.terminal + b.collision;

  // Chain rule to the variables.
  grad.resize(num_variables_);
  const int n_points = static_cast<int>(Q_.cols());
  const int free_points = s.exact_terminal ? n_points - 6 : n_points - 3;
  for (int i = 0; i < free_points; ++i) grad.segment<kArmDof>(kArmDof * i) = dQ_.col(kFirstFree + i);
  if (s.exact_terminal) {  // Q_{N-2}, Q_{N-1}, Q_N depend on the end acceleration a
    const double dt2 = dt_ * dt_;
    grad.tail<kArmDof>() = dt2 / 3.0 * dQ_.col(n_points - 3) - dt2 / 6.0 * dQ_.col(n_points - 2) +
                           dt2 / 3.0 * dQ_.col(n_points - 1);
  }
  return b.total;
}

}  // namespace seqspa
