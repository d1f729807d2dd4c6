#pragma once
// Uniform cubic B-splines in joint space (METHOD.md 8.1): evaluation, end relations, fitting.

#include <Eigen/Core>

#include "seqspa/types.hpp"

namespace seqspa {

using ControlPoints = Eigen::Matrix<double, kArmDof, Eigen::Dynamic>;  ///< 6 x (K + 3), rad

/// Joint state: positions (rad), velocities (rad/s), accelerations (rad/s^2).
struct JointState {
  Vec6 q = Vec6::Zero();
  Vec6 qd = Vec6::Zero();
  Vec6 qdd = Vec6::Zero();
};

/// A uniform cubic B-spline on [0, (n_points - 3) * dt].
class UniformBspline {
 public:
  UniformBspline() = default;
  /// Throws Error for fewer than 4 control points, non-finite values or dt <= 0.
  UniformBspline(ControlPoints points, double dt);

  const ControlPoints& points() const { return points_; }
  double dt() const { return dt_; }
  int segments() const { return static_cast<int>(points_.cols()) - 3; }
  double duration() const { return segments() * dt_; }
  /// State at time t (s), clamped to [0, duration].
  JointState evaluate(double t) const;

 private:
  ControlPoints points_;
  double dt_ = 1.0;
};

/// The three control points (6 x 3) that give state `s` at a segment end (inverse end relations):
/// Q_a = p - v dt + a dt^2 / 3, Q_{a+1} = p - a dt^2 / 6, Q_{a+2} = p + v dt + a dt^2 / 3.
Eigen::Matrix<double, kArmDof, 3> end_points_for_state(const JointState& s, double dt);

/// State at the start of the three control points `Q` (6 x 3): the forward end relations.
JointState state_of_end_points(const Eigen::Matrix<double, kArmDof, 3>& Q, double dt);

/// Control points of K segments of duration dt from knot samples q(t_m), m = 0..K (6 x (K + 1)), with
/// the start and end velocity and acceleration (METHOD 7.4): fit_bspline_exact_ends (O(K)), which
/// reproduces a cubic exactly. Throws Error for fewer than 5 samples (K < 4; the planner uses
/// min_segments >= 4), dt not finite and > 0, or non-finite samples / end states.
ControlPoints fit_bspline(const Eigen::Matrix<double, kArmDof, Eigen::Dynamic>& knot_positions,
                          const JointState& start, const JointState& end, double dt);

/// K >= 4 segments: the first and last three control points from (q(t_0), start.qd, start.qdd) and
/// (q(t_K), end.qd, end.qdd) exactly, the rest interpolating knots 2..K-2 (tridiagonal, O(K)).
/// No input checks (fit_bspline does them).
ControlPoints fit_bspline_exact_ends(const Eigen::Matrix<double, kArmDof, Eigen::Dynamic>& knot_positions,
                                     const JointState& start, const JointState& end, double dt);

}  // namespace seqspa
