// The Bezier QP predictor (METHOD 6): the same arithmetic as seqspa/prediction/bezier.py, with the
// per-axis QP solved exactly by the active-set DenseQp instead of ProxQP.
#include "seqspa/bezier_predictor.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace seqspa {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kPi = 3.14159265358979323846;

double binomial(int n, int k) {
  double c = 1.0;
  for (int i = 1; i <= k; ++i) c = c * (n - k + i) / i;
  return std::round(c);
}

/// Bernstein basis (k, n + 1) at parameters s (as seqspa.prediction.bernstein_basis, by products).
Eigen::MatrixXd bernstein_basis(int n, const Eigen::VectorXd& s) {
  Eigen::MatrixXd b(s.size(), n + 1);
  std::vector<double> up(static_cast<std::size_t>(n + 1)), down(static_cast<std::size_t>(n + 1));
  std::vector<double> binom(static_cast<std::size_t>(n + 1));  // C(n, i), once per call
  for (int i = 0; i <= n; ++i) binom[static_cast<std::size_t>(i)] = binomial(n, i);
  for (Eigen::Index j = 0; j < s.size(); ++j) {
    up[0] = down[0] = 1.0;
    for (int i = 1; i <= n; ++i) {
      up[static_cast<std::size_t>(i)] = up[static_cast<std::size_t>(i - 1)] * s[j];
      down[static_cast<std::size_t>(i)] = down[static_cast<std::size_t>(i - 1)] * (1.0 - s[j]);
    }
    for (int i = 0; i <= n; ++i) {
      b(j, i) = binom[static_cast<std::size_t>(i)] * up[static_cast<std::size_t>(i)] *
                down[static_cast<std::size_t>(n - i)];
    }
  }
  return b;
}

/// Forward differences of the given order (rows, n_points).
Eigen::MatrixXd difference_matrix(int n_points, int order) {
  Eigen::MatrixXd d = Eigen::MatrixXd::Identity(n_points, n_points);
  for (int o = 0; o < order; ++o) {
    const Eigen::Index r = d.rows() - 1;
    const Eigen::MatrixXd next = d.bottomRows(r) - d.topRows(r);
    d = next;
  }
  return d;
}

Eigen::MatrixXd bernstein_gram(int m) {
  Eigen::MatrixXd g(m + 1, m + 1);
  for (int i = 0; i <= m; ++i) {
    for (int k = 0; k <= m; ++k) {
      g(i, k) = binomial(m, i) * binomial(m, k) / ((2 * m + 1) * binomial(2 * m, i + k));
    }
  }
  return g;
}

/// np.unwrap (period 2 pi, discontinuity pi) of v.
std::vector<double> unwrap(const std::vector<double>& v) {
  std::vector<double> out(v);
  double correction = 0.0;
  for (std::size_t i = 1; i < v.size(); ++i) {
    const double dd = v[i] - v[i - 1];
    double ddmod = std::fmod(dd + kPi, 2.0 * kPi);  // Python-style modulo: the sign of the divisor
    if (ddmod < 0.0) ddmod += 2.0 * kPi;
    ddmod -= kPi;
    if (ddmod == -kPi && dd > 0.0) ddmod = kPi;
    if (std::fabs(dd) >= kPi) correction += ddmod - dd;
    out[i] = v[i] + correction;
  }
  return out;
}

void require_positive(double value, const char* name) {
  if (!(std::isfinite(value) && value > 0.0)) {
    throw Error(std::string("BezierPredictorSettings.") + name + " must be a finite number > 0, got " +
                std::to_string(value));
  }
}

/// The QP's time-independent pieces for one degree: difference matrices and D2' G_{n-2} D2.
struct DegreeConstants {
  Eigen::MatrixXd d1, d2, accel_gram;
};

/// DegreeConstants of degree n (2..9), computed once per process (thread-safe static).
const DegreeConstants& degree_constants(int n) {
  static const std::vector<DegreeConstants> table = [] {
    std::vector<DegreeConstants> t(10);
    for (int m = 2; m < 10; ++m) {
      DegreeConstants& c = t[static_cast<std::size_t>(m)];
      c.d1 = difference_matrix(m + 1, 1);
      c.d2 = difference_matrix(m + 1, 2);
      c.accel_gram = c.d2.transpose() * bernstein_gram(m - 2) * c.d2;
    }
    return t;
  }();
  return table[static_cast<std::size_t>(n)];
}

}  // namespace

BezierQpData build_bezier_qp(const Eigen::VectorXd& times, const Eigen::Matrix<double, Eigen::Dynamic, 3>& positions,
                             const BezierPredictorSettings& settings) {
  const int n = settings.degree;
  const Eigen::Index n_obs = times.size();
  if (n_obs < 2 || positions.rows() != n_obs) {
    throw Error("build_bezier_qp: need (N,) times and (N, 3) positions with N >= 2, got " + std::to_string(n_obs) +
                " and " + std::to_string(positions.rows()));
  }
  if (n < 2 || n > 9) throw Error("build_bezier_qp: the degree must be in [2, 9], got " + std::to_string(n));
  require_finite(times, "build_bezier_qp: times");
  require_finite(positions, "build_bezier_qp: positions");
  for (Eigen::Index j = 1; j < n_obs; ++j) {
    if (!(times[j] > times[j - 1])) throw Error("build_bezier_qp: times must be strictly increasing");
  }
  BezierQpData qp;
  const Eigen::VectorXd tau = times.array() - times[0];
  qp.duration = tau[n_obs - 1] + settings.horizon_s;
  const double T = qp.duration;
  qp.basis = bernstein_basis(n, tau / T);
  qp.weights.resize(n_obs);
  for (Eigen::Index j = 0; j < n_obs; ++j) {
    const double age = times[n_obs - 1] - times[j];
    qp.weights[j] = age > 0.0 ? std::tanh(settings.confidence_kappa_s / age) : 1.0;
  }
  qp.origin = positions.row(n_obs - 1).transpose();
  qp.offsets = positions.rowwise() - qp.origin.transpose();
  const double acc_scale = n * (n - 1) / (T * T);
  const DegreeConstants& constants = degree_constants(n);
  const Eigen::MatrixXd &d1 = constants.d1, &d2 = constants.d2, &accel_gram = constants.accel_gram;
  const double smooth_scale = settings.smoothness_weight * static_cast<double>(n_obs) * T * (acc_scale * acc_scale);
  const Eigen::MatrixXd weighted = qp.weights.asDiagonal() * qp.basis;  // (basis * w[:, None])
  Eigen::MatrixXd hessian = 2.0 * (weighted.transpose() * qp.basis + smooth_scale * accel_gram);
  qp.hessian = 0.5 * (hessian + hessian.transpose());
  qp.gradient = -2.0 * (weighted.transpose() * qp.offsets);
  qp.ineq_matrix.resize(2 * n - 1, n + 1);
  qp.ineq_matrix.topRows(n) = (n / T) * d1;
  qp.ineq_matrix.bottomRows(n - 1) = acc_scale * d2;
  qp.bound.resize(2 * n - 1);
  qp.bound.head(n).setConstant(settings.max_speed_mps);
  qp.bound.tail(n - 1).setConstant(settings.max_accel_mps2);
  return qp;
}

BezierPredictor::BezierPredictor(const BezierPredictorSettings& settings, const ObservationGateSettings& gate)
    : settings_(settings), gate_(gate) {
  const BezierPredictorSettings& s = settings;
  require_positive(s.queue_size, "queue_size");
  require_positive(s.min_observations, "min_observations");
  require_positive(s.horizon_s, "horizon_s");
  require_positive(s.smoothness_weight, "smoothness_weight");
  require_positive(s.confidence_kappa_s, "confidence_kappa_s");
  require_positive(s.max_speed_mps, "max_speed_mps");
  require_positive(s.max_accel_mps2, "max_accel_mps2");
  require_positive(s.max_yaw_rate_radps, "max_yaw_rate_radps");
  require_positive(s.qp_eps_abs, "qp_eps_abs");
  require_positive(s.qp_max_iter, "qp_max_iter");
  if (s.degree < 2 || s.degree > 9) {
    throw Error("BezierPredictorSettings.degree must be in [2, 9], got " + std::to_string(s.degree));
  }
  if (s.min_observations < 3 || s.min_observations > s.queue_size) {
    throw Error("BezierPredictorSettings.min_observations must be in [3, queue_size], got " +
                std::to_string(s.min_observations) + " (queue_size " + std::to_string(s.queue_size) + ")");
  }
  if (s.yaw_model != "rate" && s.yaw_model != "hold") {
    throw Error("BezierPredictorSettings.yaw_model must be 'rate' or 'hold', got '" + s.yaw_model + "'");
  }
  times_.reserve(static_cast<std::size_t>(s.queue_size));
  yaws_.reserve(static_cast<std::size_t>(s.queue_size));
  positions_.reserve(static_cast<std::size_t>(s.queue_size));
}

void BezierPredictor::clear_queue() {
  times_.clear();
  yaws_.clear();
  positions_.clear();
  motion_.has_motion = false;
}

void BezierPredictor::reset() {
  clear_queue();
  gate_.reset();
}

BezierUpdate BezierPredictor::update(double t, const Vec3& position, double yaw, bool has_yaw) {
  BezierUpdate out;
  out.prediction_error_m = kNaN;
  bool restart = false, outlier_restart = false;
  const PredictionStatus gate = gate_.check(t, position, yaw, has_yaw, restart, outlier_restart);
  if (gate != PredictionStatus::kUpdated) {
    // Rejected: the held Motion is unchanged.
    const PredictionStatus status = gate;
    out = motion_;
    out.status = status;
    out.prediction_error_m = kNaN;
    out.queue_cleared = out.outlier_restart = false;
    out.qp_iterations = 0;
    return out;
  }
  if (restart) {
    clear_queue();
  } else if (motion_.has_motion) {
    out.prediction_error_m = (position - motion_position(t)).norm();
  }
  if (static_cast<int>(times_.size()) == settings_.queue_size) {
    times_.erase(times_.begin());
    yaws_.erase(yaws_.begin());
    positions_.erase(positions_.begin());
  }
  times_.push_back(t);
  yaws_.push_back(has_yaw ? yaw : kNaN);
  positions_.push_back(position);
  const double error = out.prediction_error_m;
  if (!ready()) {
    motion_.has_motion = false;
    out = motion_;
    out.status = PredictionStatus::kNotReady;
    out.n_observations = n_observations();
  } else {
    fit(out);
  }
  out.prediction_error_m = error;
  out.queue_cleared = restart;
  out.outlier_restart = outlier_restart;
  return out;
}

double BezierPredictor::static_yaw() const {
  if (times_.empty()) return kNaN;
  const Eigen::VectorXd times = Eigen::Map<const Eigen::VectorXd>(times_.data(), n_observations());
  double yaw_ref = kNaN, yaw_rate = 0.0;
  fit_yaw(times, Eigen::VectorXd::Ones(times.size()), yaw_ref, yaw_rate);
  return yaw_ref;
}

void BezierPredictor::fit(BezierUpdate& out) {
  const int n = settings_.degree;
  const Eigen::Index n_obs = n_observations();
  const Eigen::VectorXd times = Eigen::Map<const Eigen::VectorXd>(times_.data(), n_obs);
  Eigen::Matrix<double, Eigen::Dynamic, 3> positions(n_obs, 3);
  for (Eigen::Index j = 0; j < n_obs; ++j) positions.row(j) = positions_[static_cast<std::size_t>(j)].transpose();
  const BezierQpData qp = build_bezier_qp(times, positions, settings_);
  Eigen::MatrixXd eq(settings_.pass_through_newest ? 1 : 0, n + 1);
  if (settings_.pass_through_newest) eq = qp.basis.bottomRows(1);
  const DenseQp solver(qp.hessian, eq, qp.ineq_matrix, -qp.bound, qp.bound);
  DenseQpSettings qp_settings;
  qp_settings.tolerance = settings_.qp_eps_abs;
  qp_settings.max_iterations = settings_.qp_max_iter;
  const Eigen::VectorXd zero_b = Eigen::VectorXd::Zero(eq.rows()), x0 = Eigen::VectorXd::Zero(n + 1);
  Eigen::Matrix<double, Eigen::Dynamic, 3> ctrl(n + 1, 3);
  bool ok = true;
  int iterations = 0;
  for (int axis = 0; axis < 3 && ok; ++axis) {
    // x = 0 (every control point at the newest observation) is always feasible.
    const DenseQpResult r = solver.solve(qp.gradient.col(axis), zero_b, x0, qp_settings);
    iterations += r.iterations;
    ok = r.status == DenseQpStatus::kSolved && r.x.allFinite();
    if (ok) ctrl.col(axis) = r.x;
  }
  double yaw_ref = kNaN, yaw_rate = 0.0;
  fit_yaw(times, qp.weights, yaw_ref, yaw_rate);
  out.qp_iterations = iterations;
  out.n_observations = static_cast<int>(n_obs);
  out.yaw_ref = yaw_ref;
  out.yaw_rate = yaw_rate;
  out.has_motion = true;
  if (!ok) {
    // Newest position with the previous Motion's velocity there (zero if none), clipped to v_max.
    Vec3 velocity = Vec3::Zero();
    const double t_n = times[n_obs - 1];
    if (motion_.has_motion) {
      velocity = motion_velocity(t_n).cwiseMax(-settings_.max_speed_mps).cwiseMin(settings_.max_speed_mps);
    }
    out.status = PredictionStatus::kFallback;
    out.fallback = true;
    out.control_points.resize(n + 1, 3);
    const Vec3 alpha1 = velocity * settings_.horizon_s;
    for (int i = 0; i <= n; ++i) {
      out.control_points.row(i) = (qp.origin + (static_cast<double>(i) / n) * alpha1).transpose();
    }
    out.t_start = t_n;
    out.duration = settings_.horizon_s;
    out.t_observed = t_n;
    out.residual_m = 0.0;
  } else {
    out.status = PredictionStatus::kUpdated;
    out.fallback = false;
    const Eigen::Matrix<double, Eigen::Dynamic, 3> fit = qp.basis * ctrl - qp.offsets;
    const double weighted = (qp.weights.array() * fit.rowwise().squaredNorm().array()).sum();
    out.residual_m = std::sqrt(weighted / qp.weights.sum());
    out.control_points = ctrl.rowwise() + qp.origin.transpose();
    out.t_start = times[0];
    out.duration = qp.duration;
    out.t_observed = times[n_obs - 1];
    fit_times_ = times;
    fit_positions_ = positions;
  }
  // derivative control points, as Motion computes them: (n / T) diff(c), ((n - 1) / T) diff(d1)
  const double T = out.duration;
  out.deriv1 = (n / T) * (out.control_points.bottomRows(n) - out.control_points.topRows(n));
  out.deriv2 = ((n - 1) / T) * (out.deriv1.bottomRows(n - 1) - out.deriv1.topRows(n - 1));
  motion_ = out;
}

void BezierPredictor::fit_yaw(const Eigen::VectorXd& times, const Eigen::VectorXd& weights, double& yaw_ref,
                              double& yaw_rate) const {
  yaw_ref = kNaN;
  yaw_rate = 0.0;
  std::vector<double> raw, tt, w;
  const Eigen::Index n_obs = times.size();
  for (Eigen::Index j = 0; j < n_obs; ++j) {
    const double y = yaws_[static_cast<std::size_t>(j)];
    if (!std::isfinite(y)) continue;
    raw.push_back(y);
    tt.push_back(times[j] - times[n_obs - 1]);
    w.push_back(weights[j]);
  }
  if (raw.empty()) return;
  const std::vector<double> y = unwrap(raw);
  const double newest = y.back();
  if (settings_.yaw_model == "hold" || y.size() < 3) {
    yaw_ref = newest;
    return;
  }
  // weighted line fit y = a + b * tt (tt <= 0), evaluated at the newest observation time
  double sw = 0.0, st = 0.0, sy = 0.0, stt = 0.0, sty = 0.0;
  for (std::size_t j = 0; j < y.size(); ++j) {
    sw += w[j];
    st += w[j] * tt[j];
    sy += w[j] * y[j];
    stt += w[j] * tt[j] * tt[j];
    sty += w[j] * tt[j] * y[j];
  }
  const double det = sw * stt - st * st;
  if (det <= 1e-12 * std::max(sw * stt, 1e-300)) {
    yaw_ref = newest;
    return;
  }
  const double limit = settings_.max_yaw_rate_radps;
  const double rate = std::min(std::max((sw * sty - st * sy) / det, -limit), limit);
  const double intercept = (sy - rate * st) / sw;
  // keep the reference on the same branch as the newest observation's raw yaw
  yaw_ref = intercept + (raw.back() - newest);
  yaw_rate = rate;
}

Vec3 BezierPredictor::motion_position(double t) const {
  const auto& c = motion_.control_points;
  const int n = static_cast<int>(c.rows()) - 1;
  const double T = motion_.duration, tau = t - motion_.t_start;
  const double s = std::min(std::max(tau / T, 0.0), 1.0);
  Vec3 p = (bernstein_basis(n, Eigen::VectorXd::Constant(1, s)) * c).transpose();
  if (tau < 0.0) p += tau * motion_.deriv1.row(0).transpose();
  if (tau > T) p += (tau - T) * motion_.deriv1.row(n - 1).transpose();
  return p;
}

Vec3 BezierPredictor::motion_velocity(double t) const {
  const int n = static_cast<int>(motion_.control_points.rows()) - 1;
  const double s = std::min(std::max((t - motion_.t_start) / motion_.duration, 0.0), 1.0);
  return (bernstein_basis(n - 1, Eigen::VectorXd::Constant(1, s)) * motion_.deriv1).transpose();
}

std::vector<BezierUpdate> update_all(const std::vector<BezierPredictor*>& predictors, const Eigen::VectorXd& times,
                                     const Eigen::Matrix<double, Eigen::Dynamic, 3>& positions,
                                     const Eigen::VectorXd& yaws, const std::vector<bool>& has_yaw) {
  return update_each(predictors, times, positions, yaws, has_yaw);
}

}  // namespace seqspa
