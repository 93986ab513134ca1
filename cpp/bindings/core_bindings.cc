// Bindings of cpp/core: disk kernels, filtering, cameras and the model.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <memory>
#include <tuple>
#include <vector>

#include "bindings/arrays.h"
#include "core/camera.h"
#include "core/convolve.h"
#include "core/disk.h"
#include "core/model.h"
#include "core/parallel.h"

namespace dm::py_bind {

namespace {

using SensorTuple = std::tuple<double, double, double>;  // fg_radius, bg_radius, weight

Rig MakeRig(const std::vector<SensorTuple>& sensors) {
  Rig rig;
  for (const auto& [rh, rg, w] : sensors) rig.sensors.push_back(Sensor{"", rh, rg, w});
  rig.Check();
  return rig;
}

// The model bound together with the image shape it was made for.
class PyModel {
 public:
  PyModel(const std::vector<SensorTuple>& sensors, int height, int width, int channels,
          int num_threads)
      : model_(MakeRig(sensors), height, width, channels, num_threads) {}

  void SetScene(const py::handle& alpha, const py::handle& fg, const py::handle& bg) {
    const int H = model_.height(), W = model_.width(), C = model_.channels();
    FloatArray a = CheckedArray(alpha, "alpha", 2, {H, W});
    FloatArray f = CheckedArray(fg, "foreground", 3, {H, W, C});
    FloatArray b = CheckedArray(bg, "background", 3, {H, W, C});
    py::gil_scoped_release release;
    model_.SetScene(a.data(), f.data(), b.data());
    has_scene_ = true;
  }

  py::list Composites() {
    RequireScene();
    py::list out;
    for (int s = 0; s < model_.num_sensors(); ++s) {
      FloatArray c = NewArray(ColourShape());
      float* p = c.mutable_data();
      {
        py::gil_scoped_release release;
        model_.Composite(s, p);
      }
      out.append(c);
    }
    return out;
  }

  py::tuple Residuals(const py::sequence& images) {
    RequireScene();
    std::vector<FloatArray> in = CheckedSensors(images, "images");
    std::vector<FloatArray> res;
    std::vector<const float*> in_ptr;
    std::vector<float*> res_ptr;
    for (auto& a : in) in_ptr.push_back(a.data());
    for (int s = 0; s < model_.num_sensors(); ++s) {
      res.push_back(NewArray(ColourShape()));
      res_ptr.push_back(res.back().mutable_data());
    }
    double cost;
    {
      py::gil_scoped_release release;
      cost = model_.Residuals(in_ptr.data(), res_ptr.data());
    }
    py::list list;
    for (auto& r : res) list.append(r);
    return py::make_tuple(cost, list);
  }

  // A step (d_alpha H x W, d_fg and d_bg H x W x C), checked.
  struct Step {
    FloatArray a, f, b;
  };
  Step CheckedStep(const py::handle& d_alpha, const py::handle& d_fg, const py::handle& d_bg) const {
    RequireScene();
    const int H = model_.height(), W = model_.width(), C = model_.channels();
    return {CheckedArray(d_alpha, "d_alpha", 2, {H, W}), CheckedArray(d_fg, "d_foreground", 3, {H, W, C}),
            CheckedArray(d_bg, "d_background", 3, {H, W, C})};
  }

  py::list JacobianTimes(const py::handle& d_alpha, const py::handle& d_fg, const py::handle& d_bg) {
    auto [a, f, b] = CheckedStep(d_alpha, d_fg, d_bg);
    std::vector<FloatArray> out;
    std::vector<float*> ptr;
    for (int s = 0; s < model_.num_sensors(); ++s) {
      out.push_back(NewArray(ColourShape()));
      ptr.push_back(out.back().mutable_data());
    }
    {
      py::gil_scoped_release release;
      model_.JacobianTimes(a.data(), f.data(), b.data(), ptr.data());
    }
    py::list list;
    for (auto& o : out) list.append(o);
    return list;
  }

  py::tuple JacobianTransposeTimes(const py::sequence& ys) {
    RequireScene();
    std::vector<FloatArray> in = CheckedSensors(ys, "y");
    std::vector<const float*> ptr;
    for (auto& a : in) ptr.push_back(a.data());
    FloatArray ga = NewArray({model_.height(), model_.width()});
    FloatArray gf = NewArray(ColourShape()), gb = NewArray(ColourShape());
    float *pa = ga.mutable_data(), *pf = gf.mutable_data(), *pb = gb.mutable_data();
    {
      py::gil_scoped_release release;
      model_.JacobianTransposeTimes(ptr.data(), pa, pf, pb);
    }
    return py::make_tuple(ga, gf, gb);
  }

  py::tuple NormalTimes(const py::handle& d_alpha, const py::handle& d_fg, const py::handle& d_bg) {
    auto [a, f, b] = CheckedStep(d_alpha, d_fg, d_bg);
    FloatArray ga = NewArray({model_.height(), model_.width()}), gf = NewArray(ColourShape()), gb = NewArray(ColourShape());
    float *pa = ga.mutable_data(), *pf = gf.mutable_data(), *pb = gb.mutable_data();
    {
      py::gil_scoped_release release;
      model_.NormalTimes(a.data(), f.data(), b.data(), pa, pf, pb);
    }
    return py::make_tuple(ga, gf, gb);
  }

  py::tuple Gradient(const py::sequence& images) {
    py::tuple r = Residuals(images);
    py::tuple g = JacobianTransposeTimes(r[1].cast<py::sequence>());
    return py::make_tuple(r[0], g[0], g[1], g[2]);
  }

  const CompositeModel& model() const { return model_; }

 private:
  std::vector<py::ssize_t> ColourShape() const {
    return {model_.height(), model_.width(), model_.channels()};
  }
  void RequireScene() const {
    if (!has_scene_) throw py::value_error("set_scene must be called first");
  }
  std::vector<FloatArray> CheckedSensors(const py::sequence& arrays, const char* name) const {
    if (static_cast<int>(py::len(arrays)) != model_.num_sensors())
      throw py::value_error(std::string(name) + " must hold one image per sensor (" +
                            std::to_string(model_.num_sensors()) + ")");
    std::vector<FloatArray> out;
    for (size_t s = 0; s < py::len(arrays); ++s)
      out.push_back(CheckedArray(arrays[s], name, 3,
                                 {model_.height(), model_.width(), model_.channels()}));
    return out;
  }

  CompositeModel model_;
  bool has_scene_ = false;
};

FloatArray Filter(const py::handle& image, double radius, bool adjoint, int num_threads) {
  if (!py::isinstance<py::array>(image)) throw py::value_error("image must be a numpy array");
  const int ndim = static_cast<int>(py::reinterpret_borrow<py::array>(image).ndim());
  if (ndim != 2 && ndim != 3) throw py::value_error("image must be H x W or H x W x C");
  FloatArray in = CheckedArray(image, "image", ndim, {});
  const DiskKernel kernel = DiskKernel::Make(radius);
  std::vector<py::ssize_t> shape(in.shape(), in.shape() + ndim);
  FloatArray out = NewArray(shape);
  const int C = ndim == 3 ? static_cast<int>(in.shape(2)) : 1;
  ConstImageView src(in.data(), static_cast<int>(in.shape(0)), static_cast<int>(in.shape(1)), C);
  ImageView dst{out.mutable_data(), src.height, src.width, C};
  {
    py::gil_scoped_release release;
    if (adjoint) DiskFilterAdjoint(src, kernel, dst, num_threads);
    else DiskFilter(src, kernel, dst, num_threads);
  }
  return out;
}

py::tuple SimulateSensors(const py::handle& alpha, const py::handle& fg, const py::handle& bg,
                          double rf, double rb, int num_threads) {
  FloatArray a = CheckedArray(alpha, "alpha", 2, {});
  const int H = static_cast<int>(a.shape(0)), W = static_cast<int>(a.shape(1));
  FloatArray f = CheckedArray(fg, "foreground", 3, {H, W});
  const int C = static_cast<int>(f.shape(2));
  CheckedArray(bg, "background", 3, {H, W, C});
  PyModel model({{0.0, 0.0, 1.0}, {0.0, rb, 1.0}, {rf, 0.0, 1.0}}, H, W, C, num_threads);
  model.SetScene(a, f, bg);
  py::list c = model.Composites();
  return py::make_tuple(c[0], c[1], c[2]);
}

}  // namespace

void RegisterCore(py::module_& m) {
  m.def("disk_kernel", [](double r) {
    const DiskKernel k = DiskKernel::Make(r);
    const py::ssize_t n = 2 * k.extent + 1;
    FloatArray out = NewArray({n, n});
    std::vector<float> dense = k.Dense();
    std::copy(dense.begin(), dense.end(), out.mutable_data());
    return out;
  }, py::arg("radius"), "The dense (2R+1)^2 anti-aliased disk kernel disk(r).");
  m.def("disk_filter", &Filter, py::arg("image"), py::arg("radius"), py::arg("adjoint") = false,
        py::arg("num_threads") = 0,
        "image (x) disk(radius) with edge extension, or its exact adjoint.");
  m.def("hot_loops_fuse_multiply_add", &HotLoopsFuseMultiplyAdd,
        "Whether the core's hot loops run their x86-64-v3 (AVX2, FMA) clone on this CPU.");
  m.def("three_sensor_rig", [](double rf, double rb, double pinhole_weight) {
    std::vector<SensorTuple> out;
    for (const Sensor& s : Rig::ThreeSensor(rf, rb, pinhole_weight).sensors)
      out.emplace_back(s.fg_radius, s.bg_radius, s.weight);
    return out;
  }, py::arg("rf"), py::arg("rb"), py::arg("pinhole_weight") = 0.25,
        "The paper's rig (Rig::ThreeSensor) as (fg_radius, bg_radius, weight) per sensor: pinhole, "
        "foreground-focused, background-focused.");
  m.def("psf_radius", &PsfRadius, py::arg("focal_mm"), py::arg("fnumber"), py::arg("pixel_um"),
        py::arg("focus_depth_m"), py::arg("object_depth_m"), "Eq. 2: circle-of-confusion radius in pixels.");
  m.def("camera_radii", [](double focal_mm, double pixel_um, double fg_depth_m, double bg_depth_m,
                           double lens_fnumber) {
    CameraSpec spec;
    spec.focal_mm = focal_mm;
    spec.pixel_um = pixel_um;
    spec.fg_depth_m = fg_depth_m;
    spec.bg_depth_m = bg_depth_m;
    spec.lens_fnumber = lens_fnumber;
    return py::make_tuple(spec.ForegroundRadius(), spec.BackgroundRadius());
  }, py::arg("focal_mm"), py::arg("pixel_um"), py::arg("fg_depth_m"), py::arg("bg_depth_m"),
     py::arg("lens_fnumber"), "(r_F, r_B) of the three-sensor camera.");
  m.def("simulate_sensors", &SimulateSensors, py::arg("alpha"), py::arg("foreground"),
        py::arg("background"), py::arg("rf"), py::arg("rb"), py::arg("num_threads") = 0);

  py::class_<PyModel>(m, "Model")
      .def(py::init<const std::vector<SensorTuple>&, int, int, int, int>(), py::arg("sensors"),
           py::arg("height"), py::arg("width"), py::arg("channels") = 3, py::arg("num_threads") = 0)
      .def("set_scene", &PyModel::SetScene, py::arg("alpha"), py::arg("foreground"), py::arg("background"))
      .def("composites", &PyModel::Composites)
      .def("residuals", &PyModel::Residuals, py::arg("images"))
      .def("gradient", &PyModel::Gradient, py::arg("images"))
      .def("jacobian_times", &PyModel::JacobianTimes, py::arg("d_alpha"), py::arg("d_foreground"),
           py::arg("d_background"))
      .def("jacobian_transpose_times", &PyModel::JacobianTransposeTimes, py::arg("y"))
      .def("normal_times", &PyModel::NormalTimes, py::arg("d_alpha"), py::arg("d_foreground"),
           py::arg("d_background"));
}

}  // namespace dm::py_bind
