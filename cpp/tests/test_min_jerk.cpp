#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <random>

#include "seqspa/min_jerk.hpp"

using namespace seqspa;

namespace {

struct Problem {
  double q0, v0, a0, qf, vf, T;
};

Problem random_problem(std::mt19937& rng) {
  std::uniform_real_distribution<double> pos(-2.0, 2.0), vel(-1.0, 1.0), acc(-2.0, 2.0), dur(0.3, 6.0);
  return {pos(rng), vel(rng), acc(rng), pos(rng), vel(rng), dur(rng)};
}

// (1/T) int_0^T jerk^2 dt by composite 5-point Gauss-Legendre (exact for the quartic jerk^2 on each
// panel; the panels only guard against round-off).
double integrated_cost(const MinJerkAxis& p) {
  static const std::array<double, 5> x = {-0.9061798459386640, -0.5384693101056831, 0.0, 0.5384693101056831,
                                          0.9061798459386640};
  static const std::array<double, 5> w = {0.2369268850561891, 0.4786286704993665, 0.5688888888888889,
                                          0.4786286704993665, 0.2369268850561891};
  constexpr int kPanels = 8;
  const double h = p.T / kPanels;
  double sum = 0.0;
  for (int k = 0; k < kPanels; ++k) {
    const double mid = (k + 0.5) * h;
    for (int i = 0; i < 5; ++i) {
      const double j = p.jerk(mid + 0.5 * h * x[i]);
      sum += 0.5 * h * w[i] * j * j;
    }
  }
  return sum / p.T;
}

}  // namespace

TEST(MinJerk, BoundaryConditionsHoldAtBothEnds) {
  std::mt19937 rng(21);
  for (int trial = 0; trial < 1000; ++trial) {
    const Problem b = random_problem(rng);
    const MinJerkAxis p = min_jerk_free_end(b.q0, b.v0, b.a0, b.qf, b.vf, b.T);
    EXPECT_DOUBLE_EQ(p.position(0.0), b.q0);
    EXPECT_DOUBLE_EQ(p.velocity(0.0), b.v0);
    EXPECT_DOUBLE_EQ(p.acceleration(0.0), b.a0);
    const double scale = 1.0 + std::abs(b.qf) + std::abs(b.q0);
    EXPECT_NEAR(p.position(b.T), b.qf, 1e-11 * scale) << "trial " << trial;
    EXPECT_NEAR(p.velocity(b.T), b.vf, 1e-10 * scale) << "trial " << trial;
    // Free end acceleration: the transversality condition makes the end jerk vanish.
    EXPECT_NEAR(p.jerk(b.T), 0.0, 1e-9 * (1.0 + std::abs(p.gamma))) << "trial " << trial;
  }
}

TEST(MinJerk, DerivativesMatchFiniteDifferences) {
  std::mt19937 rng(22);
  for (int trial = 0; trial < 50; ++trial) {
    const Problem b = random_problem(rng);
    const MinJerkAxis p = min_jerk_free_end(b.q0, b.v0, b.a0, b.qf, b.vf, b.T);
    const double h = 1e-5;
    // Central differences err by h^2 / 6 times the third derivative, which is at most
    // |alpha| T^2 / 2 + |beta| T + |gamma| (the largest |jerk|) or |alpha| (for the acceleration).
    const double truncation = h * h * (std::abs(p.alpha) * (1 + b.T * b.T) + std::abs(p.beta) * (1 + b.T) +
                                       std::abs(p.gamma));
    for (int k = 1; k < 10; ++k) {
      const double t = b.T * k / 10.0;
      const double v = p.velocity(t), a = p.acceleration(t), j = p.jerk(t);
      EXPECT_NEAR(v, (p.position(t + h) - p.position(t - h)) / (2 * h), 1e-8 * (1 + std::abs(v)) + truncation);
      EXPECT_NEAR(a, (p.velocity(t + h) - p.velocity(t - h)) / (2 * h), 1e-8 * (1 + std::abs(a)) + truncation);
      EXPECT_NEAR(j, (p.acceleration(t + h) - p.acceleration(t - h)) / (2 * h), 1e-8 * (1 + std::abs(j)) + truncation);
    }
  }
}

TEST(MinJerk, ClosedFormCostEqualsTheIntegratedSquaredJerk) {
  std::mt19937 rng(23);
  for (int trial = 0; trial < 500; ++trial) {
    const Problem b = random_problem(rng);
    const MinJerkAxis p = min_jerk_free_end(b.q0, b.v0, b.a0, b.qf, b.vf, b.T);
    const double numeric = integrated_cost(p);
    EXPECT_NEAR(p.cost(), numeric, 1e-6 * numeric + 1e-12) << "trial " << trial;
    // The form in dp, dv only (METHOD 7.2).
    const double dp = b.qf - b.q0 - b.v0 * b.T - 0.5 * b.a0 * b.T * b.T;
    const double dv = b.vf - b.v0 - b.a0 * b.T;
    const double T = b.T;
    const double closed = 16.0 * (20.0 * dp * dp - 15.0 * T * dp * dv + 3.0 * T * T * dv * dv) / std::pow(T, 6);
    EXPECT_NEAR(p.cost(), closed, 1e-6 * closed + 1e-12) << "trial " << trial;
  }
}

TEST(MinJerk, TheFreeEndPrimitiveHasTheLeastJerkAmongPerturbedQuintics) {
  // Adding any quintic that vanishes with its first derivative at T and with all three at 0
  // (t^3 (T - t)^2 times a constant) keeps the boundary conditions and must not lower the cost.
  std::mt19937 rng(24);
  std::uniform_real_distribution<double> eps(-0.5, 0.5);
  for (int trial = 0; trial < 50; ++trial) {
    const Problem b = random_problem(rng);
    const MinJerkAxis p = min_jerk_free_end(b.q0, b.v0, b.a0, b.qf, b.vf, b.T);
    const double T = b.T, c = eps(rng) / std::pow(T, 5);
    // t^3 (T - t)^2 = T^2 t^3 - 2 T t^4 + t^5; its jerk is 6 T^2 - 48 T t + 60 t^2.
    MinJerkAxis q = p;
    q.alpha += 120.0 * c;
    q.beta += 24.0 * (-2.0 * T) * c;
    q.gamma += 6.0 * T * T * c;
    EXPECT_NEAR(q.position(T), b.qf, 1e-9);
    EXPECT_NEAR(q.velocity(T), b.vf, 1e-9);
    EXPECT_GT(integrated_cost(q), integrated_cost(p) * (1.0 - 1e-12));
  }
}

TEST(MinJerk, MaxAbsAccelerationAndVelocityMatchDenseSampling) {
  std::mt19937 rng(25);
  constexpr int kSamples = 20000;
  for (int trial = 0; trial < 300; ++trial) {
    const Problem b = random_problem(rng);
    const MinJerkAxis p = min_jerk_free_end(b.q0, b.v0, b.a0, b.qf, b.vf, b.T);
    double acc = 0.0, vel = 0.0, max_jerk = 0.0;
    for (int k = 0; k <= kSamples; ++k) {
      const double t = b.T * k / kSamples;
      acc = std::max(acc, std::abs(p.acceleration(t)));
      vel = std::max(vel, std::abs(p.velocity(t)));
      max_jerk = std::max(max_jerk, std::abs(p.jerk(t)));
    }
    // Sampling can only under-estimate a maximum, by at most (slope * step / 2) near a smooth
    // extremum; the exact values must lie in [sampled, sampled + that].
    const double step = b.T / kSamples;
    EXPECT_GE(p.max_abs_acceleration(), acc * (1.0 - 1e-12)) << "trial " << trial;
    EXPECT_LE(p.max_abs_acceleration(), acc + max_jerk * step) << "trial " << trial;
    EXPECT_GE(p.max_abs_velocity(), vel * (1.0 - 1e-9)) << "trial " << trial;
    EXPECT_LE(p.max_abs_velocity(), vel + acc * step) << "trial " << trial;
  }
}

TEST(MinJerk, TheVelocityCapTestAgreesWithTheExactMaximum) {
  // The Bernstein-hull shortcut decides exactly as max_abs_velocity() <= cap, for caps on both sides
  // of the maximum and right at it.
  std::mt19937 rng(26);
  for (int trial = 0; trial < 2000; ++trial) {
    const Problem b = random_problem(rng);
    const MinJerkAxis p = min_jerk_free_end(b.q0, b.v0, b.a0, b.qf, b.vf, b.T);
    const double peak = p.max_abs_velocity();
    for (double factor : {0.5, 0.9, 0.999, 1.0, 1.001, 1.1, 1.5, 3.0}) {
      const double cap = factor * peak;
      EXPECT_EQ(p.velocity_within(cap), peak <= cap) << "trial " << trial << " factor " << factor;
    }
  }
}

TEST(MinJerk, RestToRestMotionHasItsPeakVelocityInsideTheInterval) {
  const MinJerkAxis p = min_jerk_free_end(0.0, 0.0, 0.0, 1.0, 0.0, 2.0);
  // A rest-to-rest move with free end acceleration peaks strictly inside (0, T), above the mean speed.
  EXPECT_GT(p.max_abs_velocity(), 0.5);
  EXPECT_DOUBLE_EQ(p.velocity(0.0), 0.0);
  EXPECT_NEAR(p.velocity(2.0), 0.0, 1e-12);
  // No motion at all: every coefficient and every extremum is zero.
  const MinJerkAxis still = min_jerk_free_end(0.3, 0.0, 0.0, 0.3, 0.0, 1.5);
  EXPECT_EQ(still.alpha, 0.0);
  EXPECT_EQ(still.beta, 0.0);
  EXPECT_EQ(still.gamma, 0.0);
  EXPECT_EQ(still.cost(), 0.0);
  EXPECT_EQ(still.max_abs_acceleration(), 0.0);
  EXPECT_EQ(still.max_abs_velocity(), 0.0);
}

TEST(MinJerk, ConstantAccelerationIsExactWhenTheEndStateIsConsistent) {
  // The end state of a constant-acceleration motion needs no jerk at all.
  const double q0 = 0.1, v0 = -0.4, a0 = 0.8, T = 1.7;
  const MinJerkAxis p = min_jerk_free_end(q0, v0, a0, q0 + v0 * T + 0.5 * a0 * T * T, v0 + a0 * T, T);
  EXPECT_NEAR(p.cost(), 0.0, 1e-20);
  EXPECT_NEAR(p.max_abs_acceleration(), a0, 1e-12);
  EXPECT_NEAR(p.max_abs_velocity(), std::max(std::abs(v0), std::abs(v0 + a0 * T)), 1e-12);
}

TEST(MinJerk, NonPositiveOrNonFiniteDurationThrows) {
  EXPECT_THROW(min_jerk_free_end(0, 0, 0, 1, 0, 0.0), Error);
  EXPECT_THROW(min_jerk_free_end(0, 0, 0, 1, 0, -1.0), Error);
  EXPECT_THROW(min_jerk_free_end(0, 0, 0, 1, 0, std::nan("")), Error);
  EXPECT_THROW(min_jerk_free_end(0, 0, 0, 1, 0, INFINITY), Error);
  EXPECT_NO_THROW(min_jerk_free_end(0, 0, 0, 1, 0, 1e-3));
}
