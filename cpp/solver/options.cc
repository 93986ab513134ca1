#include "solver/options.h"

#include <cmath>
#include <cstdarg>
#include <cstdio>

#include "core/check.h"

namespace dm {

void SolveOptions::Check() const {
  auto finite_nonneg = [](double v) { return std::isfinite(v) && v >= 0; };
  DM_CHECK(finite_nonneg(pinhole_weight), "pinhole_weight must be >= 0");
  DM_CHECK(std::isfinite(alpha_step_weight) && alpha_step_weight > 0, "alpha_step_weight must be > 0");
  DM_CHECK(finite_nonneg(pinhole_bg_radius) && pinhole_bg_radius <= 1024, "pinhole_bg_radius must be in [0, 1024]");
  const RegularizationWeights& r = regularization;
  for (double w : {r.alpha_coherence, r.foreground_coherence, r.background_coherence,
                   r.discrimination, r.background_frequency, r.matting_laplacian})
    DM_CHECK(finite_nonneg(w), "regularisation weights must be finite and >= 0");
  DM_CHECK(std::isfinite(r.laplacian_epsilon) && r.laplacian_epsilon > 0, "laplacian_epsilon must be > 0");
  DM_CHECK(std::isfinite(r.laplacian_textured) && r.laplacian_textured >= 0 && r.laplacian_textured <= 1,
           "laplacian_textured must lie in [0, 1]");
  DM_CHECK(std::isfinite(r.edge_scale) && r.edge_scale > 0, "edge_scale must be > 0");
  DM_CHECK(finite_nonneg(r.alpha_edge), "alpha_edge must be >= 0");
  DM_CHECK(max_iterations >= 0 && max_iterations <= 100000, "max_iterations out of range");
  DM_CHECK(max_cg_iterations >= 1 && max_cg_iterations <= 10000, "max_cg_iterations out of range");
  DM_CHECK(std::isfinite(cg_tolerance) && cg_tolerance > 0 && cg_tolerance < 1, "cg_tolerance must be in (0, 1)");
  DM_CHECK(finite_nonneg(function_tolerance), "function_tolerance must be >= 0");
  DM_CHECK(finite_nonneg(step_tolerance), "step_tolerance must be >= 0");
  DM_CHECK(finite_nonneg(alpha_tolerance), "alpha_tolerance must be >= 0");
  DM_CHECK(backtracking_steps >= 0 && backtracking_steps <= 30, "backtracking_steps must lie in [0, 30]");
  DM_CHECK(std::isfinite(bound_margin) && bound_margin >= 0 && bound_margin < 0.5, "bound_margin must lie in [0, 0.5)");
  DM_CHECK(std::isfinite(coarse_tolerance_scale) && coarse_tolerance_scale >= 1 && coarse_tolerance_scale <= 100,
           "coarse_tolerance_scale must be in [1, 100]");
  DM_CHECK(std::isfinite(initial_damping) && initial_damping > 0, "initial_damping must be > 0");
  DM_CHECK(std::isfinite(damping_floor) && damping_floor >= 0, "damping_floor must be >= 0");
  DM_CHECK(ceres_linear_solver == "cgnr" || ceres_linear_solver == "sparse_normal_cholesky",
           "ceres_linear_solver must be 'cgnr' or 'sparse_normal_cholesky'");
  DM_CHECK(!ceres_dogleg || ceres_linear_solver == "sparse_normal_cholesky",
           "dogleg needs an exact factorisation: use ceres_linear_solver = 'sparse_normal_cholesky'");
  DM_CHECK(std::isfinite(ceres_max_radius) && ceres_max_radius >= 0, "ceres_max_radius must be >= 0");
  DM_CHECK(std::isfinite(ceres_memory_limit_mb) && ceres_memory_limit_mb > 0, "ceres_memory_limit_mb must be > 0");
  DM_CHECK(levels >= 1 && levels <= 8, "levels must be in [1, 8]");
  DM_CHECK(min_level_size >= 8, "min_level_size must be >= 8");
  DM_CHECK(finite_nonneg(memory_limit_bytes), "memory_limit_bytes must be >= 0 (0: the available memory)");
}

void LogLine(const SolveOptions& options, const char* format, ...) {
  char line[1024];
  va_list args;
  va_start(args, format);
  std::vsnprintf(line, sizeof line, format, args);
  va_end(args);
  if (options.log)
    options.log(line);
  else
    std::fprintf(stderr, "%s\n", line);
}

SolveOptions PresetOptions(SolvePreset preset) {
  SolveOptions options;
  if (preset == SolvePreset::kCamera) {
    options.regularization.matting_laplacian = 0.3;
    options.regularization.laplacian_textured = 0.1;
    options.regularization.discrimination = 0.03;
    options.backtracking_steps = 3;
    options.bound_margin = 0.01;
  }
  return options;
}

}  // namespace dm
