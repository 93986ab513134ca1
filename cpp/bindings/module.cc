// The extension module defocusmatte._core; one registration function per area.
#include <pybind11/pybind11.h>

namespace dm::py_bind {
void RegisterCore(pybind11::module_& m);
void RegisterIo(pybind11::module_& m);
void RegisterSolver(pybind11::module_& m);
}  // namespace dm::py_bind

PYBIND11_MODULE(_core, m) {
  m.doc() = "defocusmatte C++ core: the defocus model, its derivatives, the solver and image I/O";
  dm::py_bind::RegisterCore(m);
  dm::py_bind::RegisterIo(m);
  dm::py_bind::RegisterSolver(m);
}
