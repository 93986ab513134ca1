// Bindings of cpp/solver: options, the solve and its summary.
#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <functional>
#include <optional>

#include "bindings/arrays.h"
#include "bindings/option_docs.h"
#include "solver/ceres_path.h"
#include "solver/confidence.h"
#include "solver/levenberg_marquardt.h"
#include "solver/memory.h"
#include "solver/initial.h"
#include "solver/interrupt.h"
#include "solver/options.h"
#include "solver/problem.h"

namespace dm::py_bind {

namespace {

using TrimapArray = py::array_t<uint8_t, py::array::c_style>;

// Whether the calling thread is Python's main thread, the only one that runs
// signal handlers.  Needs the GIL.
bool OnMainThread() {
  const auto main = py::module_::import("threading").attr("main_thread")().attr("ident");
  return main.cast<unsigned long>() == PyThread_get_thread_ident();
}

// Runs `solve` with the GIL released.  On the main thread the solver polls
// the Python signal handlers (PyErr_CheckSignals, with the GIL re-acquired);
// when one raises (KeyboardInterrupt for Ctrl-C) the solve stops and that
// Python exception is raised here.  A handler that does not raise lets the
// solve go on.
void SolveWithoutGil(const std::function<void()>& solve) {
  std::optional<py::error_already_set> raised;  // destroyed with the GIL held
  std::function<bool()> poll;
  if (OnMainThread())
    poll = [&raised] {
      py::gil_scoped_acquire gil;
      if (PyErr_CheckSignals() == 0) return false;
      raised.emplace();  // takes the pending Python error
      return true;
    };
  {
    py::gil_scoped_release release;
    ScopedInterruptPoll scoped(poll);
    try {
      solve();
    } catch (const Interrupted&) {
      if (!raised) throw;  // RequestInterrupt(): _core.Interrupted
    }
  }
  if (raised) throw std::move(*raised);
}

// The three sensors' pixel weights (pinhole, foreground-focused,
// background-focused), each None or H x W; MattingInput::Check checks the values.
struct PixelWeights {
  std::vector<FloatArray> arrays = std::vector<FloatArray>(3);
  std::vector<bool> given = std::vector<bool>(3, false);
  void Bind(MattingInput* input) const {
    input->pixel_weights.clear();
    if (given[0] || given[1] || given[2])
      for (int k = 0; k < 3; ++k) input->pixel_weights.push_back(given[k] ? arrays[k].data() : nullptr);
  }
};

PixelWeights ReadPixelWeights(const py::object& pixel_weights, py::ssize_t H, py::ssize_t W) {
  PixelWeights out;
  if (pixel_weights.is_none()) return out;
  py::sequence given = pixel_weights.cast<py::sequence>();
  if (py::len(given) != 3) throw py::value_error("pixel_weights must be (pinhole, foreground, background) weights");
  static const char* names[3] = {"pinhole pixel weights", "foreground pixel weights", "background pixel weights"};
  for (int k = 0; k < 3; ++k)
    if (!given[k].is_none()) {
      out.arrays[k] = CheckedArray(given[k], names[k], 2, {H, W});
      out.given[k] = true;
    }
  return out;
}

py::dict Solve(const py::handle& pinhole, const py::handle& foreground, const py::handle& background,
               const py::handle& trimap, double rf, double rb, const SolveOptions& options,
               const py::object& initial, const py::object& untextured_alpha,
               const py::object& pixel_weights) {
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
  FloatArray ua;
  if (!untextured_alpha.is_none()) ua = CheckedArray(untextured_alpha, "untextured alpha", 2, {H, W});
  const PixelWeights weights = ReadPixelWeights(pixel_weights, H, W);
  MattingResult result;
  SolveWithoutGil([&] {
    MattingInput input = ThreeSensorInput(p.data(), f.data(), b.data(), t.data(), static_cast<int>(H),
                                          static_cast<int>(W), static_cast<int>(C), rf, rb, options);
    if (has_initial) {
      input.initial_alpha = ia.data();
      input.initial_fg = ifg.data();
      input.initial_bg = ibg.data();
    }
    if (!untextured_alpha.is_none()) input.untextured_alpha = ua.data();
    weights.Bind(&input);
    result = SolveMatte(input, options);
  });
  FloatArray alpha = NewArray({H, W}), fg = NewArray({H, W, C}), bg = NewArray({H, W, C});
  std::copy(result.alpha.begin(), result.alpha.end(), alpha.mutable_data());
  std::copy(result.fg.begin(), result.fg.end(), fg.mutable_data());
  std::copy(result.bg.begin(), result.bg.end(), bg.mutable_data());
  FloatArray sigma = NewArray({H, W});
  std::copy(result.alpha_sigma.begin(), result.alpha_sigma.end(), sigma.mutable_data());
  const SolveSummary& s = result.summary;
  py::dict summary;
  summary["iterations"] = s.iterations;
  summary["cg_iterations"] = s.cg_iterations;
  summary["termination"] = s.termination;
  summary["initial_costs"] = s.initial_costs;
  summary["final_costs"] = s.final_costs;
  summary["seconds"] = s.seconds;
  summary["cost_history"] = s.cost_history;
  summary["level_paths"] = s.level_paths;
  py::dict out;
  out["alpha"] = alpha;
  out["foreground"] = fg;
  out["background"] = bg;
  out["alpha_sigma"] = sigma;
  out["noise_variance"] = result.noise_variance;
  out["summary"] = summary;
  return out;
}

// The problem of a check binding: the three images, the trimap and a point
// (alpha, F, B) whose free entries the unknowns take (known ones keep what the
// trimap fixes).  Owns the arrays the input points into.
struct CheckProblem {
  FloatArray p, f, b;
  TrimapArray t;
  MattingInput input;
  Unknowns u;
  py::ssize_t H = 0, W = 0, C = 0;
};

CheckProblem MakeCheckProblem(const py::handle& pinhole, const py::handle& foreground,
                              const py::handle& background, const py::handle& trimap, double rf,
                              double rb, const SolveOptions& options, const py::handle& alpha,
                              const py::handle& fg, const py::handle& bg) {
  CheckProblem out;
  out.p = CheckedArray(pinhole, "pinhole", 3, {});
  const py::ssize_t H = out.p.shape(0), W = out.p.shape(1), C = out.p.shape(2);
  out.H = H, out.W = W, out.C = C;
  out.f = CheckedArray(foreground, "foreground", 3, {H, W, C});
  out.b = CheckedArray(background, "background", 3, {H, W, C});
  FloatArray a0 = CheckedArray(alpha, "alpha", 2, {H, W});
  FloatArray f0 = CheckedArray(fg, "F", 3, {H, W, C});
  FloatArray b0 = CheckedArray(bg, "B", 3, {H, W, C});
  py::array t_any = py::reinterpret_borrow<py::array>(trimap);
  if (!t_any.dtype().is(py::dtype::of<uint8_t>()) || t_any.ndim() != 2 || t_any.shape(0) != H ||
      t_any.shape(1) != W)
    throw py::value_error("trimap must be uint8 H x W");
  out.t = TrimapArray::ensure(t_any);
  options.Check();
  out.input = ThreeSensorInput(out.p.data(), out.f.data(), out.b.data(), out.t.data(), static_cast<int>(H),
                               static_cast<int>(W), static_cast<int>(C), rf, rb, options);
  out.input.Check();
  out.u = InitialUnknowns(out.input, options);
  const size_t n = out.u.layout.pixels();
  const float* given[3] = {a0.data(), f0.data(), b0.data()};
  const size_t offsets[3] = {0, n, n * (1 + C)}, sizes[3] = {n, n * C, n * C};
  for (int plane = 0; plane < 3; ++plane)
    for (size_t k = 0; k < sizes[plane]; ++k)
      if (out.u.free[offsets[plane] + k]) out.u.values[offsets[plane] + k] = given[plane][k];
  return out;
}

// A vector in the layout of the unknowns as (alpha H x W, F H x W x C, B H x W x C).
template <typename T>
py::tuple SplitPlanes(const std::vector<T>& v, py::ssize_t H, py::ssize_t W, py::ssize_t C) {
  const size_t n = static_cast<size_t>(H * W);
  FloatArray ga = NewArray({H, W}), gf = NewArray({H, W, C}), gb = NewArray({H, W, C});
  for (size_t i = 0; i < n; ++i) ga.mutable_data()[i] = static_cast<float>(v[i]);
  for (size_t i = 0; i < n * C; ++i) {
    gf.mutable_data()[i] = static_cast<float>(v[n + i]);
    gb.mutable_data()[i] = static_cast<float>(v[n * (1 + C) + i]);
  }
  return py::make_tuple(ga, gf, gb);
}

// The Ceres problem at a given point (alpha, F, B), for testing its Jacobian
// blocks: (cost, g_alpha, g_fg, g_bg, worst GradientChecker relative error).
py::tuple CeresCheck(const py::handle& pinhole, const py::handle& foreground, const py::handle& background,
                     const py::handle& trimap, double rf, double rb, const SolveOptions& options,
                     const py::handle& alpha, const py::handle& fg, const py::handle& bg, int max_blocks) {
  CheckProblem problem = MakeCheckProblem(pinhole, foreground, background, trimap, rf, rb, options,
                                          alpha, fg, bg);
  std::vector<double> g;
  double cost, worst;
  {
    py::gil_scoped_release release;
    cost = CeresCostAndGradient(problem.input, options, problem.u, &g);
    worst = CheckCeresJacobians(problem.input, options, problem.u, max_blocks);
  }
  py::tuple planes = SplitPlanes(g, problem.H, problem.W, problem.C);
  return py::make_tuple(cost, planes[0], planes[1], planes[2], worst);
}

// The matrix-free objective at a given point: (cost, (g_alpha, g_fg, g_bg),
// (J^T J d)_alpha, _fg, _bg) for a direction d = (d_alpha, d_fg, d_bg), and
// the regularisation's share of the preconditioner's diagonal per entry).
py::tuple MatrixFreeCheck(const py::handle& pinhole, const py::handle& foreground, const py::handle& background,
                          const py::handle& trimap, double rf, double rb, const SolveOptions& options,
                          const py::handle& alpha, const py::handle& fg, const py::handle& bg,
                          const py::sequence& direction, const py::object& pixel_weights) {
  CheckProblem problem = MakeCheckProblem(pinhole, foreground, background, trimap, rf, rb, options,
                                          alpha, fg, bg);
  const PixelWeights weights = ReadPixelWeights(pixel_weights, problem.H, problem.W);
  weights.Bind(&problem.input);
  problem.input.Check();
  if (py::len(direction) != 3) throw py::value_error("direction must be (alpha, foreground, background)");
  const py::ssize_t H = problem.H, W = problem.W, C = problem.C;
  FloatArray da = CheckedArray(direction[0], "direction alpha", 2, {H, W});
  FloatArray df = CheckedArray(direction[1], "direction foreground", 3, {H, W, C});
  FloatArray db = CheckedArray(direction[2], "direction background", 3, {H, W, C});
  std::vector<float> d;
  d.insert(d.end(), da.data(), da.data() + H * W);
  d.insert(d.end(), df.data(), df.data() + H * W * C);
  d.insert(d.end(), db.data(), db.data() + H * W * C);
  ObjectiveProbe probe;
  {
    py::gil_scoped_release release;
    probe = ProbeObjective(problem.input, options, problem.u, d);
  }
  return py::make_tuple(probe.cost, SplitPlanes(probe.gradient, H, W, C), SplitPlanes(probe.normal_times, H, W, C),
                        SplitPlanes(probe.regularization_diagonal, H, W, C));
}

// The per-pixel sigma of alpha at a given point: (sigma H x W, sigma_n^2).
py::tuple AlphaSigmaCheck(const py::handle& pinhole, const py::handle& foreground, const py::handle& background,
                          const py::handle& trimap, double rf, double rb, const SolveOptions& options,
                          const py::handle& alpha, const py::handle& fg, const py::handle& bg, double ridge,
                          double cap) {
  CheckProblem problem = MakeCheckProblem(pinhole, foreground, background, trimap, rf, rb, options,
                                          alpha, fg, bg);
  AlphaSigma sigma;
  {
    py::gil_scoped_release release;
    sigma = ComputeAlphaSigma(problem.input, options, problem.u, ridge, cap);
  }
  FloatArray out = NewArray({problem.H, problem.W});
  std::copy(sigma.sigma.begin(), sigma.sigma.end(), out.mutable_data());
  return py::make_tuple(out, sigma.noise_variance);
}

}  // namespace


// Strings name an enum's values too (options.path = "ceres", pycolmap's manner): a constructor from the
// name, and Python strings convert to the enum where an argument or field wants one.  A name it does
// not know is a ValueError that lists the names.
template <typename Enum>
void AcceptNames(py::enum_<Enum>& e, const std::string& what) {
  py::object type = e;
  e.def(py::init([type, what](const std::string& name) {
          const py::dict members = type.attr("__members__");
          if (members.contains(name)) return members[py::str(name)].template cast<Enum>();
          std::string names;
          for (const auto& item : members) names += (names.empty() ? "'" : ", '") + std::string(py::str(item.first)) + "'";
          throw py::value_error(what + " must be one of " + names + ", not '" + name + "'");
        }),
        py::arg("name"));
  py::implicitly_convertible<std::string, Enum>();
}

void RegisterSolver(py::module_& m) {
  py::register_exception<Interrupted>(m, "Interrupted", PyExc_KeyboardInterrupt);
  py::module_ testing = m.def_submodule("_testing", "Hooks for the tests; not part of the API.");
  testing.def("request_interrupt", &RequestInterrupt,
              "Sets the process-wide stop request (what a C++ SIGINT handler calls).");
  testing.def("clear_interrupt", &ClearInterrupt, "Clears it.");
  py::class_<RegularizationWeights>(m, "RegularizationWeights")
      .def(py::init<>())
      .def_readwrite("alpha_coherence", &RegularizationWeights::alpha_coherence, OptionDoc("RegularizationWeights", "alpha_coherence"))
      .def_readwrite("foreground_coherence", &RegularizationWeights::foreground_coherence, OptionDoc("RegularizationWeights", "foreground_coherence"))
      .def_readwrite("background_coherence", &RegularizationWeights::background_coherence, OptionDoc("RegularizationWeights", "background_coherence"))
      .def_readwrite("discrimination", &RegularizationWeights::discrimination, OptionDoc("RegularizationWeights", "discrimination"))
      .def_readwrite("background_frequency", &RegularizationWeights::background_frequency, OptionDoc("RegularizationWeights", "background_frequency"))
      .def_readwrite("matting_laplacian", &RegularizationWeights::matting_laplacian, OptionDoc("RegularizationWeights", "matting_laplacian"))
      .def_readwrite("laplacian_epsilon", &RegularizationWeights::laplacian_epsilon, OptionDoc("RegularizationWeights", "laplacian_epsilon"))
      .def_readwrite("laplacian_textured", &RegularizationWeights::laplacian_textured,
                     OptionDoc("RegularizationWeights", "laplacian_textured"))
      .def_readwrite("edge_scale", &RegularizationWeights::edge_scale, OptionDoc("RegularizationWeights", "edge_scale"))
      .def_readwrite("alpha_edge", &RegularizationWeights::alpha_edge, OptionDoc("RegularizationWeights", "alpha_edge"));
  py::enum_<InitialEstimate> initial(m, "InitialEstimate");
  initial.value("neutral", InitialEstimate::kNeutral)
      .value("defocus", InitialEstimate::kDefocus)
      .value("estimate", InitialEstimate::kEstimate)
      .value("noise", InitialEstimate::kNoise);
  AcceptNames(initial, "initial");
  py::enum_<SolverPath> path(m, "SolverPath");
  path.value("auto", SolverPath::kAuto)
      .value("matrix_free", SolverPath::kMatrixFree)
      .value("ceres", SolverPath::kCeres)
      .value("projected_gradient", SolverPath::kProjectedGradient);
  AcceptNames(path, "path");
  py::class_<SolveOptions>(m, "SolveOptions")
      .def(py::init<>())
      .def(py::init<const SolveOptions&>(), py::arg("other"), "A copy of `other`.")
      .def_readwrite("path", &SolveOptions::path, OptionDoc("SolveOptions", "path"))
      .def_readwrite("ceres_linear_solver", &SolveOptions::ceres_linear_solver, OptionDoc("SolveOptions", "ceres_linear_solver"))
      .def_readwrite("ceres_dogleg", &SolveOptions::ceres_dogleg, OptionDoc("SolveOptions", "ceres_dogleg"))
      .def_readwrite("ceres_max_radius", &SolveOptions::ceres_max_radius, OptionDoc("SolveOptions", "ceres_max_radius"))
      .def_readwrite("ceres_memory_limit_mb", &SolveOptions::ceres_memory_limit_mb, OptionDoc("SolveOptions", "ceres_memory_limit_mb"))
      .def_readwrite("pinhole_weight", &SolveOptions::pinhole_weight, OptionDoc("SolveOptions", "pinhole_weight"))
      .def_readwrite("pinhole_bg_radius", &SolveOptions::pinhole_bg_radius, OptionDoc("SolveOptions", "pinhole_bg_radius"))
      .def_readwrite("regularization", &SolveOptions::regularization, OptionDoc("SolveOptions", "regularization"))
      .def_readwrite("initial", &SolveOptions::initial, OptionDoc("SolveOptions", "initial"))
      .def_readwrite("seed", &SolveOptions::seed, OptionDoc("SolveOptions", "seed"))
      .def_readwrite("max_iterations", &SolveOptions::max_iterations, OptionDoc("SolveOptions", "max_iterations"))
      .def_readwrite("max_cg_iterations", &SolveOptions::max_cg_iterations, OptionDoc("SolveOptions", "max_cg_iterations"))
      .def_readwrite("cg_tolerance", &SolveOptions::cg_tolerance, OptionDoc("SolveOptions", "cg_tolerance"))
      .def_readwrite("adaptive_cg", &SolveOptions::adaptive_cg, OptionDoc("SolveOptions", "adaptive_cg"))
      .def_readwrite("log_iterations", &SolveOptions::log_iterations, OptionDoc("SolveOptions", "log_iterations"))
      .def_readwrite("log", &SolveOptions::log, "callable(line) for the log_iterations lines (None: stderr); "
                                                "called with the GIL held")
      .def_readwrite("block_preconditioner", &SolveOptions::block_preconditioner, OptionDoc("SolveOptions", "block_preconditioner"))
      .def_readwrite("alpha_step_weight", &SolveOptions::alpha_step_weight, OptionDoc("SolveOptions", "alpha_step_weight"))
      .def_readwrite("start_at_every_level", &SolveOptions::start_at_every_level, OptionDoc("SolveOptions", "start_at_every_level"))
      .def_readwrite("paint_untextured", &SolveOptions::paint_untextured, OptionDoc("SolveOptions", "paint_untextured"))
      .def_readwrite("alpha_tolerance", &SolveOptions::alpha_tolerance, OptionDoc("SolveOptions", "alpha_tolerance"))
      .def_readwrite("backtracking_steps", &SolveOptions::backtracking_steps, OptionDoc("SolveOptions", "backtracking_steps"))
      .def_readwrite("bound_margin", &SolveOptions::bound_margin, OptionDoc("SolveOptions", "bound_margin"))
      .def_readwrite("coarse_tolerance_scale", &SolveOptions::coarse_tolerance_scale, OptionDoc("SolveOptions", "coarse_tolerance_scale"))
      .def_readwrite("function_tolerance", &SolveOptions::function_tolerance, OptionDoc("SolveOptions", "function_tolerance"))
      .def_readwrite("step_tolerance", &SolveOptions::step_tolerance, OptionDoc("SolveOptions", "step_tolerance"))
      .def_readwrite("initial_damping", &SolveOptions::initial_damping, OptionDoc("SolveOptions", "initial_damping"))
      .def_readwrite("damping_floor", &SolveOptions::damping_floor, OptionDoc("SolveOptions", "damping_floor"))
      .def_readwrite("levels", &SolveOptions::levels, OptionDoc("SolveOptions", "levels"))
      .def_readwrite("min_level_size", &SolveOptions::min_level_size, OptionDoc("SolveOptions", "min_level_size"))
      .def_readwrite("num_threads", &SolveOptions::num_threads, OptionDoc("SolveOptions", "num_threads"))
      .def_readwrite("memory_limit_bytes", &SolveOptions::memory_limit_bytes, OptionDoc("SolveOptions", "memory_limit_bytes"))
      .def("check", &SolveOptions::Check);
  py::enum_<SolvePreset>(m, "SolvePreset")
      .value("model", SolvePreset::kModel)
      .value("camera", SolvePreset::kCamera);
  m.def("preset_options", &PresetOptions, py::arg("preset"),
        "The SolveOptions of a named preset (cpp/solver/options.h): 'model' is the defaults, 'camera' what "
        "`pull`, `video` and `defocusmatte-cli solve` use.");
  m.def("check_blur_radius", &CheckBlurRadius, py::arg("name"), py::arg("radius"), py::arg("height"),
        py::arg("width"),
        "ValueError unless `radius` is finite, >= 0 and at most a quarter of the shorter side "
        "(the solver's own rule).");
  m.def("estimate_solve_bytes", &EstimateSolveBytes, py::arg("height"), py::arg("width"), py::arg("channels"),
        py::arg("unknown_pixels"), py::arg("options"), py::arg("max_radius") = 0.0);
  m.def("available_memory_bytes", &AvailableMemoryBytes);
  m.def("check_solve_memory", &CheckSolveMemory, py::arg("height"), py::arg("width"), py::arg("channels"),
        py::arg("unknown_pixels"), py::arg("options"), py::arg("max_radius") = 0.0,
        "ValueError (one line, both figures in GB) when the solve's estimate exceeds the limit.");
  // the solver's internals, for comparison with defocusmatte.reference
  testing.def("ceres_check", &CeresCheck, py::arg("pinhole"), py::arg("foreground"), py::arg("background"),
        py::arg("trimap"), py::arg("rf"), py::arg("rb"), py::arg("options"), py::arg("alpha"),
        py::arg("fg"), py::arg("bg"), py::arg("max_blocks") = 50);
  testing.def("matrix_free_check", &MatrixFreeCheck, py::arg("pinhole"), py::arg("foreground"),
        py::arg("background"), py::arg("trimap"), py::arg("rf"), py::arg("rb"), py::arg("options"),
        py::arg("alpha"), py::arg("fg"), py::arg("bg"), py::arg("direction"),
        py::arg("pixel_weights") = py::none());
  testing.def("bounded_sigma", &BoundedSigma, py::arg("alpha"), py::arg("sigma"),
              "The standard deviation of N(alpha, sigma^2) truncated to [0, 1] (solver/confidence.h).");
  testing.def("alpha_sigma_check", &AlphaSigmaCheck, py::arg("pinhole"), py::arg("foreground"),
        py::arg("background"), py::arg("trimap"), py::arg("rf"), py::arg("rb"), py::arg("options"),
        py::arg("alpha"), py::arg("fg"), py::arg("bg"), py::arg("ridge") = kAlphaSigmaRidge,
        py::arg("cap") = kAlphaSigmaCap);
  m.def("solve", &Solve, py::arg("pinhole"), py::arg("foreground"), py::arg("background"),
        py::arg("trimap"), py::arg("rf"), py::arg("rb"), py::arg("options"),
        py::arg("initial") = py::none(), py::arg("untextured_alpha") = py::none(),
        py::arg("pixel_weights") = py::none());
}

}  // namespace dm::py_bind
