// seqspa._core: the compiled core. Private: users import seqspa, which wraps it.
#include <pybind11/pybind11.h>

#include "seqspa/types.hpp"

namespace py = pybind11;

void bind_robot(py::module_& m);
void bind_planning(py::module_& m);
void bind_grasping(py::module_& m);
void bind_prediction(py::module_& m);

PYBIND11_MODULE(_core, m) {
  m.doc() = "seqspa C++ core (private; use the seqspa package)";
  py::register_exception<seqspa::Error>(m, "SeqspaError", PyExc_ValueError);
  bind_robot(m);
  bind_planning(m);
  bind_grasping(m);
  bind_prediction(m);
}
