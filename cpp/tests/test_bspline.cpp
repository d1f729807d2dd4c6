#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "seqspa/bspline.hpp"

using namespace seqspa;

namespace {

Vec6 random_vec6(std::mt19937& rng, double scale) {
  std::uniform_real_distribution<double> u(-scale, scale);
  Vec6 v;
  for (int j = 0; j < kArmDof; ++j) v[j] = u(rng);
  return v;
}

ControlPoints random_points(std::mt19937& rng, int n) {
  ControlPoints Q(kArmDof, n);
  for (int i = 0; i < n; ++i) Q.col(i) = random_vec6(rng, 1.0);
  return Q;
}

double max_abs(const Vec6& v) { return v.cwiseAbs().maxCoeff(); }

// The jerk control point Jk_m of METHOD 8.1.
Vec6 jerk_point(const ControlPoints& Q, int m, double dt) {
  return (Q.col(m + 3) - 3.0 * Q.col(m + 2) + 3.0 * Q.col(m + 1) - Q.col(m)) / (dt * dt * dt);
}

}  // namespace

TEST(Bspline, EndPointsForStateAndStateOfEndPointsAreInverses) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> dt_dist(0.02, 0.5);
  for (int trial = 0; trial < 200; ++trial) {
    const double dt = dt_dist(rng);
    JointState s;
    s.q = random_vec6(rng, 3.0);
    s.qd = random_vec6(rng, 2.0);
    s.qdd = random_vec6(rng, 5.0);
    const JointState back = state_of_end_points(end_points_for_state(s, dt), dt);
    EXPECT_LT(max_abs(back.q - s.q), 1e-12);
    EXPECT_LT(max_abs(back.qd - s.qd), 1e-11);
    EXPECT_LT(max_abs(back.qdd - s.qdd), 1e-9);

    const Eigen::Matrix<double, kArmDof, 3> Q = random_points(rng, 3);
    const Eigen::Matrix<double, kArmDof, 3> Q_back = end_points_for_state(state_of_end_points(Q, dt), dt);
    EXPECT_LT((Q_back - Q).cwiseAbs().maxCoeff(), 1e-12);
  }
}

TEST(Bspline, EvaluateAtBothEndsEqualsTheEndRelations) {
  std::mt19937 rng(2);
  for (int trial = 0; trial < 50; ++trial) {
    const int n = 4 + trial % 12;
    const double dt = 0.05 + 0.01 * trial;
    const UniformBspline spline(random_points(rng, n), dt);
    const ControlPoints& Q = spline.points();
    EXPECT_NEAR(spline.duration(), (n - 3) * dt, 1e-12);

    const JointState start = spline.evaluate(0.0);
    const JointState start_expected = state_of_end_points(Q.leftCols<3>(), dt);
    EXPECT_LT(max_abs(start.q - start_expected.q), 1e-12);
    EXPECT_LT(max_abs(start.qd - start_expected.qd), 1e-10);
    EXPECT_LT(max_abs(start.qdd - start_expected.qdd), 1e-8);

    const JointState end = spline.evaluate(spline.duration());
    const JointState end_expected = state_of_end_points(Q.rightCols<3>(), dt);
    EXPECT_LT(max_abs(end.q - end_expected.q), 1e-12);
    EXPECT_LT(max_abs(end.qd - end_expected.qd), 1e-10);
    EXPECT_LT(max_abs(end.qdd - end_expected.qdd), 1e-8);

    // Times outside [0, duration] are clamped.
    EXPECT_LT(max_abs(spline.evaluate(-1.0).q - start.q), 1e-15);
    EXPECT_LT(max_abs(spline.evaluate(spline.duration() + 1.0).q - end.q), 1e-15);
  }
}

TEST(Bspline, VelocityAndAccelerationMatchFiniteDifferencesAtInteriorTimes) {
  std::mt19937 rng(3);
  const UniformBspline spline(random_points(rng, 14), 0.15);
  std::uniform_real_distribution<double> time(0.0, spline.duration());
  const double h = 1e-6;
  int checked = 0;
  while (checked < 500) {
    const double t = time(rng);
    const double knot_offset = std::remainder(t, spline.dt());
    if (std::abs(knot_offset) < 1e-4 || t < 1e-4 || t > spline.duration() - 1e-4) continue;  // smooth here
    ++checked;
    const JointState s = spline.evaluate(t), plus = spline.evaluate(t + h), minus = spline.evaluate(t - h);
    const Vec6 qd_fd = (plus.q - minus.q) / (2.0 * h);
    const Vec6 qdd_fd = (plus.qd - minus.qd) / (2.0 * h);
    EXPECT_LT(max_abs(s.qd - qd_fd), 1e-7 * (1.0 + max_abs(s.qd))) << "t = " << t;
    EXPECT_LT(max_abs(s.qdd - qdd_fd), 1e-6 * (1.0 + max_abs(s.qdd))) << "t = " << t;
  }
}

TEST(Bspline, IntegralOfSquaredJerkEqualsDtTimesSumOfJerkPoints) {
  std::mt19937 rng(4);
  for (int trial = 0; trial < 20; ++trial) {
    const double dt = 0.05 + 0.02 * trial;
    const UniformBspline spline(random_points(rng, 5 + trial), dt);
    double reference = 0.0;
    for (int m = 0; m < spline.segments(); ++m) reference += dt * jerk_point(spline.points(), m, dt).squaredNorm();

    // Quadrature of the squared jerk from finite differences of qdd, 20 midpoints per segment.
    constexpr int kPerSegment = 20;
    const double step = dt / kPerSegment, h = 1e-4 * dt;
    double integral = 0.0;
    for (int m = 0; m < spline.segments(); ++m) {
      for (int k = 0; k < kPerSegment; ++k) {
        const double t = m * dt + (k + 0.5) * step;
        const Vec6 jerk = (spline.evaluate(t + h).qdd - spline.evaluate(t - h).qdd) / (2.0 * h);
        integral += step * jerk.squaredNorm();
      }
    }
    EXPECT_NEAR(integral, reference, 1e-6 * reference) << "trial " << trial;
  }
}

TEST(Bspline, FitReproducesACubicPolynomialExactly) {
  std::mt19937 rng(5);
  for (int trial = 0; trial < 20; ++trial) {
    const int K = 4 + trial;
    const double dt = 0.05 + 0.01 * trial;
    const Vec6 c0 = random_vec6(rng, 1.0), c1 = random_vec6(rng, 1.0), c2 = random_vec6(rng, 1.0),
               c3 = random_vec6(rng, 1.0);
    const auto poly = [&](double t) {
      JointState s;
      s.q = c0 + c1 * t + c2 * t * t + c3 * t * t * t;
      s.qd = c1 + 2.0 * c2 * t + 3.0 * c3 * t * t;
      s.qdd = 2.0 * c2 + 6.0 * c3 * t;
      return s;
    };
    Eigen::Matrix<double, kArmDof, Eigen::Dynamic> knots(kArmDof, K + 1);
    for (int m = 0; m <= K; ++m) knots.col(m) = poly(m * dt).q;
    const JointState start = poly(0.0), end = poly(K * dt);
    const ControlPoints Q = fit_bspline(knots, start, end, dt);
    ASSERT_EQ(Q.cols(), K + 3);
    const UniformBspline spline(Q, dt);

    // The start / end velocity and acceleration rows hold.
    const JointState s0 = spline.evaluate(0.0), s1 = spline.evaluate(spline.duration());
    EXPECT_LT(max_abs(s0.qd - start.qd), 1e-8);
    EXPECT_LT(max_abs(s0.qdd - start.qdd), 1e-6);
    EXPECT_LT(max_abs(s1.qd - end.qd), 1e-8);
    EXPECT_LT(max_abs(s1.qdd - end.qdd), 1e-6);

    // A cubic lies in the spline space: the fit is the polynomial everywhere.
    std::uniform_real_distribution<double> time(0.0, spline.duration());
    for (int k = 0; k < 50; ++k) {
      const double t = time(rng);
      const JointState fit = spline.evaluate(t), exact = poly(t);
      EXPECT_LT(max_abs(fit.q - exact.q), 1e-9) << "trial " << trial << " t " << t;
      EXPECT_LT(max_abs(fit.qd - exact.qd), 1e-8);
      EXPECT_LT(max_abs(fit.qdd - exact.qdd), 1e-6);
    }
  }
}

TEST(Bspline, FitMeetsTheEndStatesExactlyAndTheInnerKnotsOfAQuintic) {
  // A quintic is not in the spline space: the end states still hold exactly (the optimizer keeps the
  // first and last three control points there), and knots 2..K-2 are interpolated.
  std::mt19937 rng(9);
  for (int K : {4, 5, 8, 30}) {
    const double dt = 0.1;
    Vec6 c[6];
    for (auto& ci : c) ci = random_vec6(rng, 0.5);
    const auto q = [&](double t) {
      Vec6 out = Vec6::Zero();
      for (int p = 5; p >= 0; --p) out = out * t + c[p];
      return out;
    };
    const auto numeric = [&](double t, int order) {  // central differences of q
      const double h = 1e-4;
      return order == 1 ? Vec6((q(t + h) - q(t - h)) / (2 * h)) : Vec6((q(t + h) - 2 * q(t) + q(t - h)) / (h * h));
    };
    Eigen::Matrix<double, kArmDof, Eigen::Dynamic> knots(kArmDof, K + 1);
    for (int m = 0; m <= K; ++m) knots.col(m) = q(m * dt);
    JointState start{q(0.0), numeric(0.0, 1), numeric(0.0, 2)}, end{q(K * dt), numeric(K * dt, 1), numeric(K * dt, 2)};
    const UniformBspline spline(fit_bspline(knots, start, end, dt), dt);
    const JointState s0 = spline.evaluate(0.0), s1 = spline.evaluate(spline.duration());
    EXPECT_LT(max_abs(s0.q - start.q), 1e-12) << K;
    EXPECT_LT(max_abs(s0.qd - start.qd), 1e-10) << K;
    EXPECT_LT(max_abs(s0.qdd - start.qdd), 1e-8) << K;
    EXPECT_LT(max_abs(s1.q - end.q), 1e-12) << K;
    EXPECT_LT(max_abs(s1.qd - end.qd), 1e-10) << K;
    EXPECT_LT(max_abs(s1.qdd - end.qdd), 1e-8) << K;
    for (int m = 2; m <= K - 2; ++m) EXPECT_LT(max_abs(spline.evaluate(m * dt).q - knots.col(m)), 1e-12) << K << " " << m;
  }
}

TEST(Bspline, BadInputThrows) {
  std::mt19937 rng(6);
  EXPECT_THROW(UniformBspline(random_points(rng, 3), 0.1), Error);
  EXPECT_THROW(UniformBspline(random_points(rng, 0), 0.1), Error);
  EXPECT_THROW(UniformBspline(random_points(rng, 5), 0.0), Error);
  EXPECT_THROW(UniformBspline(random_points(rng, 5), -0.1), Error);
  EXPECT_THROW(UniformBspline(random_points(rng, 5), std::nan("")), Error);
  EXPECT_THROW(UniformBspline(random_points(rng, 5), INFINITY), Error);
  ControlPoints with_nan = random_points(rng, 5);
  with_nan(2, 3) = std::nan("");
  EXPECT_THROW(UniformBspline(with_nan, 0.1), Error);
  EXPECT_NO_THROW(UniformBspline(random_points(rng, 4), 0.1));

  const JointState rest;
  EXPECT_THROW(fit_bspline(Eigen::Matrix<double, kArmDof, Eigen::Dynamic>(kArmDof, 1), rest, rest, 0.1), Error);
  EXPECT_THROW(fit_bspline(Eigen::Matrix<double, kArmDof, Eigen::Dynamic>::Zero(kArmDof, 4), rest, rest, 0.1), Error);
  EXPECT_NO_THROW(fit_bspline(Eigen::Matrix<double, kArmDof, Eigen::Dynamic>::Zero(kArmDof, 5), rest, rest, 0.1));
}

TEST(Bspline, FitRejectsANonPositiveKnotSpanAndNonFiniteSamples) {
  std::mt19937 rng(7);
  const JointState rest;
  const Eigen::Matrix<double, kArmDof, Eigen::Dynamic> knots = random_points(rng, 9);
  EXPECT_THROW(fit_bspline(knots, rest, rest, 0.0), Error);
  EXPECT_THROW(fit_bspline(knots, rest, rest, -0.1), Error);
  Eigen::Matrix<double, kArmDof, Eigen::Dynamic> with_nan = knots;
  with_nan(1, 4) = std::nan("");
  EXPECT_THROW(fit_bspline(with_nan, rest, rest, 0.1), Error);
  JointState bad_start;
  bad_start.qd[0] = std::nan("");
  EXPECT_THROW(fit_bspline(knots, bad_start, rest, 0.1), Error);
}

namespace {

// Cox-de Boor recursion for the cubic B-spline basis on the uniform knots u_i = (i - 3) dt: control
// point Q_i is weighted by N_{i,3}(t), whose support is [u_i, u_{i+4}].
double cox_de_boor(int i, int degree, double t, double dt) {
  const double u_i = (i - 3) * dt;
  if (degree == 0) return (t >= u_i && t < u_i + dt) ? 1.0 : 0.0;
  const double left = (t - u_i) / (degree * dt);
  const double right = (u_i + (degree + 1) * dt - t) / (degree * dt);
  return left * cox_de_boor(i, degree - 1, t, dt) + right * cox_de_boor(i + 1, degree - 1, t, dt);
}

}  // namespace

TEST(Bspline, EvaluateMatchesTheCoxDeBoorRecursion) {
  std::mt19937 rng(8);
  for (int trial = 0; trial < 20; ++trial) {
    const int n = 4 + trial;
    const double dt = 0.03 + 0.02 * trial;
    const UniformBspline spline(random_points(rng, n), dt);
    std::uniform_real_distribution<double> time(0.0, spline.duration());
    for (int k = 0; k < 40; ++k) {
      const double t = k == 0 ? 0.0 : time(rng);
      Vec6 reference = Vec6::Zero();
      double weight_sum = 0.0;
      for (int i = 0; i < n; ++i) {
        const double w = cox_de_boor(i, 3, t, dt);
        reference += w * spline.points().col(i);
        weight_sum += w;
      }
      EXPECT_NEAR(weight_sum, 1.0, 1e-12);  // partition of unity
      EXPECT_LT(max_abs(spline.evaluate(t).q - reference), 1e-12) << "trial " << trial << " t " << t;
    }
  }
}

TEST(Bspline, ControlPointsOnALineGiveThatLineWithConstantVelocity) {
  // Uniform B-splines reproduce linear functions: Q_i = a + b (i - 1) dt gives q(t) = a + b t.
  std::mt19937 rng(9);
  const double dt = 0.12;
  const Vec6 a = random_vec6(rng, 1.0), b = random_vec6(rng, 2.0);
  ControlPoints Q(kArmDof, 11);
  for (int i = 0; i < Q.cols(); ++i) Q.col(i) = a + b * ((i - 1) * dt);
  const UniformBspline spline(Q, dt);
  for (int k = 0; k <= 100; ++k) {
    const double t = spline.duration() * k / 100.0;
    const JointState s = spline.evaluate(t);
    EXPECT_LT(max_abs(s.q - (a + b * t)), 1e-12) << "t " << t;
    EXPECT_LT(max_abs(s.qd - b), 1e-11);
    EXPECT_LT(max_abs(s.qdd), 1e-9);
  }
}

TEST(Bspline, VelocityAndAccelerationStayInsideTheControlPointHulls) {
  std::mt19937 rng(10);
  for (int trial = 0; trial < 10; ++trial) {
    const double dt = 0.05 + 0.03 * trial;
    const UniformBspline spline(random_points(rng, 6 + trial), dt);
    const ControlPoints& Q = spline.points();
    Vec6 v_bound = Vec6::Zero(), a_bound = Vec6::Zero();
    for (int i = 0; i + 1 < Q.cols(); ++i) v_bound = v_bound.cwiseMax(((Q.col(i + 1) - Q.col(i)) / dt).cwiseAbs());
    for (int i = 0; i + 2 < Q.cols(); ++i)
      a_bound = a_bound.cwiseMax(((Q.col(i + 2) - 2.0 * Q.col(i + 1) + Q.col(i)) / (dt * dt)).cwiseAbs());
    for (int k = 0; k <= 2000; ++k) {
      const JointState s = spline.evaluate(spline.duration() * k / 2000.0);
      EXPECT_TRUE((s.qd.cwiseAbs().array() <= v_bound.array() * (1 + 1e-12) + 1e-12).all());
      EXPECT_TRUE((s.qdd.cwiseAbs().array() <= a_bound.array() * (1 + 1e-12) + 1e-10).all());
    }
  }
}

TEST(Bspline, PositionVelocityAndAccelerationAreContinuousAcrossKnots) {
  std::mt19937 rng(11);
  const double dt = 0.1;
  const UniformBspline spline(random_points(rng, 12), dt);
  for (int m = 1; m < spline.segments(); ++m) {
    const double t = m * dt, e = 1e-9;
    const JointState before = spline.evaluate(t - e), after = spline.evaluate(t + e);
    EXPECT_LT(max_abs(before.q - after.q), 1e-7);
    EXPECT_LT(max_abs(before.qd - after.qd), 1e-5);
    EXPECT_LT(max_abs(before.qdd - after.qdd), 1e-3);  // |jerk| ~ 1e4 rad/s^3 here: C2, not C3
  }
}

TEST(Bspline, FitErrorMessagesNameTheField) {
  std::mt19937 rng(12);
  const JointState rest;
  const Eigen::Matrix<double, kArmDof, Eigen::Dynamic> knots = random_points(rng, 6);
  try {
    fit_bspline(knots, rest, rest, -1.0);
    FAIL() << "expected seqspa::Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("dt"), std::string::npos) << e.what();
  }
  JointState bad_end;
  bad_end.qdd[5] = INFINITY;
  try {
    fit_bspline(knots, rest, bad_end, 0.1);
    FAIL() << "expected seqspa::Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("end.qdd"), std::string::npos) << e.what();
  }
}
