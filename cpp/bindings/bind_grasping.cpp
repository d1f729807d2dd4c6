// Bindings of the online pregrasp filter's collision part. Conversion and input checks only.
#include <cmath>

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "bind_common.hpp"
#include "seqspa/pregrasp_boxes.hpp"

namespace py = pybind11;
using namespace seqspa;

namespace {

using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;

// Boxes from centres (n, 3), rotations (n, 3, 3) (axes as columns) and half extents (n, 3).
std::vector<Obb> to_boxes(const Array& centers, const Array& rotations, const Array& halves, const char* what) {
  const py::ssize_t n = centers.ndim() == 2 ? centers.shape(0) : -1;
  if (n < 0 || centers.shape(1) != 3 || rotations.ndim() != 3 || rotations.shape(0) != n ||
      rotations.shape(1) != 3 || rotations.shape(2) != 3 || halves.ndim() != 2 || halves.shape(0) != n ||
      halves.shape(1) != 3) {
    throw Error(std::string(what) + ": centres (n, 3), rotations (n, 3, 3) and half extents (n, 3)");
  }
  const auto c = centers.unchecked<2>();
  const auto R = rotations.unchecked<3>();
  const auto h = halves.unchecked<2>();
  std::vector<Obb> boxes(static_cast<std::size_t>(n));
  for (py::ssize_t k = 0; k < n; ++k) {
    Obb& b = boxes[static_cast<std::size_t>(k)];
    for (int i = 0; i < 3; ++i) {
      b.center[i] = c(k, i);
      b.half_extents[i] = h(k, i);
      for (int j = 0; j < 3; ++j) b.rotation(i, j) = R(k, i, j);
    }
    if (!b.center.allFinite() || !b.rotation.allFinite() || !b.half_extents.allFinite()) {
      throw Error(std::string(what) + " must be finite");
    }
  }
  return boxes;
}

}  // namespace

void bind_grasping(py::module_& m) {
  py::class_<PregraspBoxes>(m, "PregraspBoxes", "Every pregrasp's gripper boxes (object frame), tested at once.")
      .def(py::init([](const Array& centers, const Array& rotations, const Array& halves, std::vector<int> owner,
                       int pregrasps) {
             return PregraspBoxes(to_boxes(centers, rotations, halves, "boxes"), std::move(owner), pregrasps);
           }),
           py::arg("centers"), py::arg("rotations"), py::arg("half_extents"), py::arg("owner"), py::arg("pregrasps"),
           "boxes (object frame: centres (n,3) m, rotations (n,3,3), half extents (n,3) m), box k of pregrasp "
           "owner[k] (non-decreasing)")
      .def_property_readonly("pregrasps", &PregraspBoxes::pregrasps)
      .def(
          "blocked",
          [](const PregraspBoxes& p, const Eigen::Matrix4d& world_T_object, const Array& centers,
             const Array& rotations, const Array& halves, double belt_top_m, const std::vector<bool>& alive) {
            const Pose T = pose_from_matrix(world_T_object, "world_T_object");
            const std::vector<Obb> obstacles = to_boxes(centers, rotations, halves, "obstacles");
            if (std::isinf(belt_top_m)) throw Error("belt_top_m must be finite or NaN (no belt)");
            std::vector<PregraspBlock> blocks;
            {
              py::gil_scoped_release release;
              blocks = p.blocked(T, obstacles, belt_top_m, alive);
            }
            py::array_t<std::int8_t> out(static_cast<py::ssize_t>(blocks.size()));
            auto view = out.mutable_unchecked<1>();
            for (std::size_t i = 0; i < blocks.size(); ++i) view(static_cast<py::ssize_t>(i)) = static_cast<std::int8_t>(blocks[i]);
            return out;
          },
          py::arg("world_T_object"), py::arg("centers"), py::arg("rotations"), py::arg("half_extents"),
          py::arg("belt_top_m"), py::arg("alive"),
          "per pregrasp (n,) int8: 0 kept, 1 below belt_top_m (m; NaN: no belt), 2 overlapping an obstacle box "
          "(centres (m,3), rotations (m,3,3), half extents (m,3), m); pregrasps not alive are left 0");
}
