#pragma once
// The multi-model predictor (issue 19): a bank of motion models fed the same gated observations (the
// Bezier QP predictor, a straight line fitted since the latest detected speed change, and two
// constant-turn models from constant-acceleration Kalman filters), scored online by their own past
// predictions against each new observation; the Motion is the best-scored model's. The C++ core of
// seqspa.prediction.MultiModelPredictor. Nothing is allocated per update except inside the Bezier fit.

#include <Eigen/Core>

#include <array>
#include <vector>

#include "seqspa/bezier_predictor.hpp"
#include "seqspa/observation_gate.hpp"
#include "seqspa/types.hpp"

namespace seqspa {

/// Models of the bank, in score order (their names in Python: kMultiModelNames).
enum class MotionModel { kBezier = 0, kLine = 1, kTurn = 2, kTurnAgile = 3 };
constexpr int kMotionModels = 4;

/// Mirror of seqspa.prediction.MultiModelPredictorSettings (same field names; the Bezier model's
/// settings and the gate are their own structs). [R] values: tuned on the prediction benchmark's
/// seed 1 (12 trials per family), reported on seeds 0 and 2 (see the Python docstring).
struct MultiModelPredictorSettings {
  double position_noise_m = 0.002;      ///< measurement noise std per axis, m (the simulator's)
  int line_window = 30;                 ///< kLine: observations fitted at most [R seed 1]
  int line_min_segment = 5;             ///< kLine: observations on each side of a speed change [R seed 1]
  double line_break_threshold = 30.0;   ///< kLine: residual drop / noise variance that is a change [R seed 1]
  double turn_jerk_psd = 1e-5;          ///< kTurn's constant-acceleration filter: white jerk, m^2/s^5
  double agile_jerk_psd = 1e-4;         ///< kTurnAgile's filter: white jerk, m^2/s^5 [R seed 1]
  double initial_speed_std_mps = 0.3;   ///< prior std of each velocity component, m/s
  double initial_accel_std_mps2 = 1.0;  ///< prior std of each acceleration component, m/s^2
  double max_turn_rate_radps = 3.0;     ///< bound on the turn models' turn rate, rad/s [R]
  double score_forgetting = 0.98;       ///< score <- f score + (1 - f) error per update [R seed 1]
  double score_window_s = 1.5;          ///< predictions up to this old are scored, s [R: the horizon]
  int warm_observations = 20;           ///< predictions from fewer observations are not scored [R seed 1]
  int default_model = 1;                ///< the model used before any score exists (kLine) [R seed 1]
};

/// One update: the Bezier-shaped result (the Motion of the selected model) and which model that is.
struct MultiModelUpdate {
  BezierUpdate update;                       ///< status, errors and the selected model's Motion
  int model = 0;                             ///< the selected MotionModel
  std::array<double, kMotionModels> scores;  ///< each model's score, m (NaN: not scored yet)
};

class MultiModelPredictor {
 public:
  /// Throws Error for an invalid setting (named).
  explicit MultiModelPredictor(const MultiModelPredictorSettings& settings = {},
                               const BezierPredictorSettings& bezier = {},
                               const ObservationGateSettings& gate = {});

  /// Add (t s, position m, yaw rad, whether yaw is observed), rescore and refit every model. Never throws
  /// for bad values (the Bezier model's gate rejects them; the status says why).
  MultiModelUpdate update(double t, const Vec3& position, double yaw, bool has_yaw);

  /// Forget every observation, score and Motion.
  void reset();

  bool ready() const { return bezier_.ready(); }
  int n_observations() const { return bezier_.n_observations(); }
  double static_yaw() const { return bezier_.static_yaw(); }
  const MultiModelPredictorSettings& settings() const { return settings_; }
  /// Each model's score after the latest update, m (NaN before the first score).
  std::array<double, kMotionModels> scores() const;
  /// The model whose Motion is held (a MotionModel value).
  int model() const { return model_; }

  /// A model's curve: degree-n Bezier control points on [t_start, t_start + duration], straight tail;
  /// with the power-basis coefficients (finish()) that position() evaluates by Horner's rule.
  struct Curve {
    Eigen::Matrix<double, Eigen::Dynamic, 3, 0, 10, 3> control_points;  ///< (n + 1, 3), m
    double t_start = 0.0;                                               ///< s
    double duration = 1.0;                                              ///< s
    std::array<Vec3, 10> power;  ///< power-basis coefficients a_k (m / s^k) in tau = t - t_start
    Vec3 end_velocity = Vec3::Zero();  ///< the tail's velocity, m/s
    Vec3 start_velocity = Vec3::Zero();  ///< velocity at t_start (the line before it), m/s
    void finish();                     ///< set power and the end velocities from control_points
    Vec3 position(double t) const;     ///< m, at t s
  };

 private:
  /// A white-noise integrator chain per axis (state p, v[, a]); the three axes share P.
  template <int N>
  struct AxisKalman {
    Eigen::Matrix<double, N, 3> x = Eigen::Matrix<double, N, 3>::Zero();
    Eigen::Matrix<double, N, N> cov = Eigen::Matrix<double, N, N>::Zero();
    double t = 0.0;
    int count = 0;
    void filter(double t_new, const Vec3& p, double psd, double noise_var,
                const MultiModelPredictorSettings& s);
  };
  /// A time's predictions of every model, kept to be scored.
  struct Entry {
    double t_made = 0.0;
    std::array<Curve, kMotionModels> curves;
  };

  void restart();
  void score(double t, const Vec3& p);
  /// kLine: add (t, p) to the window, detect a speed change, and fit the line at t.
  void fit_line(double t, const Vec3& p, Curve& out);
  void polynomial_curve(const Eigen::Matrix<double, 3, 3>& coefficients, int order, double t,
                        Curve& out) const;
  void turn_curve(const Eigen::Matrix<double, 3, 3>& state, double t, Curve& out) const;
  void bezier_curve(const BezierUpdate& u, double t, Curve& out) const;

  MultiModelPredictorSettings settings_;
  BezierPredictor bezier_;
  int degree_;
  double horizon_s_;
  AxisKalman<3> turn_, agile_;
  std::array<double, 64> line_t_{};  ///< kLine's window, oldest first (line_window <= 64)
  std::array<Vec3, 64> line_p_{};
  int line_n_ = 0;
  int count_ = 0;  ///< observations since the last restart
  Eigen::Matrix<double, 10, 10> turn_fit_;  ///< top-left (n + 1, n + 1): node samples -> control points
  std::array<double, 10> turn_nodes_{};      ///< (n + 1) node parameters s in [0, 1]
  std::vector<Entry> ring_;  ///< fixed capacity; entries [head_ - size_, head_) modulo capacity
  int head_ = 0, size_ = 0;
  std::array<double, kMotionModels> scores_, score_sums_;  ///< scores (m) and their weighted sums
  double score_weight_ = 0.0;                                ///< sum of the scores' weights
  bool scored_ = false;
  BezierUpdate motion_;  ///< the held (selected) Motion; has_motion false: none
  Curve motion_curve_;
  int model_ = 1;
};

/// Update many predictors at once: observation k goes to predictors[k] (in order). Sizes must agree.
std::vector<MultiModelUpdate> update_all(const std::vector<MultiModelPredictor*>& predictors,
                                         const Eigen::VectorXd& times,
                                         const Eigen::Matrix<double, Eigen::Dynamic, 3>& positions,
                                         const Eigen::VectorXd& yaws, const std::vector<bool>& has_yaw);

}  // namespace seqspa
