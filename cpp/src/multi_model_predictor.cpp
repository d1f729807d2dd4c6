// The multi-model predictor (issue 19): see multi_model_predictor.hpp.
#include "seqspa/multi_model_predictor.hpp"

#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace seqspa {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kPi = 3.14159265358979323846;
constexpr int kRingCapacity = 64;  // entries kept for scoring (>= score_window_s at 20 Hz plus margin)

double binomial_of(int n, int k) {
  double c = 1.0;
  for (int i = 1; i <= k; ++i) c = c * (n - k + i) / i;
  return std::round(c);
}

/// C(n, k) for n, k <= 9, tabulated once.
struct BinomialTable {
  std::array<std::array<double, 10>, 10> value{};
  BinomialTable() {
    for (int n = 0; n < 10; ++n) {
      for (int k = 0; k <= n; ++k) {
        value[static_cast<std::size_t>(n)][static_cast<std::size_t>(k)] = binomial_of(n, k);
      }
    }
  }
};

double binomial(int n, int k) {
  static const BinomialTable table;
  return table.value[static_cast<std::size_t>(n)][static_cast<std::size_t>(k)];
}

void require_positive(double value, const char* name) {
  if (!(std::isfinite(value) && value > 0.0)) {
    throw Error(std::string("MultiModelPredictorSettings.") + name + " must be a finite number > 0, got " +
                std::to_string(value));
  }
}

}  // namespace

void MultiModelPredictor::Curve::finish() {
  // a_k = C(n, k) / T^k sum_{i <= k} (-1)^(k - i) C(k, i) c_i
  const int n = static_cast<int>(control_points.rows()) - 1;
  double scale = 1.0;
  for (int k = 0; k <= n; ++k) {
    Vec3 a = Vec3::Zero();
    for (int i = 0; i <= k; ++i) {
      a += (((k - i) % 2 == 0) ? 1.0 : -1.0) * binomial(k, i) * control_points.row(i).transpose();
    }
    power[static_cast<std::size_t>(k)] = binomial(n, k) * scale * a;
    scale /= duration;
  }
  end_velocity = (n / duration) * (control_points.row(n) - control_points.row(n - 1)).transpose();
  start_velocity = (n / duration) * (control_points.row(1) - control_points.row(0)).transpose();
}

Vec3 MultiModelPredictor::Curve::position(double t) const {
  const int n = static_cast<int>(control_points.rows()) - 1;
  const double tau = t - t_start;
  if (tau > duration) return control_points.row(n).transpose() + (tau - duration) * end_velocity;
  if (tau < 0.0) return control_points.row(0).transpose() + tau * start_velocity;
  Vec3 p = power[static_cast<std::size_t>(n)];
  for (int k = n - 1; k >= 0; --k) p = p * tau + power[static_cast<std::size_t>(k)];
  return p;
}

template <int N>
void MultiModelPredictor::AxisKalman<N>::filter(double t_new, const Vec3& p, double psd, double noise_var,
                                                const MultiModelPredictorSettings& s) {
  if (count == 0) {
    x.setZero();
    x.row(0) = p.transpose();
    cov.setZero();
    cov(0, 0) = noise_var;
    cov(1, 1) = s.initial_speed_std_mps * s.initial_speed_std_mps;
    if (N == 3) cov(N - 1, N - 1) = s.initial_accel_std_mps2 * s.initial_accel_std_mps2;
  } else {
    const double dt = t_new - t;
    Eigen::Matrix<double, N, N> f = Eigen::Matrix<double, N, N>::Identity(), q;
    f(0, 1) = dt;
    if constexpr (N == 2) {
      q << dt * dt * dt / 3, dt * dt / 2, dt * dt / 2, dt;
    } else {
      f(0, 2) = dt * dt / 2;
      f(1, 2) = dt;
      const double d2 = dt * dt, d3 = d2 * dt, d4 = d3 * dt, d5 = d4 * dt;
      q << d5 / 20, d4 / 8, d3 / 6, d4 / 8, d3 / 3, d2 / 2, d3 / 6, d2 / 2, dt;
    }
    x = f * x;
    cov = f * cov * f.transpose() + psd * q;
    const Eigen::Matrix<double, 1, 3> innovation = p.transpose() - x.row(0);
    const Eigen::Matrix<double, N, 1> gain = cov.col(0) / (cov(0, 0) + noise_var);
    x += gain * innovation;
    const Eigen::Matrix<double, N, N> updated = cov - gain * cov.row(0);
    cov = 0.5 * (updated + updated.transpose());
  }
  t = t_new;
  ++count;
}

MultiModelPredictor::MultiModelPredictor(const MultiModelPredictorSettings& settings,
                                         const BezierPredictorSettings& bezier,
                                         const ObservationGateSettings& gate)
    : settings_(settings), bezier_(bezier, gate), degree_(bezier.degree), horizon_s_(bezier.horizon_s) {
  const MultiModelPredictorSettings& s = settings_;
  require_positive(s.position_noise_m, "position_noise_m");
  require_positive(s.line_window, "line_window");
  require_positive(s.line_min_segment, "line_min_segment");
  require_positive(s.line_break_threshold, "line_break_threshold");
  require_positive(s.turn_jerk_psd, "turn_jerk_psd");
  require_positive(s.agile_jerk_psd, "agile_jerk_psd");
  require_positive(s.initial_speed_std_mps, "initial_speed_std_mps");
  require_positive(s.initial_accel_std_mps2, "initial_accel_std_mps2");
  require_positive(s.max_turn_rate_radps, "max_turn_rate_radps");
  require_positive(s.score_window_s, "score_window_s");
  require_positive(s.warm_observations, "warm_observations");
  if (!(s.score_forgetting >= 0.0 && s.score_forgetting < 1.0)) {
    throw Error("MultiModelPredictorSettings.score_forgetting must be in [0, 1), got " +
                std::to_string(s.score_forgetting));
  }
  if (s.line_window > 64 || s.line_window < 2 * s.line_min_segment) {
    throw Error("MultiModelPredictorSettings.line_window must be in [2 line_min_segment, 64], got " +
                std::to_string(s.line_window));
  }
  if (s.default_model < 0 || s.default_model >= kMotionModels) {
    throw Error("MultiModelPredictorSettings.default_model must be in [0, " + std::to_string(kMotionModels) +
                "), got " + std::to_string(s.default_model));
  }
  if (degree_ > 9) {
    throw Error("MultiModelPredictor: the Bezier degree must be <= 9, got " + std::to_string(degree_));
  }
  // Turn curves: samples at Chebyshev-Lobatto nodes, interpolated by a degree-n Bezier curve.
  const int n = degree_;
  Eigen::MatrixXd basis(n + 1, n + 1);
  for (int j = 0; j <= n; ++j) {
    const double sj = 0.5 * (1.0 - std::cos(kPi * j / n));
    turn_nodes_[static_cast<std::size_t>(j)] = sj;
    for (int i = 0; i <= n; ++i) basis(j, i) = binomial(n, i) * std::pow(sj, i) * std::pow(1.0 - sj, n - i);
  }
  turn_fit_.setZero();
  turn_fit_.topLeftCorner(n + 1, n + 1) = basis.inverse();
  ring_.resize(kRingCapacity);
  for (Entry& e : ring_) {
    for (Curve& c : e.curves) c.control_points.setZero(n + 1, 3);
  }
  motion_curve_.control_points.setZero(n + 1, 3);
  restart();
}

std::array<double, kMotionModels> MultiModelPredictor::scores() const {
  std::array<double, kMotionModels> out = scores_;
  if (!scored_) out.fill(kNaN);
  return out;
}

void MultiModelPredictor::restart() {
  turn_.count = agile_.count = 0;
  line_n_ = count_ = 0;
  head_ = size_ = 0;
  scores_.fill(0.0);
  score_sums_.fill(0.0);
  score_weight_ = 0.0;
  scored_ = false;
  motion_.has_motion = false;
  model_ = settings_.default_model;
}

void MultiModelPredictor::reset() {
  bezier_.reset();
  restart();
}

void MultiModelPredictor::polynomial_curve(const Eigen::Matrix<double, 3, 3>& coefficients, int order,
                                           double t, Curve& out) const {
  // p(tau) = a0 + a1 tau [+ a2 tau^2] on [0, T]: c_i = sum_{k <= i} C(i, k) / C(n, k) a_k T^k
  const int n = degree_;
  const double T = horizon_s_;
  for (int i = 0; i <= n; ++i) {
    Vec3 c = Vec3::Zero();
    double tk = 1.0;
    for (int k = 0; k < order && k <= i; ++k) {
      c += binomial(i, k) / binomial(n, k) * tk * coefficients.row(k).transpose();
      tk *= T;
    }
    out.control_points.row(i) = c.transpose();
  }
  out.t_start = t;
  out.duration = T;
  out.finish();
}

void MultiModelPredictor::turn_curve(const Eigen::Matrix<double, 3, 3>& state, double t, Curve& out) const {
  // Constant speed and turn rate in the horizontal plane (the turn rate from the filter's velocity and
  // acceleration, w = (v x a)_z / |v_xy|^2), constant vertical velocity.
  const double vx = state(1, 0), vy = state(1, 1), speed2 = vx * vx + vy * vy;
  double w = speed2 > 1e-8 ? (vx * state(2, 1) - vy * state(2, 0)) / speed2 : 0.0;
  w = std::min(std::max(w, -settings_.max_turn_rate_radps), settings_.max_turn_rate_radps);
  const int n = degree_;
  Eigen::Matrix<double, Eigen::Dynamic, 3, 0, 10, 3> samples(n + 1, 3);
  for (int j = 0; j <= n; ++j) {
    const double tau = turn_nodes_[static_cast<std::size_t>(j)] * horizon_s_;
    double dx = vx * tau, dy = vy * tau;
    const double wt = w * tau;
    if (std::fabs(wt) > 1e-9) {  // integral of R(w tau) v
      const double s = std::sin(wt), one_c = 1.0 - std::cos(wt);
      dx = (s * vx - one_c * vy) / w;
      dy = (one_c * vx + s * vy) / w;
    }
    samples(j, 0) = state(0, 0) + dx;
    samples(j, 1) = state(0, 1) + dy;
    samples(j, 2) = state(0, 2) + state(1, 2) * tau;
  }
  for (int i = 0; i <= n; ++i) {
    Vec3 c = Vec3::Zero();
    for (int j = 0; j <= n; ++j) c += turn_fit_(i, j) * samples.row(j).transpose();
    out.control_points.row(i) = c.transpose();
  }
  out.t_start = t;
  out.duration = horizon_s_;
  out.finish();
}

void MultiModelPredictor::bezier_curve(const BezierUpdate& u, double, Curve& out) const {
  out.control_points = u.control_points;
  out.t_start = u.t_start;
  out.duration = u.duration;
  out.finish();
}

void MultiModelPredictor::fit_line(double t, const Vec3& p, Curve& out) {
  // Window of the latest observations (those before a detected speed change dropped), least-squares
  // lines by prefix sums in time relative to the newest observation.
  const MultiModelPredictorSettings& s = settings_;
  if (line_n_ == s.line_window) {
    for (int i = 1; i < line_n_; ++i) {
      line_t_[static_cast<std::size_t>(i - 1)] = line_t_[static_cast<std::size_t>(i)];
      line_p_[static_cast<std::size_t>(i - 1)] = line_p_[static_cast<std::size_t>(i)];
    }
    --line_n_;
  }
  line_t_[static_cast<std::size_t>(line_n_)] = t;
  line_p_[static_cast<std::size_t>(line_n_)] = p;
  ++line_n_;
  const int n = line_n_;
  // prefix sums: count, t, t^2, p, t p, |p|^2 over [0, i)
  std::array<double, 65> st{}, stt{}, spp{};
  std::array<Vec3, 65> sp, stp;
  sp[0].setZero();
  stp[0].setZero();
  for (int i = 0; i < n; ++i) {
    const std::size_t k = static_cast<std::size_t>(i);
    const double ti = line_t_[k] - t;
    st[k + 1] = st[k] + ti;
    stt[k + 1] = stt[k] + ti * ti;
    sp[k + 1] = sp[k] + line_p_[k];
    stp[k + 1] = stp[k] + ti * line_p_[k];
    spp[k + 1] = spp[k] + line_p_[k].squaredNorm();
  }
  // rss of the line through [a, b), and its value (at the newest time, tau = 0) and velocity
  auto fit = [&](int a, int b, Vec3* value, Vec3* velocity) {
    const std::size_t i = static_cast<std::size_t>(a), j = static_cast<std::size_t>(b);
    const double m = b - a, mt = (st[j] - st[i]) / m;
    const Vec3 mp = (sp[j] - sp[i]) / m;
    const double vart = (stt[j] - stt[i]) - m * mt * mt;
    const Vec3 cov = (stp[j] - stp[i]) - m * mt * mp;
    const Vec3 v = vart > 1e-12 ? Vec3(cov / vart) : Vec3::Zero();
    if (value != nullptr) *value = mp - mt * v;
    if (velocity != nullptr) *velocity = v;
    return (spp[j] - spp[i]) - m * mp.squaredNorm() - v.dot(cov);
  };
  Vec3 value, velocity;
  const double rss = fit(0, n, &value, &velocity);
  int cut = -1;
  double best = rss;
  for (int c = s.line_min_segment; c <= n - s.line_min_segment; ++c) {
    const double split = fit(0, c, nullptr, nullptr) + fit(c, n, nullptr, nullptr);
    if (split < best) {
      best = split;
      cut = c;
    }
  }
  const double noise = s.position_noise_m * s.position_noise_m;
  if (cut > 0 && rss - best > s.line_break_threshold * noise) {  // a speed change: forget what came before
    fit(cut, n, &value, &velocity);
    for (int i = cut; i < n; ++i) {
      line_t_[static_cast<std::size_t>(i - cut)] = line_t_[static_cast<std::size_t>(i)];
      line_p_[static_cast<std::size_t>(i - cut)] = line_p_[static_cast<std::size_t>(i)];
    }
    line_n_ = n - cut;
  }
  Eigen::Matrix<double, 3, 3> coefficients = Eigen::Matrix<double, 3, 3>::Zero();
  coefficients.row(0) = value.transpose();
  coefficients.row(1) = velocity.transpose();
  polynomial_curve(coefficients, 2, t, out);
}

void MultiModelPredictor::score(double t, const Vec3& p) {
  // Drop entries older than the window; score the rest: the mean distance of their predictions from p.
  while (size_ > 0) {
    const Entry& oldest = ring_[static_cast<std::size_t>((head_ - size_ + kRingCapacity) % kRingCapacity)];
    if (t - oldest.t_made <= settings_.score_window_s + 1e-6) break;
    --size_;
  }
  std::array<double, kMotionModels> sum{};
  double weight = 0.0;
  for (int k = 0; k < size_; ++k) {
    const Entry& e = ring_[static_cast<std::size_t>((head_ - 1 - k + kRingCapacity) % kRingCapacity)];
    for (int m = 0; m < kMotionModels; ++m) {
      sum[static_cast<std::size_t>(m)] += (e.curves[static_cast<std::size_t>(m)].position(t) - p).norm();
    }
    weight += 1.0;
  }
  if (weight <= 0.0) return;
  // exponentially weighted mean, normalised by the weight so far (the first errors do not stand for
  // a long history)
  const double f = settings_.score_forgetting;
  score_weight_ = f * score_weight_ + (1.0 - f);
  for (int m = 0; m < kMotionModels; ++m) {
    const std::size_t i = static_cast<std::size_t>(m);
    score_sums_[i] = f * score_sums_[i] + (1.0 - f) * sum[i] / weight;
    scores_[i] = score_sums_[i] / score_weight_;
  }
  scored_ = true;
}

MultiModelUpdate MultiModelPredictor::update(double t, const Vec3& position, double yaw, bool has_yaw) {
  MultiModelUpdate out;
  const BezierUpdate b = bezier_.update(t, position, yaw, has_yaw);
  const bool accepted = b.status == PredictionStatus::kUpdated || b.status == PredictionStatus::kNotReady ||
                        b.status == PredictionStatus::kFallback;
  if (!accepted) {  // rejected: the held Motion is unchanged
    out.update = motion_;
    out.update.status = b.status;
    out.update.prediction_error_m = kNaN;
    out.update.queue_cleared = out.update.outlier_restart = false;
    out.update.qp_iterations = 0;
    out.model = model_;
    out.scores = scores();
    return out;
  }
  double error = kNaN;
  if (b.queue_cleared) {
    restart();
  } else if (motion_.has_motion) {
    error = (position - motion_curve_.position(t)).norm();
  }
  const double r = settings_.position_noise_m * settings_.position_noise_m;
  turn_.filter(t, position, settings_.turn_jerk_psd, r, settings_);
  agile_.filter(t, position, settings_.agile_jerk_psd, r, settings_);
  ++count_;
  score(t, position);
  Entry& e = ring_[static_cast<std::size_t>(head_)];
  fit_line(t, position, e.curves[1]);
  if (b.status == PredictionStatus::kNotReady) {
    motion_.has_motion = false;
    out.update = b;
    out.model = model_;
    out.scores = scores();
    return out;
  }
  // every model's curve from this observation on, kept to be scored against the next ones
  e.t_made = t;
  bezier_curve(b, t, e.curves[0]);
  turn_curve(turn_.x, t, e.curves[2]);
  turn_curve(agile_.x, t, e.curves[3]);
  if (count_ >= settings_.warm_observations) {  // earlier predictions are not scored
    head_ = (head_ + 1) % kRingCapacity;
    size_ = std::min(size_ + 1, kRingCapacity);
  }
  int best = settings_.default_model;
  if (scored_) {
    best = 0;
    for (int m = 1; m < kMotionModels; ++m) {
      if (scores_[static_cast<std::size_t>(m)] < scores_[static_cast<std::size_t>(best)]) best = m;
    }
  }
  model_ = best;
  motion_curve_ = e.curves[static_cast<std::size_t>(best)];
  out.update = b;  // status, yaw, residual and counts from the Bezier model
  BezierUpdate& u = out.update;
  const int n = degree_;
  u.control_points = motion_curve_.control_points;
  u.t_start = motion_curve_.t_start;
  u.duration = motion_curve_.duration;
  u.t_observed = t;
  const double T = u.duration;
  u.deriv1 = (n / T) * (u.control_points.bottomRows(n) - u.control_points.topRows(n));
  u.deriv2 = ((n - 1) / T) * (u.deriv1.bottomRows(n - 1) - u.deriv1.topRows(n - 1));
  u.prediction_error_m = error;
  u.fallback = b.fallback && best == 0;
  motion_ = u;
  out.model = best;
  out.scores = scores();
  return out;
}

std::vector<MultiModelUpdate> update_all(const std::vector<MultiModelPredictor*>& predictors,
                                         const Eigen::VectorXd& times,
                                         const Eigen::Matrix<double, Eigen::Dynamic, 3>& positions,
                                         const Eigen::VectorXd& yaws, const std::vector<bool>& has_yaw) {
  return update_each(predictors, times, positions, yaws, has_yaw);
}

}  // namespace seqspa
