#include "seqspa/min_jerk.hpp"

#include <algorithm>
#include <array>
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
  // The acceleration (a cubic) is monotonic between the roots of the jerk, so each of those at most
  // three intervals holds at most one root of it, a velocity extremum: found by Newton steps kept
  // inside the interval's bracket (bisection when a step leaves it).
  double best = std::max(std::abs(v0), std::abs(velocity(T)));
  double breaks[4] = {0.0, T, T, T};
  int count = 1;
  const double a = alpha / 2.0, b = beta, c = gamma;  // jerk = a t^2 + b t + c
  if (std::abs(a) < 1e-15) {
    if (std::abs(b) > 1e-15 && -c / b > 0.0 && -c / b < T) breaks[count++] = -c / b;
  } else if (const double disc = b * b - 4 * a * c; disc > 0.0) {
    const double r = std::sqrt(disc);
    double t1 = (-b - r) / (2 * a), t2 = (-b + r) / (2 * a);
    if (t1 > t2) std::swap(t1, t2);
    if (t1 > 0.0 && t1 < T) breaks[count++] = t1;
    if (t2 > 0.0 && t2 < T) breaks[count++] = t2;
  }
  breaks[count] = T;
  for (int k = 0; k < count; ++k) {
    double lo = breaks[k], hi = breaks[k + 1];
    double a_lo = acceleration(lo);
    const double a_hi = acceleration(hi);
    if ((a_lo < 0.0) == (a_hi < 0.0) && a_lo != 0.0 && a_hi != 0.0) continue;  // no root inside
    double t = 0.5 * (lo + hi);
    for (int it = 0; it < 40 && hi - lo > 1e-12 * std::max(1.0, T); ++it) {
      const double a_t = acceleration(t);
      if (a_t == 0.0) break;
      if ((a_t < 0.0) == (a_lo < 0.0)) {
        lo = t;
        a_lo = a_t;
      } else {
        hi = t;
      }
      const double j = jerk(t);
      const double newton = j != 0.0 ? t - a_t / j : lo - 1.0;
      t = newton > lo && newton < hi ? newton : 0.5 * (lo + hi);
    }
    best = std::max(best, std::abs(velocity(t)));
  }
  return best;
}

bool MinJerkAxis::velocity_within(double cap) const {
  // v(T u) = d0 + d1 u + d2 u^2 + d3 u^3 + d4 u^4; Bernstein coefficients of degree 4.
  const double d0 = v0, d1 = a0 * T, d2 = gamma / 2.0 * T * T, d3 = beta / 6.0 * T * T * T,
               d4 = alpha / 24.0 * T * T * T * T;
  using Coefficients = std::array<double, 5>;
  const Coefficients b = {d0, d0 + d1 / 4.0, d0 + d1 / 2.0 + d2 / 6.0, d0 + 0.75 * d1 + d2 / 2.0 + d3 / 4.0,
                          d0 + d1 + d2 + d3 + d4};
  if (std::abs(b[0]) > cap || std::abs(velocity(T)) > cap) return false;  // an end beyond the cap
  // (a margin for the rounding of the coefficients: the hull test may only say "within" when it is)
  const double slack = 1e-12 * (std::abs(d0) + std::abs(d1) + std::abs(d2) + std::abs(d3) + std::abs(d4));
  // Halving by de Casteljau: a piece whose coefficients are all within the cap is (convex hull); the
  // end of a piece is a value of the velocity, beyond the cap a "no". Undecided after 6 halvings:
  // the velocity's extrema.
  std::array<Coefficients, 8> pieces;
  int count = 0, halvings = 0;
  pieces[count++] = b;
  while (count > 0) {
    const Coefficients c = pieces[--count];
    bool hull_within = true;
    for (double ci : c) hull_within = hull_within && std::abs(ci) + slack <= cap;
    if (hull_within) continue;
    if (halvings++ == 6 || count + 2 > static_cast<int>(pieces.size())) return max_abs_velocity() <= cap;
    Coefficients left, right, work = c;
    for (int level = 0; level < 5; ++level) {
      left[level] = work[0];
      right[4 - level] = work[4 - level];
      for (int i = 0; i + level < 4; ++i) work[i] = 0.5 * (work[i] + work[i + 1]);
    }
    if (std::abs(left[4]) > cap + slack) return false;  // the velocity at the halving point
    pieces[count++] = right;
    pieces[count++] = left;
  }
  return true;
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
