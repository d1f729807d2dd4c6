#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "seqspa/multi_model_predictor.hpp"

using namespace seqspa;

namespace {

constexpr double kDt = 0.05;  // 20 Hz

/// A circle of radius 0.5 m at 0.08 m/s (k-th sample), 2 mm noise when rng is given.
Vec3 circle(int k, std::mt19937* rng) {
  std::normal_distribution<double> noise(0.0, 0.002);
  const double a = 0.16 * kDt * k;
  Vec3 p(0.5 * std::cos(a), 0.5 * std::sin(a), 0.05);
  if (rng != nullptr) p += Vec3(noise(*rng), noise(*rng), noise(*rng));
  return p;
}

}  // namespace

TEST(MultiModelPredictor, ANoiseFreeLineIsPredictedExactlyByTheSelectedModel) {
  MultiModelPredictor predictor;
  const Vec3 start(0.3, 0.4, 0.05), velocity(0.08, -0.02, 0.0);
  MultiModelUpdate u;
  for (int k = 0; k < 60; ++k) u = predictor.update(kDt * k, start + kDt * k * velocity, 0.1, true);
  ASSERT_EQ(u.update.status, PredictionStatus::kUpdated);
  const int n = static_cast<int>(u.update.control_points.rows()) - 1;
  ASSERT_EQ(n, 5);
  EXPECT_DOUBLE_EQ(u.update.t_observed, kDt * 59);
  for (int i = 0; i <= n; ++i) {
    const double t = u.update.t_start + u.update.duration * i / n;
    EXPECT_LT((u.update.control_points.row(i).transpose() - (start + t * velocity)).norm(), 1e-6) << i;
  }
  EXPECT_LT(u.update.prediction_error_m, 1e-6);
  EXPECT_NEAR(u.update.yaw_ref, 0.1, 1e-12);
}

TEST(MultiModelPredictor, ANoisyCircleSelectsATurnModel) {
  MultiModelPredictor predictor;
  std::mt19937 rng(3);
  MultiModelUpdate u;
  for (int k = 0; k < 100; ++k) u = predictor.update(kDt * k, circle(k, &rng), 0.0, false);
  EXPECT_TRUE(u.model == static_cast<int>(MotionModel::kTurn) ||
              u.model == static_cast<int>(MotionModel::kTurnAgile))
      << "model " << u.model;
  // the selected curve 1.5 s ahead within 2 cm of the circle
  MultiModelPredictor::Curve curve;
  curve.control_points = u.update.control_points;
  curve.t_start = u.update.t_start;
  curve.duration = u.update.duration;
  curve.finish();
  EXPECT_LT((curve.position(kDt * 99 + 1.5) - circle(99 + 30, nullptr)).norm(), 0.02);
}

TEST(MultiModelPredictor, RejectedObservationsKeepTheMotion) {
  MultiModelPredictor predictor;
  for (int k = 0; k < 40; ++k) predictor.update(kDt * k, circle(k, nullptr), 0.0, false);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(predictor.update(kDt * 40, Vec3(nan, 0.0, 0.0), 0.0, false).update.status,
            PredictionStatus::kRejectedNonFinite);
  const MultiModelUpdate repeated = predictor.update(kDt * 39, circle(39, nullptr), 0.0, false);
  EXPECT_EQ(repeated.update.status, PredictionStatus::kRejectedTime);
  EXPECT_TRUE(repeated.update.has_motion);
}

TEST(MultiModelPredictor, InvalidSettingsAreNamed) {
  MultiModelPredictorSettings settings;
  settings.score_forgetting = 1.0;
  EXPECT_THROW(MultiModelPredictor{settings}, Error);
  settings = MultiModelPredictorSettings();
  settings.line_window = 100;
  try {
    MultiModelPredictor{settings};
    FAIL() << "no throw";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("line_window"), std::string::npos);
  }
}
