#include "seqspa/bspline.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

namespace seqspa {

UniformBspline::UniformBspline(ControlPoints points, double dt) : points_(std::move(points)), dt_(dt) {
  if (points_.cols() < 4) throw Error("a cubic B-spline needs at least 4 control points");
  require_finite(points_, "B-spline control points");
  if (!std::isfinite(dt) || dt <= 0.0) throw Error("B-spline knot span dt must be finite and > 0");
}

JointState UniformBspline::evaluate(double t) const {
  const double u = std::clamp(t / dt_, 0.0, static_cast<double>(segments()));
  const int m = std::min(static_cast<int>(std::floor(u)), segments() - 1);
  const double s = u - m, s2 = s * s, s3 = s2 * s;
  const auto Q0 = points_.col(m), Q1 = points_.col(m + 1), Q2 = points_.col(m + 2), Q3 = points_.col(m + 3);
  JointState out;
  out.q = ((1 - s) * (1 - s) * (1 - s) * Q0 + (3 * s3 - 6 * s2 + 4) * Q1 + (-3 * s3 + 3 * s2 + 3 * s + 1) * Q2 +
           s3 * Q3) / 6.0;
  out.qd = (-(1 - s) * (1 - s) * Q0 + (3 * s2 - 4 * s) * Q1 + (-3 * s2 + 2 * s + 1) * Q2 + s2 * Q3) /
           (2.0 * dt_);
  out.qdd = ((1 - s) * Q0 + (3 * s - 2) * Q1 + (1 - 3 * s) * Q2 + s * Q3) / (dt_ * dt_);
  return out;
}

Eigen::Matrix<double, kArmDof, 3> end_points_for_state(const JointState& s, double dt) {
  Eigen::Matrix<double, kArmDof, 3> Q;
  Q.col(0) = s.q - s.qd * dt + s.qdd * (dt * dt / 3.0);
  Q.col(1) = s.q - s.qdd * (dt * dt / 6.0);
  Q.col(2) = s.q + s.qd * dt + s.qdd * (dt * dt / 3.0);
  return Q;
}

JointState state_of_end_points(const Eigen::Matrix<double, kArmDof, 3>& Q, double dt) {
  JointState s;
  s.q = (Q.col(0) + 4.0 * Q.col(1) + Q.col(2)) / 6.0;
  s.qd = (Q.col(2) - Q.col(0)) / (2.0 * dt);
  s.qdd = (Q.col(0) - 2.0 * Q.col(1) + Q.col(2)) / (dt * dt);
  return s;
}

ControlPoints fit_bspline(const Eigen::Matrix<double, kArmDof, Eigen::Dynamic>& knot_positions,
                          const JointState& start, const JointState& end, double dt) {
  const int K = static_cast<int>(knot_positions.cols()) - 1;
  if (K < 4) throw Error("fit_bspline needs at least 5 knot samples (4 segments), got " + std::to_string(K + 1));
  if (!std::isfinite(dt) || dt <= 0.0) {
    throw Error("fit_bspline knot span dt must be finite and > 0, got " + std::to_string(dt));
  }
  require_finite(knot_positions, "fit_bspline knot_positions");
  require_finite(start.qd, "fit_bspline start.qd");
  require_finite(start.qdd, "fit_bspline start.qdd");
  require_finite(end.qd, "fit_bspline end.qd");
  require_finite(end.qdd, "fit_bspline end.qdd");
  return fit_bspline_exact_ends(knot_positions, start, end, dt);
}

ControlPoints fit_bspline_exact_ends(const Eigen::Matrix<double, kArmDof, Eigen::Dynamic>& knot_positions,
                                     const JointState& start, const JointState& end, double dt) {
  // Q_0..Q_2 and Q_K..Q_{K+2} from the end states exactly (the optimizer holds them there anyway);
  // Q_3..Q_{K-1} interpolate the knots m = 2..K-2: a tridiagonal, diagonally dominant system
  // (Q_m + 4 Q_{m+1} + Q_{m+2}) / 6 = q(t_m), solved by the Thomas algorithm in O(K). A cubic is
  // reproduced exactly (it satisfies every equation); in general knots 0, 1, K-1, K are matched
  // through the end states only.
  const int K = static_cast<int>(knot_positions.cols()) - 1;
  const int n = K + 3;
  ControlPoints Q(kArmDof, n);
  JointState first = start;
  first.q = knot_positions.col(0);
  JointState last = end;
  last.q = knot_positions.col(K);
  Q.leftCols<3>() = end_points_for_state(first, dt);
  Q.rightCols<3>() = end_points_for_state(last, dt);
  const int unknowns = K - 3;  // Q_3 .. Q_{K-1}; equation r (knot m = r + 2) couples Q_{r+2..r+4}
  std::vector<double> c_prime(static_cast<std::size_t>(unknowns));
  Eigen::Matrix<double, kArmDof, Eigen::Dynamic> d(kArmDof, unknowns);
  constexpr double kOff = 1.0 / 6.0, kDiag = 4.0 / 6.0;
  for (int r = 0; r < unknowns; ++r) {
    Vec6 rhs = knot_positions.col(r + 2);
    if (r == 0) rhs -= kOff * Q.col(2);
    if (r == unknowns - 1) rhs -= kOff * Q.col(K);
    const double denominator = r == 0 ? kDiag : kDiag - kOff * c_prime[static_cast<std::size_t>(r - 1)];
    c_prime[static_cast<std::size_t>(r)] = kOff / denominator;
    d.col(r) = (r == 0 ? rhs : Vec6(rhs - kOff * d.col(r - 1))) / denominator;
  }
  for (int r = unknowns - 1; r >= 0; --r) {
    Q.col(r + 3) = r == unknowns - 1 ? Vec6(d.col(r)) : Vec6(d.col(r) - c_prime[static_cast<std::size_t>(r)] * Q.col(r + 4));
  }
  return Q;
}

}  // namespace seqspa
