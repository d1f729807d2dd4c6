#pragma once
// Conversions shared by the binding files.

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <string>
#include <vector>

#include "seqspa/robot_model.hpp"

namespace seqspa {

/// An array argument taken from Python only when it holds real numbers (bool, int, float, or an
/// object array of those) with the dimensions of T: a vector 1, a matrix 2, a pybind11 array any.
/// pybind11's own casters force-cast numeric strings, drop imaginary parts and take a (6, 1) array
/// for a 6-vector; a Real<T> argument refuses all three with a TypeError.
template <typename T>
struct Real {
  T value;
};

namespace binding_detail {

template <typename T, typename = void>
struct ArrayDims {
  static constexpr int value = -1;  // any
};
template <typename T>
struct ArrayDims<T, std::void_t<decltype(T::ColsAtCompileTime)>> {
  static constexpr int value = T::ColsAtCompileTime == 1 ? 1 : 2;
};

/// Whether src converts to an array of real numbers with ndim dimensions (-1: any).
inline bool holds_real_numbers(pybind11::handle src, int ndim) {
  namespace py = pybind11;
  const py::array array = py::array::ensure(src);  // numpy's own dtype for lists; nullptr if none
  if (!array || (ndim >= 0 && array.ndim() != ndim)) return false;
  const char kind = array.dtype().kind();
  if (kind == 'b' || kind == 'i' || kind == 'u' || kind == 'f') return true;
  if (kind != 'O') return false;
  static const py::handle real_type = py::object(py::module_::import("numbers").attr("Real")).release();
  for (const py::handle item : py::iter(array.attr("flat"))) {
    if (!py::isinstance(item, real_type)) return false;
  }
  return true;
}

}  // namespace binding_detail

using RealVector = Real<Eigen::VectorXd>;
using RealMatrix3 = Real<Eigen::Matrix3d>;
using RealMatrix4 = Real<Eigen::Matrix4d>;

/// A finite 6-vector named `what` (joint values, a seed, weights), or a clear Error.
inline Vec6 to_vec6(const RealVector& v, const char* what = "q") {
  if (v.value.size() != kArmDof) {
    throw Error(std::string(what) + " must have shape (6,), got " + std::to_string(v.value.size()) +
                " values");
  }
  require_finite(v.value, what);
  return v.value;
}

/// A RobotModel with its own workspace, for Python calls (the GIL serialises them).
class PyRobotModel {
 public:
  PyRobotModel(const std::string& urdf, const RobotSpec& spec, const std::vector<std::string>& dirs)
      : model_(urdf, spec, dirs), ws_(model_.make_workspace()) {}

  const RobotModel& model() const { return model_; }
  RobotWorkspace& ws() { return ws_; }

 private:
  RobotModel model_;
  RobotWorkspace ws_;
};

}  // namespace seqspa

namespace pybind11::detail {

template <typename T>
struct type_caster<seqspa::Real<T>> {
  PYBIND11_TYPE_CASTER(seqspa::Real<T>, make_caster<T>::name);

  bool load(handle src, bool convert) {
    namespace bd = seqspa::binding_detail;
    if (!bd::holds_real_numbers(src, bd::ArrayDims<T>::value)) return false;
    make_caster<T> inner;
    if (!inner.load(src, convert)) return false;
    value.value = cast_op<T&&>(std::move(inner));
    return true;
  }

  static handle cast(const seqspa::Real<T>& src, return_value_policy policy, handle parent) {
    return make_caster<T>::cast(src.value, policy, parent);
  }
};

}  // namespace pybind11::detail
