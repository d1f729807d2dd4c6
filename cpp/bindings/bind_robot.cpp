// Bindings of RobotModel, RobotSpec and the collision model. Conversion and input checks only.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cmath>
#include <optional>

#include "bind_common.hpp"

namespace py = pybind11;
using namespace seqspa;

namespace {

pinocchio::FrameIndex frame_or_tool(const RobotModel& m, const std::optional<std::string>& name) {
  return name ? m.frame_index(*name) : m.tool_frame();
}

py::array_t<double> stack_poses(const std::vector<Pose>& poses) {
  py::array_t<double> out({static_cast<py::ssize_t>(poses.size()), py::ssize_t{4}, py::ssize_t{4}});
  auto view = out.mutable_unchecked<3>();
  for (std::size_t k = 0; k < poses.size(); ++k)
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) view(k, r, c) = poses[k].matrix()(r, c);
  return out;
}

// (centers (n,3), rotations (n,3,3), half_extents (n,3)) of a list of OBBs.
py::tuple obb_arrays(const std::vector<Obb>& boxes) {
  const auto n = static_cast<py::ssize_t>(boxes.size());
  py::array_t<double> centers({n, py::ssize_t{3}}), rotations({n, py::ssize_t{3}, py::ssize_t{3}}),
      halves({n, py::ssize_t{3}});
  auto c = centers.mutable_unchecked<2>();
  auto r = rotations.mutable_unchecked<3>();
  auto h = halves.mutable_unchecked<2>();
  for (py::ssize_t k = 0; k < n; ++k) {
    for (int i = 0; i < 3; ++i) {
      c(k, i) = boxes[k].center[i];
      h(k, i) = boxes[k].half_extents[i];
      for (int j = 0; j < 3; ++j) r(k, i, j) = boxes[k].rotation(i, j);
    }
  }
  return py::make_tuple(centers, rotations, halves);
}

}  // namespace

void bind_robot(py::module_& m) {
  py::class_<SphereLayout>(m, "SphereLayout", "Layout of the collision control spheres.")
      .def(py::init<>())
      .def_readwrite("max_spacing_m", &SphereLayout::max_spacing_m,
                     "largest gap between neighbouring sphere centres along a body, m")
      .def_readwrite("bodies_without_spheres", &SphereLayout::bodies_without_spheres,
                     "bodies that get no spheres (static ones)");

  py::class_<RobotSpec>(m, "RobotSpec", "What the robot model needs beyond the URDF (UR5 + gripper).")
      .def(py::init<>())
      .def_readwrite("arm_joints", &RobotSpec::arm_joints, "the 6 arm joints, base to tip")
      .def_readwrite("tool_frame", &RobotSpec::tool_frame, "tool-centre frame name")
      .def_readwrite("flange_frame", &RobotSpec::flange_frame, "flange frame name")
      .def_readwrite("finger_joints", &RobotSpec::finger_joints, "gripper joints (locked)")
      .def_readwrite("finger_opening_m", &RobotSpec::finger_opening_m, "locked opening, m")
      .def_property(
          "velocity_limit", [](const RobotSpec& s) { return s.velocity_limit; },
          [](RobotSpec& s, const Real<Vec6>& v) { s.velocity_limit = v.value; }, "rad/s per joint")
      .def_property(
          "acceleration_limit", [](const RobotSpec& s) { return s.acceleration_limit; },
          [](RobotSpec& s, const Real<Vec6>& v) { s.acceleration_limit = v.value; }, "rad/s^2 per joint")
      .def_readwrite("spheres", &RobotSpec::spheres, "control-sphere layout")
      .def_readwrite("self_collision_pairs", &RobotSpec::self_collision_pairs,
                     "link pairs checked against each other; empty: every two links >= 2 joints apart");

  py::class_<PyRobotModel>(m, "RobotModel", "UR-type arm + gripper: FK, Jacobians, IK, collision model.")
      .def(py::init<const std::string&, const RobotSpec&, const std::vector<std::string>&>(),
           py::arg("urdf_path"), py::arg("spec") = RobotSpec{},
           py::arg("package_dirs") = std::vector<std::string>{},
           "Load the URDF; the non-arm joints are locked (fingers at spec.finger_opening_m).")
      .def_property_readonly("lower", [](const PyRobotModel& r) { return r.model().limits().lower; },
                             "joint position lower limits, rad (6,)")
      .def_property_readonly("upper", [](const PyRobotModel& r) { return r.model().limits().upper; },
                             "joint position upper limits, rad (6,)")
      .def_property_readonly("velocity_limit",
                             [](const PyRobotModel& r) { return r.model().limits().velocity; },
                             "joint velocity limits, rad/s (6,)")
      .def_property_readonly("acceleration_limit",
                             [](const PyRobotModel& r) { return r.model().limits().acceleration; },
                             "joint acceleration limits, rad/s^2 (6,)")
      .def_property_readonly("joint_names", [](const PyRobotModel& r) { return r.model().spec().arm_joints; },
                             "arm joint names, base to tip")
      .def_property_readonly(
          "link_names",
          [](const PyRobotModel& r) {
            std::vector<std::string> names;
            for (auto f : r.model().link_frames()) names.push_back(r.model().model().frames[f].name);
            return names;
          },
          "names of the link (body) frames, in model order")
      .def_property_readonly("tool_frame", [](const PyRobotModel& r) { return r.model().spec().tool_frame; },
                             "tool-centre frame name")
      .def_property_readonly(
          "dh_parameters",
          [](const PyRobotModel& r) {
            const auto& d = r.model().ik().dh();
            return py::dict(py::arg("d1") = d.d1, py::arg("a2") = d.a2, py::arg("a3") = d.a3,
                            py::arg("d4") = d.d4, py::arg("d5") = d.d5, py::arg("d6") = d.d6);
          },
          "the UR DH lengths (m) read from the URDF")
      .def(
          "frame_pose",
          [](PyRobotModel& r, const RealVector& q, const std::optional<std::string>& frame) {
            const RobotModel& m = r.model();
            return Eigen::Matrix4d(m.frame_pose(to_vec6(q), frame_or_tool(m, frame), r.ws()).matrix());
          },
          py::arg("q"), py::arg("frame") = py::none(),
          "world_T_frame (4x4) at q (rad, (6,)); frame defaults to the tool-centre frame")
      .def(
          "link_poses",
          [](PyRobotModel& r, const RealVector& q) {
            const RobotModel& m = r.model();
            m.forward_kinematics(to_vec6(q), r.ws());
            std::vector<Pose> poses;
            for (auto f : m.link_frames()) poses.emplace_back(r.ws().data.oMf[f].toHomogeneousMatrix());
            return stack_poses(poses);
          },
          py::arg("q"), "world poses (n_links, 4, 4) of every link frame, in link_names order")
      .def(
          "jacobian",
          [](PyRobotModel& r, const RealVector& q, const std::optional<std::string>& frame) {
            const RobotModel& m = r.model();
            return m.frame_jacobian(to_vec6(q), frame_or_tool(m, frame), r.ws());
          },
          py::arg("q"), py::arg("frame") = py::none(),
          "6x6 Jacobian of the frame origin, world-aligned axes, rows (v; w); default tool frame")
      .def(
          "ik_all",
          [](const PyRobotModel& r, const RealMatrix4& pose, double q6_hint) {
            const Pose T = pose_from_matrix(pose.value, "pose");
            if (!std::isfinite(q6_hint)) throw Error("q6_hint must be finite");
            UrIk::Solutions solutions;
            int n = 0;
            {
              py::gil_scoped_release release;
              n = r.model().ik().solve_all(T, solutions, q6_hint);
            }
            Eigen::Matrix<double, Eigen::Dynamic, 6, Eigen::RowMajor> out(n, 6);
            for (int k = 0; k < n; ++k) out.row(k) = solutions[k].transpose();
            return out;
          },
          py::arg("pose"), py::arg("q6_hint") = 0.0,
          "All IK branches (n, 6) of a tool-centre pose (4x4, world); n = 0 when unreachable")
      .def(
          "ik_nearest",
          [](const PyRobotModel& r, const RealMatrix4& pose, const RealVector& seed,
             const std::optional<RealVector>& weights) -> std::optional<Vec6> {
            const Pose T = pose_from_matrix(pose.value, "pose");
            const Vec6 s = to_vec6(seed, "seed");
            Vec6 w = Vec6::Ones();
            if (weights) {
              w = to_vec6(*weights, "weights");
              if ((w.array() < 0.0).any()) throw Error("weights must be >= 0");
            }
            return r.model().ik().solve_nearest(T, s, w);
          },
          py::arg("pose"), py::arg("seed"), py::arg("weights") = py::none(),
          "The IK branch nearest seed (rad) in weighted joint distance, or None if unreachable")
      .def_property_readonly(
          "self_collision_pairs",
          [](const PyRobotModel& r) {
            const auto& self = r.model().self_collision();
            std::vector<std::pair<std::string, std::string>> names;
            for (const auto& p : self.pairs()) names.emplace_back(self.bodies()[p.near].name, self.bodies()[p.far].name);
            return names;
          },
          "the checked self-collision pairs (nearer link, farther link)")
      .def(
          "self_distances",
          [](PyRobotModel& r, const RealVector& q) {
            r.model().forward_kinematics(to_vec6(q), r.ws());
            const auto& self = r.model().self_collision();
            const auto n = static_cast<Eigen::Index>(self.pairs().size());
            Eigen::VectorXd spheres(n), hulls(n), exact(n);
            for (Eigen::Index p = 0; p < n; ++p) {
              const auto k = static_cast<std::size_t>(p);
              spheres[p] = self.sphere_gap(r.ws().data, k);
              hulls[p] = self.hull_distance(r.ws().data, k).distance;
              exact[p] = self.exact_distance(r.ws().data, r.model().collision_geometry(), k);
            }
            return py::make_tuple(spheres, hulls, exact);
          },
          py::arg("q"),
          "per checked self pair at q (rad): (bounding-sphere gap, hull distance, mesh distance), m")
      .def(
          "self_gap_bounds",
          [](PyRobotModel& r, const RealVector& q, double enough_m) {
            if (!(std::isfinite(enough_m) && enough_m >= 0.0)) throw Error("enough_m must be finite and >= 0");
            const Vec6 q6 = to_vec6(q);
            r.model().forward_kinematics(q6, r.ws());
            const auto& self = r.model().self_collision();
            Eigen::VectorXd bounds(static_cast<Eigen::Index>(self.pairs().size()));
            for (Eigen::Index p = 0; p < bounds.size(); ++p)
              bounds[p] = self.gap_bound(r.ws().data, static_cast<std::size_t>(p), enough_m, nullptr, &q6);
            return bounds;
          },
          py::arg("q"), py::arg("enough_m"),
          "per checked self pair at q (rad): a lower bound of its distance, m, from the cheapest test that "
          "reaches enough_m (bounding spheres, the pair's distance table, OBBs, else hulls: the planner's "
          "goal check)")
      .def(
          "tabulate_self_collision", [](const PyRobotModel& r) { r.model().self_collision().tabulate(); },
          py::call_guard<py::gil_scoped_release>(),
          "build the distance tables of the pairs two joints apart now (else at the first planning call)")
      .def_property_readonly(
          "obb_bodies",
          [](const PyRobotModel& r) {
            std::vector<std::string> names;
            for (const auto& b : r.model().collision().obbs()) names.push_back(b.body);
            return names;
          },
          "collision body (URDF link) of each OBB")
      .def_property_readonly(
          "obb_joints",
          [](const PyRobotModel& r) {
            std::vector<std::size_t> joints;
            for (const auto& b : r.model().collision().obbs()) joints.push_back(b.joint);
            return joints;
          },
          "Pinocchio joint index (0 = base) each OBB is fixed to")
      .def_property_readonly(
          "obb_gripper",
          [](const PyRobotModel& r) {
            std::vector<bool> flags;
            for (const auto& b : r.model().collision().obbs()) flags.push_back(b.gripper);
            return flags;
          },
          "whether each OBB is a gripper part (below the flange)")
      .def(
          "local_obbs",
          [](const PyRobotModel& r) {
            std::vector<Obb> boxes;
            for (const auto& b : r.model().collision().obbs()) boxes.push_back(b.box);
            return obb_arrays(boxes);
          },
          "OBBs in their joint frames: (centers (n,3), rotations (n,3,3), half_extents (n,3)), m")
      .def(
          "world_obbs",
          [](PyRobotModel& r, const RealVector& q) {
            r.model().forward_kinematics(to_vec6(q), r.ws());
            std::vector<Obb> boxes;
            r.model().collision().world_obbs(r.ws().data, boxes);
            return obb_arrays(boxes);
          },
          py::arg("q"), "world OBBs at q: (centers (n,3), rotations (n,3,3), half_extents (n,3)), m")
      .def(
          "local_spheres",
          [](const PyRobotModel& r) {
            const auto& spheres = r.model().collision().spheres();
            const auto n = static_cast<Eigen::Index>(spheres.size());
            Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor> centers(n, 3);
            Eigen::VectorXd radii(n);
            std::vector<std::size_t> bodies, joints;
            std::vector<bool> gripper;
            for (Eigen::Index k = 0; k < n; ++k) {
              centers.row(k) = spheres[k].center.transpose();
              radii[k] = spheres[k].radius;
              bodies.push_back(spheres[k].body);
              joints.push_back(spheres[k].joint);
              gripper.push_back(spheres[k].gripper);
            }
            return py::make_tuple(centers, radii, bodies, joints, gripper);
          },
          "control spheres in joint frames: (centers (m,3), radii (m,), obb index, joint index, gripper)")
      .def(
          "world_spheres",
          [](PyRobotModel& r, const RealVector& q) {
            r.model().forward_kinematics(to_vec6(q), r.ws());
            Eigen::Matrix3Xd centers;
            r.model().collision().world_sphere_centers(r.ws().data, centers);
            return Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>(centers.transpose());
          },
          py::arg("q"), "world centres (m, 3) of the control spheres at q, m");
}
