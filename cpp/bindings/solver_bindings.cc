// Bindings of cpp/solver.
#include <pybind11/pybind11.h>

namespace dm::py_bind {

void RegisterSolver(pybind11::module_& m) { (void)m; }

}  // namespace dm::py_bind
