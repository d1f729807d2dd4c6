// Bindings of the Bezier predictor's core and its QP solver. Conversion and input checks only.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <string>
#include <vector>

#include "bind_common.hpp"
#include "seqspa/bezier_predictor.hpp"
#include "seqspa/dense_qp.hpp"
#include "seqspa/multi_model_predictor.hpp"

namespace py = pybind11;
using namespace seqspa;

namespace {

using Points = Eigen::Matrix<double, Eigen::Dynamic, 3>;

Vec3 to_vec3(const RealVector& v, const char* what) {
  if (v.value.size() != 3) {
    throw Error(std::string(what) + " must have shape (3,), got " + std::to_string(v.value.size()) + " values");
  }
  return v.value;
}

// One update as a plain tuple (attribute access on a bound struct costs more than the fit's Python
// side): (status, prediction_error_m, queue_cleared, outlier_restart, qp_iterations, fallback,
// t_start, duration, t_observed, yaw_ref, yaw_rate, residual_m, n_observations, points), points the
// (3n, 3) rows [control points; velocity; acceleration control points], or None with no new Motion.
py::tuple to_tuple(const BezierUpdate& u) {
  py::object points = py::none();
  if (u.status == PredictionStatus::kUpdated || u.status == PredictionStatus::kFallback) {
    const Eigen::Index n1 = u.control_points.rows(), n2 = u.deriv1.rows(), n3 = u.deriv2.rows();
    py::array_t<double> array({static_cast<py::ssize_t>(n1 + n2 + n3), static_cast<py::ssize_t>(3)});
    auto view = array.mutable_unchecked<2>();
    for (int c = 0; c < 3; ++c) {
      for (Eigen::Index r = 0; r < n1; ++r) view(r, c) = u.control_points(r, c);
      for (Eigen::Index r = 0; r < n2; ++r) view(n1 + r, c) = u.deriv1(r, c);
      for (Eigen::Index r = 0; r < n3; ++r) view(n1 + n2 + r, c) = u.deriv2(r, c);
    }
    points = std::move(array);
  }
  return py::make_tuple(static_cast<int>(u.status), u.prediction_error_m, u.queue_cleared, u.outlier_restart,
                        u.qp_iterations, u.fallback, u.t_start, u.duration, u.t_observed, u.yaw_ref, u.yaw_rate,
                        u.residual_m, u.n_observations, points);
}

}  // namespace

void bind_prediction(py::module_& m) {
  py::class_<ObservationGateSettings>(m, "ObservationGateSettings",
                                      "Mirror of seqspa.prediction.ObservationGateSettings.")
      .def(py::init<>())
      .def_readwrite("max_gap_s", &ObservationGateSettings::max_gap_s, "a larger time gap restarts, s")
      .def_readwrite("min_time_step_s", &ObservationGateSettings::min_time_step_s, "closer stamps repeat, s")
      .def_readwrite("outlier_speed_mps", &ObservationGateSettings::outlier_speed_mps, "outlier speed, m/s")
      .def_readwrite("outlier_margin_m", &ObservationGateSettings::outlier_margin_m, "noise margin, m")
      .def_readwrite("outlier_reset_count", &ObservationGateSettings::outlier_reset_count,
                     "outliers in a row that restart");

  using S = BezierPredictorSettings;
  py::class_<S>(m, "BezierPredictorSettings", "Mirror of seqspa.prediction.BezierPredictorSettings (no gate).")
      .def(py::init<>())
      .def_readwrite("queue_size", &S::queue_size, "observations kept, N")
      .def_readwrite("min_observations", &S::min_observations, "observations before predicting")
      .def_readwrite("degree", &S::degree, "Bezier degree n")
      .def_readwrite("horizon_s", &S::horizon_s, "prediction horizon, s")
      .def_readwrite("smoothness_weight", &S::smoothness_weight, "lambda, dimensionless")
      .def_readwrite("confidence_kappa_s", &S::confidence_kappa_s, "kappa, s")
      .def_readwrite("max_speed_mps", &S::max_speed_mps, "velocity control point bound, m/s")
      .def_readwrite("max_accel_mps2", &S::max_accel_mps2, "acceleration control point bound, m/s^2")
      .def_readwrite("pass_through_newest", &S::pass_through_newest, "equality B(tau_N) = p_N")
      .def_readwrite("yaw_model", &S::yaw_model, "'rate' or 'hold'")
      .def_readwrite("max_yaw_rate_radps", &S::max_yaw_rate_radps, "yaw rate bound, rad/s")
      .def_readwrite("qp_eps_abs", &S::qp_eps_abs, "active-set tolerance")
      .def_readwrite("qp_max_iter", &S::qp_max_iter, "active-set working-set changes per axis");

  py::class_<BezierPredictor>(m, "BezierPredictor", "The Bezier QP predictor's core for one body (METHOD 6).")
      .def(py::init<const BezierPredictorSettings&, const ObservationGateSettings&>(), py::arg("settings"),
           py::arg("gate"))
      .def(
          "update",
          [](BezierPredictor& p, double t, const RealVector& position, double yaw, bool has_yaw) {
            return to_tuple(p.update(t, to_vec3(position, "position"), yaw, has_yaw));
          },
          py::arg("t"), py::arg("position"), py::arg("yaw"), py::arg("has_yaw"),
          "add (t s, position (3,) m, yaw rad, has_yaw) and refit: (status, prediction_error_m, queue_cleared, "
          "outlier_restart, qp_iterations, fallback, t_start, duration, t_observed, yaw_ref, yaw_rate, "
          "residual_m, n_observations, points (3n, 3) [control points; velocity; acceleration] or None)")
      .def("reset", &BezierPredictor::reset, "forget the observations, the Motion and the gate's state")
      .def_property_readonly("ready", &BezierPredictor::ready)
      .def_property_readonly("n_observations", &BezierPredictor::n_observations)
      .def("static_yaw", &BezierPredictor::static_yaw, "yaw of the not-ready static Motion, rad (NaN if none)")
      .def_property_readonly("fit_times", &BezierPredictor::fit_times, "(N,) s, queue of the latest fit")
      .def_property_readonly("fit_positions", &BezierPredictor::fit_positions, "(N, 3) m, queue of the latest fit");

  m.def(
      "update_bezier_predictors",
      [](const std::vector<BezierPredictor*>& predictors, const Eigen::VectorXd& times, const Points& positions,
         const Eigen::VectorXd& yaws, const std::vector<bool>& has_yaw) {
        py::list out;
        for (const BezierUpdate& u : update_all(predictors, times, positions, yaws, has_yaw)) out.append(to_tuple(u));
        return out;
      },
      py::arg("predictors"), py::arg("times"), py::arg("positions"), py::arg("yaws"), py::arg("has_yaw"),
      "update predictors[k] with observation k (times (k,) s, positions (k, 3) m, yaws (k,) rad); one "
      "BezierPredictor.update tuple each");

  using MS = MultiModelPredictorSettings;
  py::class_<MS>(m, "MultiModelPredictorSettings", "Mirror of seqspa.prediction.MultiModelPredictorSettings.")
      .def(py::init<>())
      .def_readwrite("position_noise_m", &MS::position_noise_m, "Kalman measurement noise std, m")
      .def_readwrite("line_window", &MS::line_window, "line: observations fitted at most")
      .def_readwrite("line_min_segment", &MS::line_min_segment, "line: observations each side of a change")
      .def_readwrite("line_break_threshold", &MS::line_break_threshold, "line: residual drop / noise variance")
      .def_readwrite("turn_jerk_psd", &MS::turn_jerk_psd, "turn: white jerk, m^2/s^5")
      .def_readwrite("agile_jerk_psd", &MS::agile_jerk_psd, "agile turn: white jerk, m^2/s^5")
      .def_readwrite("initial_speed_std_mps", &MS::initial_speed_std_mps, "prior velocity std, m/s")
      .def_readwrite("initial_accel_std_mps2", &MS::initial_accel_std_mps2, "prior acceleration std, m/s^2")
      .def_readwrite("max_turn_rate_radps", &MS::max_turn_rate_radps, "turn rate bound, rad/s")
      .def_readwrite("score_forgetting", &MS::score_forgetting, "score forgetting factor in [0, 1)")
      .def_readwrite("score_window_s", &MS::score_window_s, "oldest prediction scored, s")
      .def_readwrite("warm_observations", &MS::warm_observations, "observations before a prediction is scored")
      .def_readwrite("default_model", &MS::default_model, "model used before any score");

  py::class_<MultiModelPredictor>(m, "MultiModelPredictor",
                                  "The multi-model predictor's core for one body (issue 19).")
      .def(py::init<const MultiModelPredictorSettings&, const BezierPredictorSettings&,
                    const ObservationGateSettings&>(),
           py::arg("settings"), py::arg("bezier"), py::arg("gate"))
      .def(
          "update",
          [](MultiModelPredictor& p, double t, const RealVector& position, double yaw, bool has_yaw) {
            const MultiModelUpdate u = p.update(t, to_vec3(position, "position"), yaw, has_yaw);
            return py::make_tuple(to_tuple(u.update), u.model);
          },
          py::arg("t"), py::arg("position"), py::arg("yaw"), py::arg("has_yaw"),
          "add (t s, position (3,) m, yaw rad, has_yaw), rescore and refit: (BezierPredictor.update's tuple "
          "for the selected model's Motion, selected model index)")
      .def("reset", &MultiModelPredictor::reset, "forget the observations, the scores and the Motion")
      .def_property_readonly("ready", &MultiModelPredictor::ready)
      .def_property_readonly("n_observations", &MultiModelPredictor::n_observations)
      .def_property_readonly("model", &MultiModelPredictor::model, "the selected model's index")
      .def_property_readonly("scores", &MultiModelPredictor::scores, "each model's score, m (NaN: none yet)")
      .def("static_yaw", &MultiModelPredictor::static_yaw, "yaw of the not-ready static Motion, rad (NaN if none)");

  m.def(
      "update_multi_model_predictors",
      [](const std::vector<MultiModelPredictor*>& predictors, const Eigen::VectorXd& times, const Points& positions,
         const Eigen::VectorXd& yaws, const std::vector<bool>& has_yaw) {
        py::list out;
        for (const MultiModelUpdate& u : update_all(predictors, times, positions, yaws, has_yaw)) {
          out.append(py::make_tuple(to_tuple(u.update), u.model));
        }
        return out;
      },
      py::arg("predictors"), py::arg("times"), py::arg("positions"), py::arg("yaws"), py::arg("has_yaw"),
      "update predictors[k] with observation k (times (k,) s, positions (k, 3) m, yaws (k,) rad); one "
      "MultiModelPredictor.update tuple each");

  m.def(
      "solve_dense_qp",
      [](const Eigen::MatrixXd& H, const Eigen::VectorXd& g, const Eigen::MatrixXd& A, const Eigen::VectorXd& b,
         const Eigen::MatrixXd& C, const Eigen::VectorXd& l, const Eigen::VectorXd& u, const Eigen::VectorXd& x0,
         double tolerance, int max_iterations) {
        DenseQpSettings settings;
        settings.tolerance = tolerance;
        settings.max_iterations = max_iterations;
        const DenseQpResult r = DenseQp(H, A, C, l, u).solve(g, b, x0, settings);
        return py::make_tuple(r.status == DenseQpStatus::kSolved, r.x, r.y, r.z, r.iterations);
      },
      py::arg("H"), py::arg("g"), py::arg("A"), py::arg("b"), py::arg("C"), py::arg("l"), py::arg("u"),
      py::arg("x0"), py::arg("tolerance") = 1e-9, py::arg("max_iterations") = 200,
      "min 1/2 x'Hx + g'x s.t. Ax = b, l <= Cx <= u from a feasible x0 (active set): (solved, x, y, z, "
      "iterations), H x + g + A'y + C'z = 0");
}
