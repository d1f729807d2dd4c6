#pragma once
// Per-joint minimum-jerk primitives with free end acceleration (Mueller, Hehn & D'Andrea 2015;
// METHOD.md 7.1-7.2): closed-form coefficients, cost and extrema.

#include "seqspa/types.hpp"

namespace seqspa {

/// q(t) = alpha t^5/120 + beta t^4/24 + gamma t^3/6 + a0 t^2/2 + v0 t + q0 on [0, T].
struct MinJerkAxis {
  double q0 = 0, v0 = 0, a0 = 0;
  double alpha = 0, beta = 0, gamma = 0;
  double T = 1;

  double position(double t) const;
  double velocity(double t) const;
  double acceleration(double t) const;
  double jerk(double t) const { return alpha * t * t / 2 + beta * t + gamma; }
  /// (1/T) int_0^T jerk^2 dt, closed form 16 (20 dp^2 - 15 T dp dv + 3 T^2 dv^2) / T^6, rad^2/s^6.
  double cost() const;
  double max_abs_acceleration() const;  ///< exact: endpoints and the roots of the jerk
  double max_abs_velocity() const;      ///< endpoints and the roots of the acceleration (a cubic, one per
                                        ///< interval between the jerk's roots; safeguarded Newton)
  /// max_abs_velocity() <= cap, decided first by the velocity's Bernstein coefficients on [0, T] (the
  /// quartic lies in their convex hull): all within cap, or one end beyond it, settles it without the
  /// root search.
  bool velocity_within(double cap) const;
};

/// The primitive from (q0, v0, a0) to (qf, vf) in time T (> 0), end acceleration free.
MinJerkAxis min_jerk_free_end(double q0, double v0, double a0, double qf, double vf, double T);

}  // namespace seqspa
