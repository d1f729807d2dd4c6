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

  py::class_<BezierUpdate>(m, "BezierUpdate", "What one BezierPredictor.update did, and the Motion held after it.")
      .def_property_readonly("status", [](const BezierUpdate& u) { return static_cast<int>(u.status); },
                             "index into PREDICTION_STATUS_ORDER: 0 updated, 1 not ready, 2 fallback, 3-5 rejected")
      .def_readonly("prediction_error_m", &BezierUpdate::prediction_error_m, "m; NaN when none")
      .def_readonly("queue_cleared", &BezierUpdate::queue_cleared)
      .def_readonly("outlier_restart", &BezierUpdate::outlier_restart)
      .def_readonly("qp_iterations", &BezierUpdate::qp_iterations, "active-set changes over the three axes")
      .def_readonly("has_motion", &BezierUpdate::has_motion)
      .def_readonly("fallback", &BezierUpdate::fallback)
      .def_readonly("control_points", &BezierUpdate::control_points, "(n + 1, 3) m")
      .def_readonly("deriv1", &BezierUpdate::deriv1, "(n, 3) velocity control points, m/s")
      .def_readonly("deriv2", &BezierUpdate::deriv2, "(n - 1, 3) acceleration control points, m/s^2")
      .def_readonly("t_start", &BezierUpdate::t_start, "s")
      .def_readonly("duration", &BezierUpdate::duration, "s")
      .def_readonly("t_observed", &BezierUpdate::t_observed, "s")
      .def_readonly("yaw_ref", &BezierUpdate::yaw_ref, "rad; NaN when none")
      .def_readonly("yaw_rate", &BezierUpdate::yaw_rate, "rad/s")
      .def_readonly("residual_m", &BezierUpdate::residual_m, "m")
      .def_readonly("n_observations", &BezierUpdate::n_observations);

  py::class_<BezierPredictor>(m, "BezierPredictor", "The Bezier QP predictor's core for one body (METHOD 6).")
      .def(py::init<const BezierPredictorSettings&, const ObservationGateSettings&>(), py::arg("settings"),
           py::arg("gate"))
      .def(
          "update",
          [](BezierPredictor& p, double t, const RealVector& position, double yaw, bool has_yaw) {
            return p.update(t, to_vec3(position, "position"), yaw, has_yaw);
          },
          py::arg("t"), py::arg("position"), py::arg("yaw"), py::arg("has_yaw"),
          "add (t s, position (3,) m, yaw rad, has_yaw) and refit")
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
        return update_all(predictors, times, positions, yaws, has_yaw);
      },
      py::arg("predictors"), py::arg("times"), py::arg("positions"), py::arg("yaws"), py::arg("has_yaw"),
      "update predictors[k] with observation k (times (k,) s, positions (k, 3) m, yaws (k,) rad); one "
      "BezierUpdate each");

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
