#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "seqspa/bezier_predictor.hpp"

using namespace seqspa;

TEST(BezierPredictor, NoiseFreeConstantVelocityIsPredictedExactly) {
  BezierPredictor predictor;
  const Vec3 start(0.3, 0.4, 0.05), velocity(0.08, -0.02, 0.0);
  BezierUpdate u;
  for (int k = 0; k < 40; ++k) u = predictor.update(0.05 * k, start + 0.05 * k * velocity, 0.1, true);
  ASSERT_EQ(u.status, PredictionStatus::kUpdated);
  // A straight line is a Bezier curve: every control point on the line, evenly spaced.
  const int n = static_cast<int>(u.control_points.rows()) - 1;
  for (int i = 0; i <= n; ++i) {
    const Vec3 expected = start + (u.t_start + u.duration * i / n) * velocity;
    EXPECT_LT((u.control_points.row(i).transpose() - expected).norm(), 1e-9) << "control point " << i;
  }
  EXPECT_LT(u.residual_m, 1e-9);
  EXPECT_NEAR(u.yaw_ref, 0.1, 1e-12);
  EXPECT_NEAR(u.yaw_rate, 0.0, 1e-12);
  EXPECT_LT(u.prediction_error_m, 1e-9);
}

TEST(BezierPredictor, TheVelocityAndAccelerationBoundsHoldAtTheAnswer) {
  // A body far faster than v_max, with noise: the bounds are active and must hold.
  BezierPredictorSettings settings;
  BezierPredictor predictor(settings);
  std::mt19937 rng(1);
  std::normal_distribution<double> noise(0.0, 0.002);
  int constrained = 0;
  for (int k = 0; k < 60; ++k) {
    const double t = 0.05 * k;
    const Vec3 p(0.9 * std::sin(2.0 * t) + noise(rng), 0.5 * t + noise(rng), 0.05 + noise(rng));
    const BezierUpdate u = predictor.update(t, p, 0.0, false);
    if (u.status != PredictionStatus::kUpdated) continue;
    constrained += u.qp_iterations > 0;
    const int n = static_cast<int>(u.control_points.rows()) - 1;
    const double T = u.duration;
    for (int i = 0; i < n; ++i) {
      const Vec3 v = (n / T) * (u.control_points.row(i + 1) - u.control_points.row(i)).transpose();
      EXPECT_LE(v.cwiseAbs().maxCoeff(), settings.max_speed_mps + 1e-9);
    }
    for (int i = 0; i + 1 < n; ++i) {
      const Vec3 a = (n * (n - 1) / (T * T)) *
                     (u.control_points.row(i + 2) - 2.0 * u.control_points.row(i + 1) + u.control_points.row(i))
                         .transpose();
      EXPECT_LE(a.cwiseAbs().maxCoeff(), settings.max_accel_mps2 + 1e-9);
    }
    EXPECT_TRUE(std::isnan(u.yaw_ref));
  }
  EXPECT_GT(constrained, 10);
}

TEST(BezierPredictor, BadObservationsAreRejectedAndKeepTheMotion) {
  BezierPredictor predictor;
  for (int k = 0; k < 12; ++k) predictor.update(0.05 * k, Vec3(0.01 * k, 0.4, 0.05), 0.0, false);
  const BezierUpdate held = predictor.update(0.6, Vec3(0.12, 0.4, 0.05), 0.0, false);
  ASSERT_EQ(held.status, PredictionStatus::kUpdated);
  EXPECT_EQ(predictor.update(0.6, Vec3(0.12, 0.4, 0.05), 0.0, false).status, PredictionStatus::kRejectedTime);
  EXPECT_EQ(predictor.update(0.65, Vec3(std::nan(""), 0.4, 0.05), 0.0, false).status,
            PredictionStatus::kRejectedNonFinite);
  const BezierUpdate outlier = predictor.update(0.65, Vec3(3.0, 0.4, 0.05), 0.0, false);
  EXPECT_EQ(outlier.status, PredictionStatus::kRejectedOutlier);
  EXPECT_EQ(outlier.control_points, held.control_points);
  const BezierUpdate gap = predictor.update(2.0, Vec3(0.2, 0.4, 0.05), 0.0, false);
  EXPECT_EQ(gap.status, PredictionStatus::kNotReady);
  EXPECT_TRUE(gap.queue_cleared);
  EXPECT_EQ(predictor.n_observations(), 1);
}

TEST(BezierPredictor, InvalidSettingsThrowANamedError) {
  BezierPredictorSettings s;
  s.degree = 1;
  EXPECT_THROW(BezierPredictor{s}, Error);
  s = {};
  s.min_observations = 40;
  EXPECT_THROW(BezierPredictor{s}, Error);
  s = {};
  s.yaw_model = "spin";
  EXPECT_THROW(BezierPredictor{s}, Error);
  ObservationGateSettings g;
  g.max_gap_s = -1.0;
  EXPECT_THROW(BezierPredictor({}, g), Error);
}

TEST(BezierPredictor, UpdateAllGivesEachPredictorItsObservation) {
  BezierPredictor a, b, a_alone;
  std::vector<BezierPredictor*> both = {&a, &b};
  for (int k = 0; k < 15; ++k) {
    const double t = 0.05 * k;
    Eigen::Matrix<double, Eigen::Dynamic, 3> p(2, 3);
    p << 0.02 * k, 0.4, 0.05, -0.01 * k, 0.5, 0.3;
    const auto out = update_all(both, Eigen::Vector2d(t, t), p, Eigen::Vector2d(0.0, 0.0), {false, false});
    const BezierUpdate alone = a_alone.update(t, p.row(0).transpose(), 0.0, false);
    EXPECT_EQ(out[0].control_points, alone.control_points);
    EXPECT_EQ(out[0].status, alone.status);
  }
  EXPECT_THROW(update_all(both, Eigen::VectorXd::Zero(1), Eigen::Matrix<double, Eigen::Dynamic, 3>::Zero(2, 3),
                          Eigen::Vector2d::Zero(), {false, false}),
               Error);
}
