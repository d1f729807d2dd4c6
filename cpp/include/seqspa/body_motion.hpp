#pragma once
// The predicted motion of a body (target or obstacle): a Bezier curve on [t_start, t_start + duration]
// with straight lines before and after it (the curve's end velocities). The same representation as
// seqspa.prediction.Motion.to_arrays(); orientation is held fixed.

#include <Eigen/Core>

#include "seqspa/types.hpp"

namespace seqspa {

class BodyMotion {
 public:
  /// A body at rest at `position` (m).
  static BodyMotion fixed(const Vec3& position);

  /// Bezier control points (degree + 1, 3) in m, start time s, duration s (> 0).
  /// Throws Error for a non-finite or empty input, a degree above 9 or a duration <= 0.
  BodyMotion(const Eigen::Matrix<double, Eigen::Dynamic, 3>& control_points, double t_start,
             double duration);

  Vec3 position(double t) const;  ///< m, at absolute time t (s)
  Vec3 velocity(double t) const;  ///< m/s
  /// Largest speed over all times (m/s): the largest derivative control point (convex hull bound).
  double max_speed() const { return max_speed_; }
  bool is_static() const { return max_speed_ == 0.0; }

  /// The body's yaw about world z (rad): yaw(t) = yaw_ref + yaw_rate (t - t_observed), unwrapped
  /// (seqspa Motion's yaw). Throws Error for a non-finite value.
  void set_yaw(double yaw_ref, double yaw_rate, double t_observed);
  bool has_yaw() const { return has_yaw_; }
  double yaw(double t) const { return yaw_ref_ + yaw_rate_ * (t - t_observed_); }  ///< rad (0 without yaw)
  double yaw_rate() const { return yaw_rate_; }  ///< rad/s (0 without yaw)

  const Eigen::Matrix<double, Eigen::Dynamic, 3>& control_points() const { return points_; }
  double t_start() const { return t_start_; }
  double duration() const { return duration_; }

 private:
  BodyMotion() = default;
  Eigen::Matrix<double, Eigen::Dynamic, 3> points_;
  Eigen::Matrix<double, Eigen::Dynamic, 3> derivative_;  // control points of the derivative, m/s
  Eigen::Matrix<double, Eigen::Dynamic, 3> power_, derivative_power_;  // the same in the power basis of s
  double t_start_ = 0.0, duration_ = 1.0, max_speed_ = 0.0;
  bool has_yaw_ = false;
  double yaw_ref_ = 0.0, yaw_rate_ = 0.0, t_observed_ = 0.0;
};

}  // namespace seqspa
