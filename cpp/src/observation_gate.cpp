#include "seqspa/observation_gate.hpp"

#include <cmath>
#include <string>

namespace seqspa {

namespace {

void require_positive(double value, const char* name) {
  if (!(std::isfinite(value) && value > 0.0)) {
    throw Error(std::string("ObservationGateSettings.") + name + " must be a finite number > 0, got " +
                std::to_string(value));
  }
}

}  // namespace

ObservationGate::ObservationGate(const ObservationGateSettings& settings) : settings_(settings) {
  require_positive(settings.max_gap_s, "max_gap_s");
  require_positive(settings.min_time_step_s, "min_time_step_s");
  require_positive(settings.outlier_speed_mps, "outlier_speed_mps");
  require_positive(settings.outlier_reset_count, "outlier_reset_count");
  if (!(std::isfinite(settings.outlier_margin_m) && settings.outlier_margin_m >= 0.0)) {
    throw Error("ObservationGateSettings.outlier_margin_m must be >= 0, got " +
                std::to_string(settings.outlier_margin_m));
  }
}

void ObservationGate::reset() {
  has_last_ = false;
  outlier_run_ = 0;
}

PredictionStatus ObservationGate::check(double t, const Vec3& p, double yaw, bool has_yaw, bool& restart,
                                        bool& outlier_restart) {
  restart = false;
  outlier_restart = false;
  if (!(std::isfinite(t) && p.allFinite() && (!has_yaw || std::isfinite(yaw)))) {
    return PredictionStatus::kRejectedNonFinite;
  }
  if (has_last_) {
    const double dt = t - last_t_;
    if (dt < settings_.min_time_step_s) return PredictionStatus::kRejectedTime;
    if (dt > settings_.max_gap_s) {
      restart = true;
    } else if ((p - last_p_).norm() > settings_.outlier_speed_mps * dt + settings_.outlier_margin_m) {
      ++outlier_run_;
      if (outlier_run_ < settings_.outlier_reset_count) return PredictionStatus::kRejectedOutlier;
      restart = true;
      outlier_restart = true;
    }
  }
  outlier_run_ = 0;
  has_last_ = true;
  last_t_ = t;
  last_p_ = p;
  return PredictionStatus::kUpdated;
}

}  // namespace seqspa
