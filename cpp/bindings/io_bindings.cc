// Bindings of cpp/io: OpenImageIO reading and writing.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <memory>
#include <string>
#include <vector>

#include "bindings/arrays.h"
#include "io/image_io.h"
#include "io/matte_images.h"
#include "io/output_folder.h"

namespace dm::py_bind {

namespace {

Encoding ParseEncoding(const std::string& name) {
  if (name == "auto") return Encoding::kAuto;
  if (name == "srgb") return Encoding::kSrgb;
  if (name == "linear") return Encoding::kLinear;
  throw py::value_error("encoding must be 'auto', 'srgb' or 'linear', got '" + name + "'");
}

OutputFolderOptions FolderOptions(const std::string& kind, const std::vector<std::string>& owned,
                                  const std::vector<std::string>& inputs, bool overwrite, bool resume) {
  OutputFolderOptions options;
  options.kind = kind;
  options.owned = owned;
  options.inputs = inputs;
  options.overwrite = overwrite;
  options.resume = resume;
  return options;
}

const char* StateName(OutputState state) {
  switch (state) {
    case OutputState::kAbsent: return "absent";
    case OutputState::kEmpty: return "empty";
    case OutputState::kPrevious: return "previous";
  }
  return "";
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

  // The images of a matte folder (io/matte_images.h): the one writer, shared with defocusmatte-cli.
  m.attr("MATTE_FILES") = py::cast(MatteFiles());
  m.def("write_matte_images", [](const std::string& dir, const py::handle& alpha, const py::handle& foreground,
                                 const py::handle& background, const py::handle& alpha_sigma,
                                 const py::handle& pinhole, const py::handle& trimap, const std::string& layers) {
    if (layers != "png" && layers != "exr")
      throw py::value_error("layers must be 'png' or 'exr', got '" + layers + "'");
    FloatArray a = CheckedArray(alpha, "alpha", 2, {});
    const py::ssize_t H = a.shape(0), W = a.shape(1);
    FloatArray f = CheckedArray(foreground, "foreground", 3, {H, W, 3});
    FloatArray b = CheckedArray(background, "background", 3, {H, W, 3});
    FloatArray s = CheckedArray(alpha_sigma, "alpha_sigma", 2, {H, W});
    FloatArray p;  // None: no preview.png
    if (!pinhole.is_none()) p = CheckedArray(pinhole, "pinhole", 3, {H, W, 3});
    auto t = py::array_t<uint8_t, py::array::c_style | py::array::forcecast>::ensure(trimap);
    if (!t || t.ndim() != 2 || t.shape(0) != H || t.shape(1) != W)
      throw py::value_error("trimap must be a uint8 array of the alpha's shape");
    MatteLayers matte;
    matte.height = static_cast<int>(H);
    matte.width = static_cast<int>(W);
    matte.alpha = a.data();
    matte.foreground = f.data();
    matte.background = b.data();
    matte.alpha_sigma = s.data();
    matte.pinhole = pinhole.is_none() ? nullptr : p.data();
    matte.trimap = t.data();
    py::gil_scoped_release release;
    WriteMatteImages(dir, matte, {}, layers == "exr" ? LayerFormat::kExr32 : LayerFormat::kPng16);
  }, py::arg("dir"), py::arg("alpha"), py::arg("foreground"), py::arg("background"), py::arg("alpha_sigma"),
     py::arg("pinhole"), py::arg("trimap"), py::arg("layers") = "png",
     "Writes a matte folder's images (all but report.json) into the existing folder `dir`; with "
     "pinhole None, all but preview.png too; with layers 'exr', alpha, foreground, background and rgba "
     "as 32-bit float EXR files.");

  // Output folders (io/output_folder.h).  Paths go in and come out as bytes
  // (os.fsencode / os.fsdecode), so any file name the OS accepts works.
  m.attr("OUTPUT_MANIFEST") = kManifestName;
  m.def("check_output_folder", [](const std::string& dest, const std::string& kind,
                                  const std::vector<std::string>& owned, const std::vector<std::string>& inputs,
                                  bool overwrite, bool resume) {
    return std::string(StateName(CheckOutputFolder(dest, FolderOptions(kind, owned, inputs, overwrite, resume))));
  }, py::arg("dest"), py::arg("kind"), py::arg("owned"), py::arg("inputs"), py::arg("overwrite") = false,
     py::arg("resume") = false,
     "'absent', 'empty' or 'previous'; ValueError when the folder may not receive the output.");
  m.def("open_output_folder", [](const std::string& dest, const std::string& kind,
                                 const std::vector<std::string>& owned, const std::vector<std::string>& inputs,
                                 bool resume) {
    return py::bytes(OpenOutputFolder(dest, FolderOptions(kind, owned, inputs, false, resume)));
  }, py::arg("dest"), py::arg("kind"), py::arg("owned"), py::arg("inputs"), py::arg("resume") = false,
     "Creates (or takes) a folder written in place, its manifest first; returns its absolute path.");
  m.def("check_output_file", &CheckOutputFile, py::arg("dest"), py::arg("inputs"), py::arg("overwrite") = false,
        "ValueError when a single-file output may not be written there.");
  m.def("default_file_mode", &DefaultFileMode, "File mode bits a new file gets from the umask.");
  py::class_<StagedOutputFolder>(m, "StagedOutputFolder",
                                 "A folder output staged beside its destination (io/output_folder.h).")
      .def(py::init([](const std::string& dest, const std::string& kind, const std::vector<std::string>& owned,
                       const std::vector<std::string>& inputs, bool overwrite) {
             return std::make_unique<StagedOutputFolder>(dest, FolderOptions(kind, owned, inputs, overwrite,
                                                                             false));
           }), py::arg("dest"), py::arg("kind"), py::arg("owned"), py::arg("inputs"),
           py::arg("overwrite") = false)
      .def_property_readonly("path", [](const StagedOutputFolder& f) { return py::bytes(f.path()); })
      .def_property_readonly("dest", [](const StagedOutputFolder& f) { return py::bytes(f.dest()); })
      .def("commit", &StagedOutputFolder::Commit)
      .def("discard", &StagedOutputFolder::Discard);
}

}  // namespace dm::py_bind
