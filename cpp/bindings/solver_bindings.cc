// Bindings of cpp/solver: options, the solve and its summary.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "bindings/arrays.h"
#include "solver/options.h"
#include "solver/problem.h"

namespace dm::py_bind {

namespace {

using TrimapArray = py::array_t<uint8_t, py::array::c_style>;

py::dict Solve(const py::handle& pinhole, const py::handle& foreground, const py::handle& background,
               const py::handle& trimap, double rf, double rb, const SolveOptions& options,
               const py::object& initial) {
  FloatArray p = CheckedArray(pinhole, "pinhole", 3, {});
  const py::ssize_t H = p.shape(0), W = p.shape(1), C = p.shape(2);
  FloatArray f = CheckedArray(foreground, "foreground", 3, {H, W, C});
  FloatArray b = CheckedArray(background, "background", 3, {H, W, C});
  if (!py::isinstance<py::array>(trimap)) throw py::value_error("trimap must be a numpy array");
  py::array t_any = py::reinterpret_borrow<py::array>(trimap);
  if (!t_any.dtype().is(py::dtype::of<uint8_t>())) throw py::value_error("trimap must be uint8");
  if (t_any.ndim() != 2 || t_any.shape(0) != H || t_any.shape(1) != W)
    throw py::value_error("trimap must be H x W like the images");
  TrimapArray t = TrimapArray::ensure(t_any);
  FloatArray ia, ifg, ibg;
  const bool has_initial = !initial.is_none();
  if (has_initial) {
    py::sequence start = initial.cast<py::sequence>();
    if (py::len(start) != 3) throw py::value_error("initial must be (alpha, foreground, background)");
    ia = CheckedArray(start[0], "initial alpha", 2, {H, W});
    ifg = CheckedArray(start[1], "initial foreground", 3, {H, W, C});
    ibg = CheckedArray(start[2], "initial background", 3, {H, W, C});
  }
  MattingResult result;
  {
    py::gil_scoped_release release;
    MattingInput input = ThreeSensorInput(p.data(), f.data(), b.data(), t.data(), static_cast<int>(H),
                                          static_cast<int>(W), static_cast<int>(C), rf, rb, options);
    if (has_initial) {
      input.initial_alpha = ia.data();
      input.initial_fg = ifg.data();
      input.initial_bg = ibg.data();
    }
    result = SolveMatte(input, options);
  }
  FloatArray alpha = NewArray({H, W}), fg = NewArray({H, W, C}), bg = NewArray({H, W, C});
  std::copy(result.alpha.begin(), result.alpha.end(), alpha.mutable_data());
  std::copy(result.fg.begin(), result.fg.end(), fg.mutable_data());
  std::copy(result.bg.begin(), result.bg.end(), bg.mutable_data());
  const SolveSummary& s = result.summary;
  py::dict summary;
  summary["iterations"] = s.iterations;
  summary["cg_iterations"] = s.cg_iterations;
  summary["termination"] = s.termination;
  summary["initial_costs"] = s.initial_costs;
  summary["final_costs"] = s.final_costs;
  summary["seconds"] = s.seconds;
  summary["cost_history"] = s.cost_history;
  py::dict out;
  out["alpha"] = alpha;
  out["foreground"] = fg;
  out["background"] = bg;
  out["summary"] = summary;
  return out;
}

}  // namespace

void RegisterSolver(py::module_& m) {
  py::class_<RegularizationWeights>(m, "RegularizationWeights")
      .def(py::init<>())
      .def_readwrite("alpha_coherence", &RegularizationWeights::alpha_coherence)
      .def_readwrite("foreground_coherence", &RegularizationWeights::foreground_coherence)
      .def_readwrite("background_coherence", &RegularizationWeights::background_coherence)
      .def_readwrite("discrimination", &RegularizationWeights::discrimination)
      .def_readwrite("background_frequency", &RegularizationWeights::background_frequency)
      .def_readwrite("edge_scale", &RegularizationWeights::edge_scale)
      .def_readwrite("alpha_edge", &RegularizationWeights::alpha_edge);
  py::enum_<InitialEstimate>(m, "InitialEstimate")
      .value("neutral", InitialEstimate::kNeutral)
      .value("defocus", InitialEstimate::kDefocus)
      .value("estimate", InitialEstimate::kEstimate)
      .value("noise", InitialEstimate::kNoise);
  py::class_<SolveOptions>(m, "SolveOptions")
      .def(py::init<>())
      .def_readwrite("pinhole_weight", &SolveOptions::pinhole_weight)
      .def_readwrite("regularization", &SolveOptions::regularization)
      .def_readwrite("initial", &SolveOptions::initial)
      .def_readwrite("seed", &SolveOptions::seed)
      .def_readwrite("max_iterations", &SolveOptions::max_iterations)
      .def_readwrite("max_cg_iterations", &SolveOptions::max_cg_iterations)
      .def_readwrite("cg_tolerance", &SolveOptions::cg_tolerance)
      .def_readwrite("function_tolerance", &SolveOptions::function_tolerance)
      .def_readwrite("step_tolerance", &SolveOptions::step_tolerance)
      .def_readwrite("initial_damping", &SolveOptions::initial_damping)
      .def_readwrite("damping_floor", &SolveOptions::damping_floor)
      .def_readwrite("levels", &SolveOptions::levels)
      .def_readwrite("min_level_size", &SolveOptions::min_level_size)
      .def_readwrite("num_threads", &SolveOptions::num_threads)
      .def("check", &SolveOptions::Check);
  m.def("solve", &Solve, py::arg("pinhole"), py::arg("foreground"), py::arg("background"),
        py::arg("trimap"), py::arg("rf"), py::arg("rb"), py::arg("options"),
        py::arg("initial") = py::none());
}

}  // namespace dm::py_bind
