// Options and results of the matting solver.
#pragma once

#include <functional>
#include <map>
#include <string>
#include <vector>

namespace dm {

// Weights of the regularisation rows (paper §7.2 and beyond).  Each row is
// multiplied by its weight, so its squared share of the cost scales with the
// weight squared; the data rows carry weight 1 (pinhole: pinhole_weight).
// 0 turns a term off.
struct RegularizationWeights {
  double alpha_coherence = 0.001;      // d alpha / dx, dy (relaxed at pinhole edges)
  double foreground_coherence = 0.001; // d F / dx, dy (x10 where |grad alpha| is large)
  double background_coherence = 0.001; // d B / dx, dy
  double discrimination = 0.001;       // alpha - alpha^2
  double background_frequency = 0.0;   // d B - d G, G = I_B - I_F (x) disk(r_F)
  double matting_laplacian = 0.0;      // 1/2 w^2 alpha^T L alpha, L of Levin et al. 2008 on I_P
  double laplacian_epsilon = 1e-7;     // window covariance regulariser of that L
  double laplacian_textured = 1.0;     // share of that weight kept in windows where the background shows
                                       // texture (BackgroundTexture; 1: the same weight everywhere)
  double edge_scale = 0.05;            // |grad I_P| at which alpha coherence is halved
  double alpha_edge = 0.1;             // |grad alpha| above which F coherence is x10
};

enum class InitialEstimate {
  kNeutral,   // F painted outward, B from the background-focused sensor, alpha = 1/2
  kDefocus,   // as kNeutral, alpha from I_P - I_F = (1 - alpha)(B - B (x) g) where B has texture
  kEstimate,  // paper §3: as kNeutral, then alpha from the pinhole compositing equation and
              // B corrected for the blurred foreground (3 rounds)
  kNoise,     // alpha, F and B in the unknown region seeded with uniform noise (Fig. 11)
};

enum class SolverPath {
  kAuto,        // measured choice per problem (see SolveOptions::ceres_max_radius)
  kMatrixFree,  // Levenberg-Marquardt on J v and J^T w products (any radius, bounded memory)
  kCeres,       // explicit residual blocks with analytic Jacobian blocks in Ceres
  kProjectedGradient,  // the paper's §7.1: projected gradient, step doubling / halving (matrix-free)
};

struct SolveOptions {
  SolverPath path = SolverPath::kAuto;  // which minimiser runs each level
  std::string ceres_linear_solver = "cgnr";  // "cgnr" (block-Jacobi CG) or "sparse_normal_cholesky"
  bool ceres_dogleg = false;           // dogleg instead of LM (needs sparse_normal_cholesky)
  double ceres_max_radius = 0.0;       // kAuto uses Ceres only up to this blur (0: never, measured slower)
  double ceres_memory_limit_mb = 1500; // ... and only while its Jacobian fits in this many MB
  double alpha_step_weight = 3.0;      // beta_alpha: alpha's share of a projected-gradient step (paper: 3)
  double pinhole_weight = 1.0;         // beta_P: residual weight of the pinhole rows (paper: 1/4)
  double pinhole_bg_radius = 0.0;      // blur of the background in the pinhole image (a real f/12 lens)
  RegularizationWeights regularization;  // weights of the regularisation rows (RegularizationWeights)
  InitialEstimate initial = InitialEstimate::kDefocus;  // measured best: BENCHMARKS.md
  bool paint_untextured = false;       // kDefocus: alpha where B shows no texture painted in from its
                                       // surroundings (known and textured pixels) instead of 1/2, unless
                                       // the caller gives that start (untextured_alpha)
  int seed = 0;                        // for InitialEstimate::kNoise
  int max_iterations = 60;             // outer Levenberg-Marquardt iterations per level
  int max_cg_iterations = 100;         // inner preconditioned CG iterations
  double cg_tolerance = 1e-3;          // relative residual at which CG stops
  bool block_preconditioner = true;    // CG preconditioner: each pixel's (1 + 2C) block; false: scalar Jacobi
  bool adaptive_cg = false;            // loosen it while far from the minimum (inexact Newton)
  bool log_iterations = false;         // one line per LM step (cost, damping, CG, step), to `log`
  std::function<void(const std::string&)> log;  // receives each log line (no newline); empty: stderr
  double function_tolerance = 1e-3;    // stop when 3 accepted steps in a row lower the cost by less (0.1%)
  double step_tolerance = 1e-6;        // stop when the largest change of a variable is below
  double alpha_tolerance = 3e-4;       // stop when a step moves alpha by less on average over the free pixels
  double coarse_tolerance_scale = 4.0; // alpha_tolerance grows by this factor per coarser level
  double initial_damping = 1e-3;       // LM damping, relative to the block diagonal
  int backtracking_steps = 0;          // a failed step is halved up to this often before the damping grows
  double bound_margin = 0.0;           // a variable this close to a bound, pushed towards it, is held for the step
  double damping_floor = 0.0;          // D >= this share of the mean diagonal of alpha / F / B
  int levels = 3;                      // coarse-to-fine levels (1 = the full size only)
  bool start_at_every_level = false;   // a given start seeds every level (averaged down), not only the full size
  int min_level_size = 48;             // no level smaller than this (pixels, shorter side)
  int num_threads = 0;                 // <= 0: all cores; more than the cores: the cores
  double memory_limit_bytes = 0;       // refuse a solve estimated to need more (0: what the process may
                                       // still allocate; see solver/memory.h)

  // Throws std::invalid_argument for out-of-range values.
  void Check() const;
};

// Sends one line (without its newline) to options.log, or to stderr when
// that is empty.  printf-style.
void LogLine(const SolveOptions& options, const char* format, ...);

// Named sets of defaults, so that every front end (`pull`, `video`,
// `defocusmatte-cli solve`) selects the same options by name.
enum class SolvePreset {
  kModel,   // SolveOptions{}: tuned on the filter model's own exact data, where a prior only costs accuracy
  kCamera,  // images from a real (or ray-traced) camera: see PresetOptions
};

// The options of `preset`.  kCamera changes from the defaults: the matting
// Laplacian prior (0.3, a tenth of its weight where the background shows
// texture; chosen on the tuning split: docs/tuning_history.md) and
// discrimination (0.03) absorb sensor noise and the mismatch between a real
// lens and Eq. 5; a failed step is halved up to 3 times before the damping grows, and a
// variable within 0.01 of a bound, pushed towards it, is held for the step.
// The pinhole's own background blur is the caller's (it depends on the lens).
SolveOptions PresetOptions(SolvePreset preset);

// Cost of every term (1/2 sum of squared rows) at one point.
using TermCosts = std::map<std::string, double>;

struct SolveSummary {
  int iterations = 0;                   // accepted + rejected LM steps, all levels
  int cg_iterations = 0;                // total inner iterations
  std::string termination;              // why the last level stopped
  TermCosts initial_costs, final_costs; // at the start and end of the finest level
  std::map<std::string, double> seconds;  // per stage
  std::vector<double> cost_history;     // total cost after each accepted step (finest level)
  std::vector<std::string> level_paths; // "matrix_free" or "ceres" per level, finest first
};

}  // namespace dm
