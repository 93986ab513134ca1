#include "bindings/arrays.h"

#include <cmath>
#include <sstream>

namespace dm::py_bind {

namespace {

std::string ShapeString(const py::array& a) {
  std::ostringstream s;
  s << "(";
  for (py::ssize_t i = 0; i < a.ndim(); ++i) s << (i ? ", " : "") << a.shape(i);
  s << (a.ndim() == 1 ? ",)" : ")");
  return s.str();
}

}  // namespace

FloatArray CheckedArray(const py::handle& obj, const char* name, int ndim,
                        std::vector<py::ssize_t> shape) {
  if (!py::isinstance<py::array>(obj))
    throw py::value_error(std::string(name) + " must be a numpy array");
  py::array a = py::reinterpret_borrow<py::array>(obj);
  if (!a.dtype().is(py::dtype::of<float>()))
    throw py::value_error(std::string(name) + " must be float32, got " +
                          std::string(py::str(a.dtype())));
  if (a.ndim() != ndim)
    throw py::value_error(std::string(name) + " must have " + std::to_string(ndim) +
                          " dimensions, got shape " + ShapeString(a));
  for (int i = 0; i < ndim; ++i) {
    if (a.shape(i) <= 0) throw py::value_error(std::string(name) + " must not be empty");
    if (i < static_cast<int>(shape.size()) && shape[i] >= 0 && a.shape(i) != shape[i])
      throw py::value_error(std::string(name) + " has shape " + ShapeString(a) +
                            ", which does not match the other images");
  }
  FloatArray out = FloatArray::ensure(a);
  if (!out) throw py::error_already_set();
  const float* p = out.data();
  for (py::ssize_t i = 0; i < out.size(); ++i)
    if (!std::isfinite(p[i])) throw py::value_error(std::string(name) + " holds non-finite values");
  return out;
}

FloatArray NewArray(std::vector<py::ssize_t> shape) { return FloatArray(shape); }

}  // namespace dm::py_bind
