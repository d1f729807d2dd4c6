// Bindings of the motion generator: settings, body motions, obstacles, the planner and, for tests,
// the cost function and the intersection search. Conversion and input checks only.
#include <cmath>
#include <memory>
#include <optional>

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "bind_common.hpp"
#include "seqspa/planner.hpp"

namespace py = pybind11;
using namespace seqspa;

namespace {

using RowPoints = Eigen::Matrix<double, Eigen::Dynamic, kArmDof, Eigen::RowMajor>;

JointState to_state(const RealVector& q, const RealVector& qd, const RealVector& qdd) {
  JointState s;
  s.q = to_vec6(q, "start q");
  s.qd = to_vec6(qd, "start qd");
  s.qdd = to_vec6(qdd, "start qdd");
  return s;
}

Mat3 to_rotation(const Eigen::Matrix3d& R, const char* what) {
  require_finite(R, what);
  if ((R.transpose() * R - Mat3::Identity()).cwiseAbs().maxCoeff() > 1e-6 || R.determinant() < 0.0) {
    throw Error(std::string(what) + " must be a rotation matrix");
  }
  return R;
}

using PoseArray = py::array_t<double, py::array::c_style | py::array::forcecast>;

std::vector<Pose> to_poses(const Real<PoseArray>& array, const std::string& name = "pregrasps") {
  const PoseArray& poses = array.value;
  if (poses.ndim() != 3 || poses.shape(1) != 4 || poses.shape(2) != 4) {
    throw Error(name + " must have shape (k, 4, 4)");
  }
  std::vector<Pose> out;
  auto view = poses.unchecked<3>();
  for (py::ssize_t k = 0; k < poses.shape(0); ++k) {
    Eigen::Matrix4d T;
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) T(r, c) = view(k, r, c);
    out.push_back(pose_from_matrix(T, name + "[" + std::to_string(k) + "]"));
  }
  return out;
}

// Joint values more than a turn outside the range are a units mistake, not a cost: the joint-limit
// term of 1e300 rad overflows to inf.
void near_joint_range(const Vec6& q, const JointLimits& lim, const char* what) {
  constexpr double kTurn = 2.0 * M_PI;
  for (int j = 0; j < kArmDof; ++j) {
    if (q[j] < lim.lower[j] - kTurn || q[j] > lim.upper[j] + kTurn) {
      throw Error(std::string(what) + "[" + std::to_string(j) + "] = " + std::to_string(q[j]) +
                  " rad is more than a turn outside the joint range");
    }
  }
}

double finite_time(double t, const char* what = "t") {
  if (!std::isfinite(t)) throw Error(std::string(what) + " must be finite");
  return t;
}

double inflation(double inflation_m) {
  if (!std::isfinite(inflation_m) || inflation_m < 0.0) throw Error("inflation_m must be finite and >= 0");
  return inflation_m;
}

// The trajectory cost with its own copies of the settings and obstacles (it keeps references).
struct CostFunction {
  CostFunction(const RobotModel& robot, const PlannerSettings& s, std::vector<Obstacle> o)
      : settings(s), obstacles(std::move(o)), cost(robot, settings) {}
  PlannerSettings settings;
  std::vector<Obstacle> obstacles;
  TrajectoryCost cost;
};

py::dict breakdown_dict(const CostBreakdown& b) {
  return py::dict(py::arg("smoothness") = b.smoothness, py::arg("collision") = b.collision,
                  py::arg("feasibility") = b.feasibility, py::arg("terminal") = b.terminal,
                  py::arg("joint_limits") = b.joint_limits, py::arg("total") = b.total);
}

// Every candidate's fields as arrays (one row per candidate): a crossing per result, not per field.
py::tuple plan_result_arrays(const PlanResult& r) {
  const auto n = static_cast<py::ssize_t>(r.candidates.size());
  py::list statuses, points;
  py::array_t<long> index(n), counts({n, py::ssize_t{2}});
  py::array_t<double> arrival(n), q_goal({n, py::ssize_t{kArmDof}}), qd_goal({n, py::ssize_t{kArmDof}});
  py::array_t<double> poses({n, py::ssize_t{4}, py::ssize_t{4}}), velocity({n, py::ssize_t{3}});
  py::array_t<double> cost({n, py::ssize_t{6}}), times({n, py::ssize_t{5}}), dt(n);
  auto I = index.mutable_unchecked<1>();
  auto C = counts.mutable_unchecked<2>();
  auto A = arrival.mutable_unchecked<1>();
  auto Q = q_goal.mutable_unchecked<2>();
  auto V = qd_goal.mutable_unchecked<2>();
  auto P = poses.mutable_unchecked<3>();
  auto W = velocity.mutable_unchecked<2>();
  auto J = cost.mutable_unchecked<2>();
  auto T = times.mutable_unchecked<2>();
  auto D = dt.mutable_unchecked<1>();
  for (py::ssize_t k = 0; k < n; ++k) {
    const Candidate& c = r.candidates[static_cast<std::size_t>(k)];
    const Intersection& hit = c.intersection;
    statuses.append(to_string(c.status));
    I(k) = static_cast<long>(c.pregrasp_index);
    C(k, 0) = c.iterations;
    C(k, 1) = c.evaluations;
    A(k) = c.arrival_time;
    for (int j = 0; j < kArmDof; ++j) Q(k, j) = hit.q_goal[j], V(k, j) = hit.qd_goal[j];
    const Eigen::Matrix4d pose = hit.pregrasp.matrix();
    for (int a = 0; a < 4; ++a)
      for (int b = 0; b < 4; ++b) P(k, a, b) = pose(a, b);
    for (int j = 0; j < 3; ++j) W(k, j) = hit.pregrasp_velocity[j];
    const double terms[6] = {c.cost.smoothness, c.cost.collision, c.cost.feasibility,
                             c.cost.terminal, c.cost.joint_limits, c.cost.total};
    for (int j = 0; j < 6; ++j) J(k, j) = terms[j];
    const double spent[5] = {c.solve_time_s, c.intersection_time_s, c.optimization_time_s,
                             c.validation_time_s, c.stage_check_time_s};
    for (int j = 0; j < 5; ++j) T(k, j) = spent[j];
    D(k) = c.trajectory.dt();
    if (c.trajectory.points().cols() == 0) {
      points.append(py::none());
    } else {
      points.append(py::cast(RowPoints(c.trajectory.points().transpose())));
    }
  }
  return py::make_tuple(statuses, index, arrival, q_goal, qd_goal, poses, velocity, cost, counts, times, points, dt);
}

// A Planner with the robot model it refers to kept alive by pybind11 (keep_alive).
struct PyPlanner {
  PyPlanner(const PyRobotModel& robot, const PlannerSettings& settings) : planner(robot.model(), settings) {}
  Planner planner;
};

}  // namespace

void bind_planning(py::module_& m) {
  py::class_<PlannerSettings>(m, "PlannerSettings", "Every setting of the motion generator (METHOD 7-9).")
      .def(py::init<>())
      .def_readwrite("intersection_t_min_s", &PlannerSettings::intersection_t_min_s, "earliest meeting time tried, s")
      .def_readwrite("intersection_t_max_s", &PlannerSettings::intersection_t_max_s, "latest meeting time tried, s")
      .def_readwrite("intersection_step_s", &PlannerSettings::intersection_step_s, "step between tried meeting times, s")
      .def_readwrite("intersection_coarse_steps", &PlannerSettings::intersection_coarse_steps,
                     "the coarse pass tries every this many steps, the fine pass coarse_steps - 1 on each side")
      .def_readwrite("intersection_time_weight", &PlannerSettings::intersection_time_weight, "rho in J(T) + rho T, (rad/s^3)^2 per s")
      .def_readwrite("intersection_feasibility", &PlannerSettings::intersection_feasibility, "primitives must stay within this fraction of the limits")
      .def_readwrite("min_abs_sin_wrist", &PlannerSettings::min_abs_sin_wrist, "|sin q5| below this is too near the wrist singularity")
      .def_readwrite("min_abs_sin_elbow", &PlannerSettings::min_abs_sin_elbow,
                     "|sin q3| below this along APPROACH, CLOSE and LIFT blocks the stages: the elbow too near straight")
      .def_readwrite("intersection_ik_failures_to_stop", &PlannerSettings::intersection_ik_failures_to_stop, "consecutive IK failures (after a success) end the search")
      .def_readwrite("intersection_earliest", &PlannerSettings::intersection_earliest, "take the earliest feasible time instead of the best score")
      .def_readwrite("intersection_patience_s", &PlannerSettings::intersection_patience_s, "the coarse pass stops this long after the best time while the score rises, s")
      .def_readwrite("dls_damping", &PlannerSettings::dls_damping, "mu of the damped least squares end velocity")
      .def_readwrite("segment_duration_s", &PlannerSettings::segment_duration_s, "target knot span, s")
      .def_readwrite("min_segments", &PlannerSettings::min_segments, "at least this many segments")
      .def_readwrite("smoothness_weight", &PlannerSettings::smoothness_weight, "smoothness weight")
      .def_readwrite("collision_weight", &PlannerSettings::collision_weight, "collision weight")
      .def_readwrite("feasibility_weight", &PlannerSettings::feasibility_weight, "feasibility weight")
      .def_readwrite("terminal_weight", &PlannerSettings::terminal_weight, "terminal weight")
      .def_readwrite("joint_limit_weight", &PlannerSettings::joint_limit_weight, "joint limit weight")
      .def_readwrite("jerk_reference", &PlannerSettings::jerk_reference, "j_ref of the smoothness term, rad/s^3")
      .def_readwrite("max_velocity", &PlannerSettings::max_velocity, "planning velocity limit per joint, rad/s")
      .def_readwrite("max_acceleration", &PlannerSettings::max_acceleration, "planning acceleration limit per joint, rad/s^2")
      .def_readwrite("exact_terminal", &PlannerSettings::exact_terminal, "end state met exactly (else the penalty below)")
      .def_readwrite("terminal_position_sigma", &PlannerSettings::terminal_position_sigma, "rad (penalty terminal only)")
      .def_readwrite("terminal_velocity_sigma", &PlannerSettings::terminal_velocity_sigma, "rad/s (penalty terminal only)")
      .def_readwrite("lbfgs_memory", &PlannerSettings::lbfgs_memory, "lbfgs memory")
      .def_readwrite("max_iterations", &PlannerSettings::max_iterations, "max iterations")
      .def_readwrite("gradient_tolerance", &PlannerSettings::gradient_tolerance, "stop when |grad|_inf falls below this")
      .def_readwrite("relative_decrease_tolerance", &PlannerSettings::relative_decrease_tolerance, "stop when an iteration lowers the cost less than this")
      .def_readwrite("time_budget_s", &PlannerSettings::time_budget_s, "wall-clock cap per trajectory; the best iterate is kept")
      .def_readwrite("collision_restart", &PlannerSettings::collision_restart, "if the result collides, double collision_weight once")
      .def_readwrite("feasibility_restart_factor", &PlannerSettings::feasibility_restart_factor, "if the result breaks the limits, rerun once with feasibility_weight times this (1 = no restart)")
      .def_readwrite("lifted_guess", &PlannerSettings::lifted_guess, "when the first guess fails, optimize once more from a guess through a raised arm at mid-time")
      .def_readwrite("lifted_elbow_rad", &PlannerSettings::lifted_elbow_rad, "elbow |q3| of the raised arm of the lifted guess, rad")
      .def_readwrite("approach_guess", &PlannerSettings::approach_guess, "a guess that holds the tool back along its approach axis before the end")
      .def_readwrite("approach_guess_first", &PlannerSettings::approach_guess_first, "the approach-held guess is the first (else the last, after the lifted one)")
      .def_readwrite("approach_guess_backoff_m", &PlannerSettings::approach_guess_backoff_m, "how far back along the approach axis, m")
      .def_readwrite("approach_guess_lead_s", &PlannerSettings::approach_guess_lead_s, "that far ahead of the end (at most mid-time), s")
      .def_readwrite("sampled_guess", &PlannerSettings::sampled_guess, "the rescue of a collision first descends from a guess along an RRT-Connect path around the obstacles")
      .def_readwrite("sampled_guess_inflation_m", &PlannerSettings::sampled_guess_inflation_m, "its configurations keep the link OBBs this far from obstacles, m")
      .def_readwrite("sampled_guess_spread_rad", &PlannerSettings::sampled_guess_spread_rad, "it samples each joint this far beyond the start and goal, rad")
      .def_readwrite("sampled_guess_samples", &PlannerSettings::sampled_guess_samples, "random samples of one search")
      .def_readwrite("sampled_guess_time_budget_s", &PlannerSettings::sampled_guess_time_budget_s, "wall-clock cap of one search, s")
      .def_readwrite("sampled_guess_seed", &PlannerSettings::sampled_guess_seed, "of the samples (each search starts from it)")
      .def_readwrite("accept_valid_initial", &PlannerSettings::accept_valid_initial, "keep the initial spline when it has no collision, feasibility or joint-limit cost and validates")
      .def_readwrite("validation_margin_m", &PlannerSettings::validation_margin_m, "link OBBs grown by this much, m")
      .def_readwrite("validation_min_gap_m", &PlannerSettings::validation_min_gap_m, "least certified gap beyond the margin (closer: a collision), m")
      .def_readwrite("validation_max_step_s", &PlannerSettings::validation_max_step_s, "longest time between two check samples, s")
      .def_readwrite("self_collision_margin_m", &PlannerSettings::self_collision_margin_m, "least distance between two checked links (hulls or meshes), m")
      .def_readwrite("self_collision_clearance_m", &PlannerSettings::self_collision_clearance_m, "the self-collision field acts on link pairs nearer than this, m")
      .def_readwrite("limit_tolerance", &PlannerSettings::limit_tolerance, "velocity / acceleration may exceed the planning limit this much")
      .def_readwrite("terminal_position_tolerance_m", &PlannerSettings::terminal_position_tolerance_m, "terminal position tolerance m")
      .def_readwrite("terminal_angle_tolerance_rad", &PlannerSettings::terminal_angle_tolerance_rad, "2 degrees")
      .def_readwrite("terminal_velocity_tolerance_mps", &PlannerSettings::terminal_velocity_tolerance_mps, "terminal velocity tolerance mps")
      .def_readwrite("threads", &PlannerSettings::threads, "worker threads for several pregrasps (1 = the calling thread only)")
      .def_readwrite("plan_all", &PlannerSettings::plan_all, "optimize every pregrasp (else skip those that cannot beat a valid one)")
      .def_readwrite("stage_retries", &PlannerSettings::stage_retries, "searches again after a meeting whose grasp stages are blocked")
      .def_readwrite("stage_retry_step_s", &PlannerSettings::stage_retry_step_s, "each from this long after the blocked meeting, s")
      .def_readwrite("rescue_max_iterations", &PlannerSettings::rescue_max_iterations, "L-BFGS iterations of the rescue of a request with no valid candidate (0: none)")
      .def_readwrite("rescue_feasibility_restart_factor", &PlannerSettings::rescue_feasibility_restart_factor, "the rescue's feasibility restart factor")
      .def_readwrite("rescue_candidates", &PlannerSettings::rescue_candidates, "at most this many failed candidates rescued, the earliest arrivals");

  py::class_<BodyMotion>(m, "BodyMotion", "A Bezier motion with linear head and tail (seqspa Motion).")
      .def(py::init([](const Real<Eigen::Matrix<double, Eigen::Dynamic, 3>>& points, double t_start,
                       double duration, std::optional<double> yaw_ref, double yaw_rate, double t_observed) {
             BodyMotion motion(points.value, t_start, duration);
             if (yaw_ref) motion.set_yaw(*yaw_ref, yaw_rate, t_observed);
             return motion;
           }),
           py::arg("control_points"), py::arg("t_start"), py::arg("duration"), py::arg("yaw_ref") = py::none(),
           py::arg("yaw_rate") = 0.0, py::arg("t_observed") = 0.0,
           "Bezier control points (n+1, 3) m, start time s, duration s; with yaw_ref (rad), the yaw "
           "yaw_ref + yaw_rate (t - t_observed) (rad/s, s)")
      .def_static(
          "fixed", [](const Real<Eigen::Vector3d>& position) { return BodyMotion::fixed(position.value); },
          py::arg("position"), "a body at rest at position (3,), m")
      .def(
          "position", [](const BodyMotion& b, double t) { return b.position(finite_time(t)); }, py::arg("t"),
          "position (3,) m at time t, s")
      .def(
          "velocity", [](const BodyMotion& b, double t) { return b.velocity(finite_time(t)); }, py::arg("t"),
          "velocity (3,) m/s at time t, s")
      .def(
          "yaw", [](const BodyMotion& b, double t) { return b.yaw(finite_time(t)); }, py::arg("t"),
          "yaw about world z at time t (s), rad (0 without yaw)")
      .def_property_readonly("has_yaw", &BodyMotion::has_yaw, "whether the yaw is predicted")
      .def_property_readonly("yaw_rate", &BodyMotion::yaw_rate, "yaw rate, rad/s (0 without yaw)")
      .def_property_readonly("max_speed", &BodyMotion::max_speed, "largest speed bound, m/s");

  py::class_<Obstacle>(m, "Obstacle", "An oriented box moving along a BodyMotion.")
      .def(py::init([](const Real<Eigen::Vector3d>& half_extents, const RealMatrix3& rotation,
                       const BodyMotion& motion, double clearance_m, double gripper_clearance_m,
                       bool ignore_gripper) {
             Obstacle o;
             o.half_extents = half_extents.value;
             o.rotation = rotation.value;
             o.motion = motion;
             o.clearance_m = clearance_m;
             o.gripper_clearance_m = gripper_clearance_m;
             o.ignore_gripper = ignore_gripper;
             validate_obstacle(o, 0);
             return o;
           }),
           py::arg("half_extents"), py::arg("rotation"), py::arg("motion"), py::arg("clearance_m") = 0.05,
           py::arg("gripper_clearance_m") = 0.01, py::arg("ignore_gripper") = false)
      .def_readonly("half_extents", &Obstacle::half_extents)
      .def_readonly("rotation", &Obstacle::rotation)
      .def_readonly("motion", &Obstacle::motion)
      .def_readonly("clearance_m", &Obstacle::clearance_m)
      .def_readonly("gripper_clearance_m", &Obstacle::gripper_clearance_m)
      .def_readonly("ignore_gripper", &Obstacle::ignore_gripper);

  py::class_<GraspStages>(m, "GraspStages",
                          "APPROACH, CLOSE and LIFT after each candidate's meeting, checked before it is optimized.")
      .def(py::init([](const Real<PoseArray>& grasps, const std::vector<double>& backoff_m,
                       const std::vector<Obstacle>& boxes, double margin_m, double approach_time_s,
                       double close_time_s, double lift_time_s, double lift_height_m, double step_s,
                       double yaw_rate) {
             GraspStages stages;
             stages.grasps = to_poses(grasps, "grasps");
             stages.backoff_m = backoff_m;
             stages.boxes = boxes;
             stages.margin_m = margin_m;
             stages.approach_time_s = approach_time_s;
             stages.close_time_s = close_time_s;
             stages.lift_time_s = lift_time_s;
             stages.lift_height_m = lift_height_m;
             stages.step_s = step_s;
             stages.yaw_rate = yaw_rate;
             validate_grasp_stages(stages, stages.grasps.size());
             return stages;
           }),
           py::arg("grasps"), py::arg("backoff_m"), py::arg("boxes"), py::arg("margin_m"),
           py::arg("approach_time_s"), py::arg("close_time_s"), py::arg("lift_time_s"), py::arg("lift_height_m"),
           py::arg("step_s"), py::arg("yaw_rate"),
           "object_T_grasp (k,4,4) and backoff_m (k,) m per pregrasp; the boxes the stages must not touch "
           "(link OBBs grown by margin_m, m); the stages' durations (s), lift height (m) and check step (s); "
           "the target's yaw rate about world z, rad/s");

  py::class_<Candidate>(m, "Candidate", "The planner's outcome for one pregrasp.")
      .def_property_readonly("status", [](const Candidate& c) { return to_string(c.status); })
      .def_readonly("pregrasp_index", &Candidate::pregrasp_index)
      .def_property_readonly("found_intersection", [](const Candidate& c) { return c.intersection.found; })
      .def_property_readonly("duration", [](const Candidate& c) { return c.intersection.duration; })
      .def_property_readonly("q_goal", [](const Candidate& c) { return c.intersection.q_goal; })
      .def_property_readonly("qd_goal", [](const Candidate& c) { return c.intersection.qd_goal; })
      .def_property_readonly("pregrasp_pose",
                             [](const Candidate& c) { return Eigen::Matrix4d(c.intersection.pregrasp.matrix()); })
      .def_property_readonly("pregrasp_velocity", [](const Candidate& c) { return c.intersection.pregrasp_velocity; })
      .def_property_readonly("intersection_samples", [](const Candidate& c) { return c.intersection.samples; })
      .def_property_readonly("control_points",
                             [](const Candidate& c) {
                               return c.trajectory.points().cols() == 0 ? RowPoints(0, kArmDof)
                                                                        : RowPoints(c.trajectory.points().transpose());
                             })
      .def_property_readonly("dt", [](const Candidate& c) { return c.trajectory.dt(); })
      .def_property_readonly("cost", [](const Candidate& c) { return breakdown_dict(c.cost); })
      .def_property_readonly("stop", [](const Candidate& c) { return static_cast<int>(c.stop); })
      .def_readonly("iterations", &Candidate::iterations)
      .def_readonly("evaluations", &Candidate::evaluations)
      .def_readonly("solve_time_s", &Candidate::solve_time_s)
      .def_readonly("intersection_time_s", &Candidate::intersection_time_s)
      .def_readonly("optimization_time_s", &Candidate::optimization_time_s)
      .def_readonly("validation_time_s", &Candidate::validation_time_s)
      .def_readonly("stage_check_time_s", &Candidate::stage_check_time_s)
      .def_readonly("arrival_time", &Candidate::arrival_time);

  py::class_<PlanResult>(m, "PlanResult")
      .def_readonly("candidates", &PlanResult::candidates)
      .def_readonly("best", &PlanResult::best)
      .def_readonly("wall_time_s", &PlanResult::wall_time_s)
      .def("arrays", &plan_result_arrays,
           "Every candidate's fields as arrays, one row each, in one call: (statuses, pregrasp_index (n,), "
           "arrival_time (n,), q_goal (n,6), qd_goal (n,6), pregrasp_pose (n,4,4), pregrasp_velocity (n,3), "
           "cost (n,6: smoothness, collision, feasibility, terminal, joint_limits, total), "
           "iterations_evaluations (n,2), times (n,5: solve, intersection, optimization, validation, "
           "stage_check; s), control_points (list: (m,6) or None), dt (n,))");

  py::class_<PyPlanner>(m, "Planner", "Multi-pregrasp motion generator.")
      .def(py::init<const PyRobotModel&, const PlannerSettings&>(), py::arg("robot"), py::arg("settings"),
           py::keep_alive<1, 2>())
      .def(
          "plan",
          [](const PyPlanner& p, const RealVector& q, const RealVector& qd, const RealVector& qdd,
             double t_now, const BodyMotion& target_motion, const RealMatrix3& target_rotation,
             const Real<PoseArray>& pregrasps,
             const std::vector<Obstacle>& obstacles, double latest_arrival,
             const std::optional<GraspStages>& stages, const std::optional<Eigen::Vector3d>& target_velocity) {
            PlanRequest request;
            request.start = to_state(q, qd, qdd);
            request.t_now = t_now;
            request.target.motion = target_motion;
            request.target.latest_arrival = latest_arrival;
            request.target.rotation = to_rotation(target_rotation.value, "target_rotation");
            request.pregrasps = to_poses(pregrasps);
            request.obstacles = obstacles;
            if (stages) request.stages = *stages;
            if (target_velocity) {
              require_finite(*target_velocity, "target_velocity");
              request.target.end_velocity = *target_velocity;
            }
            py::gil_scoped_release release;
            return p.planner.plan(request);
          },
          py::arg("q"), py::arg("qd"), py::arg("qdd"), py::arg("t_now"), py::arg("target_motion"),
          py::arg("target_rotation"), py::arg("pregrasps"), py::arg("obstacles"),
          py::arg("latest_arrival") = INFINITY, py::arg("stages") = py::none(),
          py::arg("target_velocity") = py::none(),
          "Plan every pregrasp (object_T_tool, (k,4,4)) from the arm state (rad, rad/s, rad/s^2) at t_now (s); "
          "meetings after latest_arrival (absolute s) only when no earlier one can be; with stages, a "
          "candidate whose APPROACH, CLOSE or LIFT would hit a box is not optimized (stage_collision); "
          "target_velocity (3,) m/s: the pregrasp is met with it instead of the motion's velocity")
      .def(
          "in_collision",
          [](const PyPlanner& p, const RealVector& q, double t, const std::vector<Obstacle>& obstacles,
             double inflation_m) {
            RobotWorkspace ws = p.planner.robot().make_workspace();
            return p.planner.in_collision(to_vec6(q, "q"), finite_time(t), obstacles, inflation(inflation_m), ws);
          },
          py::arg("q"), py::arg("t"), py::arg("obstacles"), py::arg("inflation_m") = 0.0,
          "True when the link OBBs (grown by inflation_m) overlap an obstacle at time t")
      .def(
          "clearance_bound",
          [](const PyPlanner& p, const RealVector& q, double t, const std::vector<Obstacle>& obstacles) {
            RobotWorkspace ws = p.planner.robot().make_workspace();
            return p.planner.clearance_bound(to_vec6(q, "q"), finite_time(t), obstacles, ws);
          },
          py::arg("q"), py::arg("t"), py::arg("obstacles"),
          "The gap (m) the validation certifies between the arm's bodies grown by validation_margin_m "
          "and the obstacles at time t (OBBs, refined by the links' convex hulls), or -1 below "
          "validation_min_gap_m")
      .def(
          "first_hit",
          [](const PyPlanner& p, const Real<RowPoints>& qs, const RealVector& times,
             const std::vector<Obstacle>& obstacles, double inflation_m) {
            require_finite(qs.value, "qs");
            require_finite(times.value, "times");
            if (qs.value.rows() != times.value.size()) throw Error("qs must hold one configuration per time");
            std::vector<Vec6> configs(static_cast<std::size_t>(qs.value.rows()));
            for (Eigen::Index k = 0; k < qs.value.rows(); ++k) configs[static_cast<std::size_t>(k)] = qs.value.row(k).transpose();
            const std::vector<double> t(times.value.data(), times.value.data() + times.value.size());
            const double grow = inflation(inflation_m);
            for (std::size_t k = 0; k < obstacles.size(); ++k) validate_obstacle(obstacles[k], k);
            py::gil_scoped_release release;
            RobotWorkspace ws = p.planner.robot().make_workspace();
            return p.planner.first_hit(configs, t, obstacles, grow, ws);
          },
          py::arg("qs"), py::arg("times"), py::arg("obstacles"), py::arg("inflation_m") = 0.0,
          "The first of times (k,) s at which the arm at qs (k,6) rad overlaps an obstacle (link OBBs grown by "
          "inflation_m), or inf")
      .def(
          "first_hit_along",
          [](const PyPlanner& p, const Real<PoseArray>& poses, const RealVector& times, const RealVector& seed,
             double t_from, const std::vector<Obstacle>& obstacles, double inflation_m) {
            const std::vector<Pose> tool = to_poses(poses, "poses");
            require_finite(times.value, "times");
            if (static_cast<std::size_t>(times.value.size()) != tool.size()) {
              throw Error("times must hold one time per pose");
            }
            const std::vector<double> t(times.value.data(), times.value.data() + times.value.size());
            const Vec6 q0 = to_vec6(seed, "seed");
            const double from = finite_time(t_from), grow = inflation(inflation_m);
            for (std::size_t k = 0; k < obstacles.size(); ++k) validate_obstacle(obstacles[k], k);
            py::gil_scoped_release release;
            RobotWorkspace ws = p.planner.robot().make_workspace();
            return p.planner.first_hit_along(tool, t, q0, from, obstacles, grow, ws);
          },
          py::arg("poses"), py::arg("times"), py::arg("seed"), py::arg("t_from"), py::arg("obstacles"),
          py::arg("inflation_m") = 0.0,
          "Follow tool poses (k,4,4) at times (k,) s through IK (each branch nearest the last, from seed; "
          "unreachable poses skipped): the first time >= t_from whose link OBBs (grown by inflation_m) "
          "overlap an obstacle, or inf");

  py::class_<CostFunction>(m, "TrajectoryCost", "The optimizer's objective J(x), for tests and tools.")
      .def(py::init([](const PyRobotModel& robot, const PlannerSettings& settings, std::vector<Obstacle> obstacles,
                       const RealVector& q, const RealVector& qd, const RealVector& qdd,
                       const RealVector& q_goal, const RealVector& qd_goal, double dt, int segments,
                       double t_start) {
             const Planner check_settings(robot.model(), settings);  // throws for invalid settings
             for (std::size_t k = 0; k < obstacles.size(); ++k) validate_obstacle(obstacles[k], k);
             // Knot spans far outside [1 us, 100 s] overflow the cost's 1/dt^k terms.
             if (!(dt >= 1e-6 && dt <= 100.0)) throw Error("dt must be in [1e-6, 100] s");
             if (segments < 4 || segments > 100000) throw Error("segments must be in [4, 100000]");
             if (!std::isfinite(t_start)) throw Error("t_start must be finite");
             const JointState start = to_state(q, qd, qdd);
             const Vec6 goal = to_vec6(q_goal, "q_goal");
             near_joint_range(start.q, robot.model().limits(), "start q");
             near_joint_range(goal, robot.model().limits(), "q_goal");
             auto f = std::make_unique<CostFunction>(robot.model(), settings, std::move(obstacles));
             f->cost.setup(start, goal, to_vec6(qd_goal, "qd_goal"), dt, segments, t_start, &f->obstacles);
             return f;
           }),
           py::arg("robot"), py::arg("settings"), py::arg("obstacles"), py::arg("q"), py::arg("qd"), py::arg("qdd"),
           py::arg("q_goal"), py::arg("qd_goal"), py::arg("dt"), py::arg("segments"), py::arg("t_start"),
           py::keep_alive<1, 2>())
      .def_property_readonly("num_variables", [](const CostFunction& f) { return f.cost.num_variables(); })
      .def(
          "pack",
          [](const CostFunction& f, const Real<RowPoints>& points, const RealVector& end_acceleration) {
            if (points.value.rows() != f.cost.num_points()) {
              throw Error("control_points must have num_points rows");
            }
            require_finite(points.value, "control_points");
            return f.cost.pack(points.value.transpose(), to_vec6(end_acceleration, "end_acceleration"));
          },
          py::arg("control_points"), py::arg("end_acceleration"), "variables x of control points (n, 6)")
      .def(
          "unpack",
          [](const CostFunction& f, const RealVector& x) {
            if (x.value.size() != f.cost.num_variables()) throw Error("x has the wrong size");
            ControlPoints Q;
            f.cost.unpack(x.value, Q);
            return RowPoints(Q.transpose());
          },
          py::arg("x"), "control points (n, 6) of variables x")
      .def(
          "__call__",
          [](CostFunction& f, const RealVector& x) {
            if (x.value.size() != f.cost.num_variables()) {
              throw Error("x must have " + std::to_string(f.cost.num_variables()) + " values");
            }
            require_finite(x.value, "x");
            Eigen::VectorXd g;
            const double value = f.cost.evaluate(x.value, g);
            return py::make_tuple(value, g, breakdown_dict(f.cost.breakdown()));
          },
          py::arg("x"), "(J, dJ/dx, breakdown) at x");

  m.def(
      "collision_cost",
      [](const PyRobotModel& robot, const RealVector& q, double t, const std::vector<Obstacle>& obstacles) {
        CollisionWorkspace ws(robot.model());
        Vec6 g;
        const double value = collision_cost(robot.model(), ws, to_vec6(q, "q"), finite_time(t), obstacles, g);
        return py::make_tuple(value, g);
      },
      py::arg("robot"), py::arg("q"), py::arg("t"), py::arg("obstacles"),
      "(J_c(q), dJ_c/dq) of one configuration with the obstacles at time t");
}
