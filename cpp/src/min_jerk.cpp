#include "seqspa/min_jerk.hpp"

#include <algorithm>
#include <cmath>

namespace seqspa {

double MinJerkAxis::position(double t) const {
  return ((((alpha / 120.0 * t + beta / 24.0) * t + gamma / 6.0) * t + a0 / 2.0) * t + v0) * t + q0;
}

double MinJerkAxis::velocity(double t) const {
  return (((alpha / 24.0 * t + beta / 6.0) * t + gamma / 2.0) * t + a0) * t + v0;
}

double MinJerkAxis::acceleration(double t) const {
  return ((alpha / 6.0 * t + beta / 2.0) * t + gamma) * t + a0;
}

double MinJerkAxis::cost() const {  // Mueller's alpha/beta/gamma form of (1/T) int jerk^2
  return gamma * gamma + beta * gamma * T + (beta * beta + alpha * gamma) * T * T / 3.0 +
         alpha * beta * T * T * T / 4.0 + alpha * alpha * T * T * T * T / 20.0;
}

double MinJerkAxis::max_abs_acceleration() const {
  double best = std::max(std::abs(acceleration(0.0)), std::abs(acceleration(T)));
  // Roots of the jerk alpha t^2 / 2 + beta t + gamma.
  const double a = alpha / 2.0, b = beta, c = gamma;
  if (std::abs(a) < 1e-15) {
    if (std::abs(b) > 1e-15) {
      const double t = -c / b;
      if (t > 0 && t < T) best = std::max(best, std::abs(acceleration(t)));
    }
    return best;
  }
  const double disc = b * b - 4 * a * c;
  if (disc < 0) return best;
  const double r = std::sqrt(disc);
  for (double t : {(-b - r) / (2 * a), (-b + r) / (2 * a)}) {
    if (t > 0 && t < T) best = std::max(best, std::abs(acceleration(t)));
  }
  return best;
}

double MinJerkAxis::max_abs_velocity() const {
  constexpr int kSamples = 16;  // brackets: a cubic has at most 3 sign changes
  double best = std::max(std::abs(v0), std::abs(velocity(T)));
  double previous = acceleration(0.0);
  for (int k = 1; k <= kSamples; ++k) {
    const double t = T * k / kSamples;
    const double current = acceleration(t);
    if ((previous <= 0.0) != (current <= 0.0)) {  // a sign change brackets a velocity extremum
      double lo = T * (k - 1) / kSamples, hi = t, a_lo = previous, a_hi = current;
      for (int it = 0; it < 10; ++it) {  // bisection to bracket / 2^10 ...
        const double mid = 0.5 * (lo + hi);
        const double a_mid = acceleration(mid);
        if ((a_lo <= 0.0) == (a_mid <= 0.0)) {
          lo = mid;
          a_lo = a_mid;
        } else {
          hi = mid;
          a_hi = a_mid;
        }
      }
      // ... then the secant root of the (locally linear) acceleration: the extremum to O(bracket^2).
      const double root = a_hi != a_lo ? lo - a_lo * (hi - lo) / (a_hi - a_lo) : 0.5 * (lo + hi);
      best = std::max(best, std::abs(velocity(std::clamp(root, lo, hi))));
    }
    previous = current;
  }
  return best;
}

MinJerkAxis min_jerk_free_end(double q0, double v0, double a0, double qf, double vf, double T) {
  if (!(T > 0.0) || !std::isfinite(T)) throw Error("min-jerk duration T must be finite and > 0");
  MinJerkAxis p;
  p.q0 = q0, p.v0 = v0, p.a0 = a0, p.T = T;
  const double dp = qf - q0 - v0 * T - 0.5 * a0 * T * T;
  const double dv = vf - v0 - a0 * T;
  const double T2 = T * T, T3 = T2 * T, T5 = T3 * T2;
  p.alpha = (320.0 * dp - 120.0 * T * dv) / T5;
  p.beta = (-200.0 * T * dp + 72.0 * T2 * dv) / T5;
  p.gamma = (40.0 * T2 * dp - 12.0 * T3 * dv) / T5;
  return p;
}

}  // namespace seqspa
