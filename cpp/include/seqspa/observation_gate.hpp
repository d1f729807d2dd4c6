#pragma once
// Which observations enter a predictor (METHOD 6.6 plus outlier rejection); the C++ twin of
// seqspa.prediction.observations._Gate.

#include "seqspa/types.hpp"

namespace seqspa {

/// Mirror of seqspa.prediction.ObservationGateSettings (same field names).
struct ObservationGateSettings {
  double max_gap_s = 0.5;         ///< a time gap larger than this restarts the predictor, s
  double min_time_step_s = 1e-4;  ///< a stamp closer than this to the previous one counts as repeated, s
  double outlier_speed_mps = 2.0;  ///< a jump faster than this from the last accepted sample is an outlier, m/s
  double outlier_margin_m = 0.02;  ///< distance always allowed on top of outlier_speed_mps * dt (noise), m
  int outlier_reset_count = 5;     ///< this many outliers in a row: the body really moved; restart
};

/// The outcome of one update (values as seqspa.prediction.PredictionStatus, in its order).
enum class PredictionStatus {
  kUpdated = 0,            ///< accepted and the Motion refitted
  kNotReady = 1,           ///< accepted; fewer than min_observations queued
  kFallback = 2,           ///< accepted, but the QP failed: newest position + held velocity
  kRejectedNonFinite = 3,  ///< NaN/inf time, position or yaw; ignored
  kRejectedTime = 4,       ///< time stamp not after the previous accepted one; ignored
  kRejectedOutlier = 5,    ///< jump faster than outlier_speed_mps; ignored
};

/// The gate's state between observations.
class ObservationGate {
 public:
  /// Throws Error for a non-positive or non-finite setting (outlier_margin_m may be 0).
  explicit ObservationGate(const ObservationGateSettings& settings = {});

  /// Whether (t s, p m, yaw rad) enters: kUpdated means accepted (the caller decides the real status),
  /// anything else is a rejection. `restart` is set when the queue must be cleared first and
  /// `outlier_restart` when that is because of a run of outliers. Updates the state on acceptance.
  PredictionStatus check(double t, const Vec3& p, double yaw, bool has_yaw, bool& restart, bool& outlier_restart);

  void reset();
  int outlier_run() const { return outlier_run_; }

 private:
  ObservationGateSettings settings_;
  bool has_last_ = false;
  double last_t_ = 0.0;
  Vec3 last_p_ = Vec3::Zero();
  int outlier_run_ = 0;
};

}  // namespace seqspa
