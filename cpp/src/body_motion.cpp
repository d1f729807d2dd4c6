#include "seqspa/body_motion.hpp"

#include <algorithm>
#include <cmath>

namespace seqspa {

namespace {

// The power-basis coefficients (row k: of s^k) of the Bezier curve with control points `p` (rows):
// c_k = C(n, k) sum_i (-1)^(k-i) C(k, i) p_i.
Eigen::Matrix<double, Eigen::Dynamic, 3> power_basis(const Eigen::Matrix<double, Eigen::Dynamic, 3>& p) {
  const int n = static_cast<int>(p.rows()) - 1;
  Eigen::Matrix<double, Eigen::Dynamic, 3> c = Eigen::Matrix<double, Eigen::Dynamic, 3>::Zero(n + 1, 3);
  double n_choose_k = 1.0;
  for (int k = 0; k <= n; ++k) {
    double k_choose_i = 1.0;
    for (int i = 0; i <= k; ++i) {
      c.row(k) += (((k - i) % 2 == 0) ? 1.0 : -1.0) * k_choose_i * p.row(i);
      k_choose_i = k_choose_i * (k - i) / (i + 1);
    }
    c.row(k) *= n_choose_k;
    n_choose_k = n_choose_k * (n - k) / (k + 1);
  }
  return c;
}

// Horner evaluation of the power-basis polynomial with coefficient rows `c` at s in (0, 1); the end
// points `p` exactly at s = 0 and 1.
Vec3 horner(const Eigen::Matrix<double, Eigen::Dynamic, 3>& c, const Eigen::Matrix<double, Eigen::Dynamic, 3>& p,
            double s) {
  if (s <= 0.0) return p.row(0).transpose();
  if (s >= 1.0) return p.row(p.rows() - 1).transpose();
  Vec3 v = c.row(c.rows() - 1).transpose();
  for (Eigen::Index k = c.rows() - 2; k >= 0; --k) v = v * s + c.row(k).transpose();
  return v;
}

}  // namespace

BodyMotion BodyMotion::fixed(const Vec3& position) {
  require_finite(position, "BodyMotion position");
  BodyMotion m;
  m.points_ = position.transpose();
  m.derivative_ = Eigen::Matrix<double, 1, 3>::Zero();
  m.power_ = m.points_;
  m.derivative_power_ = m.derivative_;
  return m;
}

BodyMotion::BodyMotion(const Eigen::Matrix<double, Eigen::Dynamic, 3>& control_points, double t_start,
                       double duration)
    : points_(control_points), t_start_(t_start), duration_(duration) {
  if (points_.rows() < 1 || points_.rows() > 10) {
    throw Error("BodyMotion control_points must have 1 to 10 rows (degree 0..9), got " +
                std::to_string(points_.rows()));
  }
  require_finite(points_, "BodyMotion control_points");
  if (!std::isfinite(t_start)) throw Error("BodyMotion t_start must be finite");
  if (!std::isfinite(duration) || duration <= 0.0) {
    throw Error("BodyMotion duration must be finite and > 0, got " + std::to_string(duration));
  }
  const int n = static_cast<int>(points_.rows()) - 1;
  if (n == 0) {
    derivative_ = Eigen::Matrix<double, 1, 3>::Zero();
  } else {
    derivative_ = (points_.bottomRows(n) - points_.topRows(n)) * (n / duration_);
  }
  max_speed_ = derivative_.rowwise().norm().maxCoeff();
  power_ = power_basis(points_);
  derivative_power_ = power_basis(derivative_);
  if (!std::isfinite(max_speed_)) throw Error("BodyMotion speed overflows (control points too far apart for the duration)");
}

Vec3 BodyMotion::position(double t) const {
  const double tau = t - t_start_;
  const double s = std::clamp(tau / duration_, 0.0, 1.0);
  Vec3 p = horner(power_, points_, s);
  if (tau < 0.0) p += tau * derivative_.row(0).transpose();
  if (tau > duration_) p += (tau - duration_) * derivative_.row(derivative_.rows() - 1).transpose();
  return p;
}

void BodyMotion::set_yaw(double yaw_ref, double yaw_rate, double t_observed) {
  if (!std::isfinite(yaw_ref) || !std::isfinite(yaw_rate) || !std::isfinite(t_observed)) {
    throw Error("BodyMotion yaw_ref, yaw_rate and t_observed must be finite");
  }
  has_yaw_ = true;
  yaw_ref_ = yaw_ref;
  yaw_rate_ = yaw_rate;
  t_observed_ = t_observed;
}

Vec3 BodyMotion::velocity(double t) const {
  const double s = std::clamp((t - t_start_) / duration_, 0.0, 1.0);
  return horner(derivative_power_, derivative_, s);
}

}  // namespace seqspa
