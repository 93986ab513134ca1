// The extension module defocusmatte._core; one registration function per area.
#include <pybind11/pybind11.h>

#include <exception>
#include <stdexcept>

namespace dm::py_bind {
void RegisterCore(pybind11::module_& m);
void RegisterIo(pybind11::module_& m);
void RegisterSolver(pybind11::module_& m);
}  // namespace dm::py_bind

PYBIND11_MODULE(_core, m) {
  m.doc() = "defocusmatte C++ core: the defocus model, its derivatives, the solver and image I/O";
  // Bad input (dm's std::invalid_argument) becomes ValueError; its message may
  // hold a path that is not UTF-8, so it is decoded as the OS decodes names.
  pybind11::register_exception_translator([](std::exception_ptr thrown) {
    try {
      if (thrown) std::rethrow_exception(thrown);
    } catch (const std::invalid_argument& e) {
      PyObject* message = PyUnicode_DecodeFSDefault(e.what());
      PyErr_SetObject(PyExc_ValueError, message);
      Py_XDECREF(message);
    }
  });
  dm::py_bind::RegisterCore(m);
  dm::py_bind::RegisterIo(m);
  dm::py_bind::RegisterSolver(m);
}
