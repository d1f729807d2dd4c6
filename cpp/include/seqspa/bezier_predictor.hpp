#pragma once
// Fast-Tracker's Bezier QP predictor for one body (METHOD.md section 6): the observation gate, the
// sliding queue, the per-axis QP (METHOD 6.4, solved exactly by DenseQp), the yaw line fit and the
// fallback; the C++ core of seqspa.prediction.BezierPredictor, which builds the Python Motion.

#include <Eigen/Core>

#include <string>
#include <vector>

#include "seqspa/dense_qp.hpp"
#include "seqspa/observation_gate.hpp"
#include "seqspa/types.hpp"

namespace seqspa {

/// Mirror of seqspa.prediction.BezierPredictorSettings (same field names; the gate is its own struct
/// and assume_static_until_ready stays in Python).
struct BezierPredictorSettings {
  int queue_size = 22;              ///< observations kept in the sliding queue, N
  int min_observations = 10;        ///< observations needed before predicting, N_min
  int degree = 5;                   ///< Bezier degree n (2..9)
  double horizon_s = 1.5;           ///< prediction horizon T_p beyond the newest observation, s
  double smoothness_weight = 1.5;   ///< lambda in lambda * N * int B''^2, dimensionless
  double confidence_kappa_s = 0.3;  ///< kappa in w_j = tanh(kappa / (t_N - t_j)), s
  double max_speed_mps = 0.3;       ///< bound on each axis' velocity control points, m/s
  double max_accel_mps2 = 1.0;      ///< bound on each axis' acceleration control points, m/s^2
  bool pass_through_newest = false;  ///< equality B(tau_N) = p_N; false: the newest point is weighted
  std::string yaw_model = "rate";    ///< "rate": weighted line fit of yaw over the queue; "hold": latest
  double max_yaw_rate_radps = 2.0;   ///< bound on the fitted yaw rate, rad/s
  double qp_eps_abs = 1e-9;          ///< active-set step and multiplier tolerance (DenseQpSettings)
  int qp_max_iter = 200;             ///< active-set working-set changes per axis
};

/// What one BezierPredictor::update did, and the Motion it holds afterwards.
struct BezierUpdate {
  PredictionStatus status = PredictionStatus::kNotReady;
  double prediction_error_m = 0.0;  ///< ||p - P_prev(t)||, m; NaN when there was no previous Motion
  bool queue_cleared = false;       ///< a gap or a run of outliers restarted the queue
  bool outlier_restart = false;     ///< the restart was a run of outliers (the caller logs it)
  int qp_iterations = 0;            ///< active-set working-set changes over the three axes
  bool has_motion = false;          ///< a Motion is held (the fields below describe it)
  bool fallback = false;            ///< that Motion is the fallback (source "bezier_fallback")
  Eigen::Matrix<double, Eigen::Dynamic, 3> control_points;  ///< (n + 1, 3), world frame, m
  Eigen::Matrix<double, Eigen::Dynamic, 3> deriv1;  ///< (n, 3) velocity control points, m/s
  Eigen::Matrix<double, Eigen::Dynamic, 3> deriv2;  ///< (n - 1, 3) acceleration control points, m/s^2
  double t_start = 0.0;             ///< s
  double duration = 1.0;            ///< s
  double t_observed = 0.0;          ///< s
  double yaw_ref = 0.0;             ///< rad; NaN when the observations carry no yaw
  double yaw_rate = 0.0;            ///< rad/s
  double residual_m = 0.0;          ///< weighted RMS fit residual, m
  int n_observations = 0;           ///< queued observations
};

/// The per-axis QP of METHOD 6.4 for a queue, in x = c - origin (see seqspa.prediction.BezierQP).
struct BezierQpData {
  Eigen::MatrixXd hessian;                              ///< (n + 1, n + 1)
  Eigen::Matrix<double, Eigen::Dynamic, 3> gradient;    ///< (n + 1, 3), one column per axis, m
  Eigen::MatrixXd ineq_matrix;                          ///< (2n - 1, n + 1): velocity then accel rows
  Eigen::VectorXd bound;                                ///< (2n - 1,): v_max then a_max
  Eigen::MatrixXd basis;                                ///< (N, n + 1) b(tau_j / T)
  Eigen::VectorXd weights;                              ///< (N,) w_j
  Eigen::Matrix<double, Eigen::Dynamic, 3> offsets;     ///< (N, 3) p_j - origin, m
  Vec3 origin = Vec3::Zero();                           ///< newest position, m
  double duration = 1.0;                                ///< T = T_h + T_p, s
};

/// Assemble the QP for times (N,) s (strictly increasing, N >= 2) and positions (N, 3) m.
BezierQpData build_bezier_qp(const Eigen::VectorXd& times, const Eigen::Matrix<double, Eigen::Dynamic, 3>& positions,
                             const BezierPredictorSettings& settings);

class BezierPredictor {
 public:
  /// Throws Error for an invalid setting (named).
  explicit BezierPredictor(const BezierPredictorSettings& settings = {},
                           const ObservationGateSettings& gate = {});

  /// Add (t s, position m, yaw rad, whether yaw is observed) and refit. Never throws for bad values:
  /// non-finite input, repeated stamps and outliers are rejected (status says which).
  BezierUpdate update(double t, const Vec3& position, double yaw, bool has_yaw);

  /// Forget every observation, the Motion and the gate's state.
  void reset();

  bool ready() const { return static_cast<int>(times_.size()) >= settings_.min_observations; }
  int n_observations() const { return static_cast<int>(times_.size()); }
  /// Yaw (rad, NaN if none) the not-ready static Motion carries: the fit with unit weights.
  double static_yaw() const;
  /// The queue at the latest successful fit (times (N,) s, positions (N, 3) m), for inspection.
  const Eigen::VectorXd& fit_times() const { return fit_times_; }
  const Eigen::Matrix<double, Eigen::Dynamic, 3>& fit_positions() const { return fit_positions_; }
  const BezierPredictorSettings& settings() const { return settings_; }

 private:
  void clear_queue();
  void fit(BezierUpdate& out);
  /// (yaw_ref, yaw_rate) of the queued yaws with weights (one per queued observation).
  void fit_yaw(const Eigen::VectorXd& times, const Eigen::VectorXd& weights, double& yaw_ref,
               double& yaw_rate) const;
  Vec3 motion_position(double t) const;
  Vec3 motion_velocity(double t) const;

  BezierPredictorSettings settings_;
  ObservationGate gate_;
  std::vector<double> times_, yaws_;  // queue, oldest first
  std::vector<Vec3> positions_;
  BezierUpdate motion_;  // the Motion held (has_motion false: none)
  Eigen::VectorXd fit_times_;
  Eigen::Matrix<double, Eigen::Dynamic, 3> fit_positions_;
};

/// predictors[k]->update(times[k], positions.row(k), yaws[k], has_yaw[k]) for every k, in order: the
/// batch update of any predictor with that update(). Throws Error when the sizes disagree or a
/// predictor is null.
template <typename Predictor>
auto update_each(const std::vector<Predictor*>& predictors, const Eigen::VectorXd& times,
                 const Eigen::Matrix<double, Eigen::Dynamic, 3>& positions, const Eigen::VectorXd& yaws,
                 const std::vector<bool>& has_yaw) {
  const std::size_t k = predictors.size();
  if (static_cast<std::size_t>(times.size()) != k || static_cast<std::size_t>(positions.rows()) != k ||
      static_cast<std::size_t>(yaws.size()) != k || has_yaw.size() != k) {
    throw Error("update_all: one time, position (3,), yaw and has_yaw per predictor (" + std::to_string(k) + ")");
  }
  for (std::size_t i = 0; i < k; ++i) {
    if (predictors[i] == nullptr) throw Error("update_all: predictor " + std::to_string(i) + " is None");
  }
  std::vector<decltype(predictors[0]->update(0.0, Vec3(), 0.0, false))> out;
  out.reserve(k);
  for (std::size_t i = 0; i < k; ++i) {
    const Eigen::Index r = static_cast<Eigen::Index>(i);
    out.push_back(predictors[i]->update(times[r], positions.row(r).transpose(), yaws[r], has_yaw[i]));
  }
  return out;
}

/// Update many predictors at once: observation k goes to predictors[k] (in order). Sizes must agree.
std::vector<BezierUpdate> update_all(const std::vector<BezierPredictor*>& predictors, const Eigen::VectorXd& times,
                                     const Eigen::Matrix<double, Eigen::Dynamic, 3>& positions,
                                     const Eigen::VectorXd& yaws, const std::vector<bool>& has_yaw);

}  // namespace seqspa
