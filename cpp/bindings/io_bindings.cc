// Bindings of cpp/io: OpenImageIO reading and writing.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <string>

#include "bindings/arrays.h"
#include "io/image_io.h"

namespace dm::py_bind {

namespace {

Encoding ParseEncoding(const std::string& name) {
  if (name == "auto") return Encoding::kAuto;
  if (name == "srgb") return Encoding::kSrgb;
  if (name == "linear") return Encoding::kLinear;
  throw py::value_error("encoding must be 'auto', 'srgb' or 'linear', got '" + name + "'");
}

}  // namespace

void RegisterIo(py::module_& m) {
  m.def("read_image", [](const std::string& path, const std::string& encoding) {
    const Encoding enc = ParseEncoding(encoding);
    Image image;
    {
      py::gil_scoped_release release;
      image = ReadImage(path, enc);
    }
    FloatArray out = NewArray({image.height, image.width, image.channels});
    std::copy(image.pixels.begin(), image.pixels.end(), out.mutable_data());
    return out;
  }, py::arg("path"), py::arg("encoding") = "auto",
     "Reads an image as linear float32 H x W x C.");
  m.def("write_image", [](const std::string& path, const py::handle& array, int bits,
                          const std::string& encoding) {
    const Encoding enc = ParseEncoding(encoding);
    if (!py::isinstance<py::array>(array)) throw py::value_error("image must be a numpy array");
    const int ndim = static_cast<int>(py::reinterpret_borrow<py::array>(array).ndim());
    if (ndim != 2 && ndim != 3) throw py::value_error("image must be H x W or H x W x C");
    FloatArray a = CheckedArray(array, "image", ndim, {});
    Image image;
    image.height = static_cast<int>(a.shape(0));
    image.width = static_cast<int>(a.shape(1));
    image.channels = ndim == 3 ? static_cast<int>(a.shape(2)) : 1;
    image.pixels.assign(a.data(), a.data() + a.size());
    py::gil_scoped_release release;
    WriteImage(path, image, bits, enc);
  }, py::arg("path"), py::arg("image"), py::arg("bits") = 16, py::arg("encoding") = "auto",
     "Writes linear float32 H x W (x C) values; atomically (temporary file, then rename).");
}

}  // namespace dm::py_bind
