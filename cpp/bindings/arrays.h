// Checked conversion between numpy arrays and the core's image views.
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <string>
#include <vector>

namespace dm::py_bind {

namespace py = pybind11;
using FloatArray = py::array_t<float, py::array::c_style>;

// Returns `obj` as a C-contiguous float32 array after checking it: a numpy
// float32 array of `ndim` dimensions whose shape matches `shape` where an entry
// is >= 0, with finite values.  Throws ValueError naming `name` otherwise.
FloatArray CheckedArray(const py::handle& obj, const char* name, int ndim,
                        std::vector<py::ssize_t> shape);

// A new float32 array of the given shape.
FloatArray NewArray(std::vector<py::ssize_t> shape);

}  // namespace dm::py_bind
