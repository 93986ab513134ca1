#include "solver/levenberg_marquardt.h"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <chrono>
#include <cstdio>

#include "core/check.h"
#include "core/parallel.h"
#include "solver/interrupt.h"
#include "solver/objective.h"

namespace dm {
namespace {


constexpr int kLanes = 8;         // pixels per group of the preconditioner (one AVX register)
constexpr int kMaxBlock = 1 + 2 * 16;  // 16 channels at most (MattingInput::Check)

// z = M r for one group of kLanes pixels: `blk` holds the upper triangle of
// each pixel's block entry by entry, the lanes innermost; rv / zv are
// [variable][lane].  Returns r . z over the group.
DM_MULTIVERSION float ApplyGroup(const float* blk, int K, const float (*rv)[kLanes], float (*zv)[kLanes]) {
  for (int k = 0; k < K; ++k)
    for (int l = 0; l < kLanes; ++l) zv[k][l] = 0.0f;
  for (int a = 0, t = 0; a < K; ++a) {
    for (int l = 0; l < kLanes; ++l) zv[a][l] += blk[t * kLanes + l] * rv[a][l];
    ++t;
    for (int b = a + 1; b < K; ++b, ++t)
      for (int l = 0; l < kLanes; ++l) {
        zv[a][l] += blk[t * kLanes + l] * rv[b][l];
        zv[b][l] += blk[t * kLanes + l] * rv[a][l];
      }
  }
  float dot[kLanes] = {};
  for (int k = 0; k < K; ++k)
    for (int l = 0; l < kLanes; ++l) dot[l] += zv[k][l] * rv[k][l];
  float sum = 0.0f;
  for (int l = 0; l < kLanes; ++l) sum += dot[l];
  return sum;
}

// The block-Jacobi preconditioner: for each pixel with an active variable, the
// inverse of its block restricted to the active variables (inactive rows and
// columns zero), its upper triangle stored for groups of kLanes pixels.
class BlockPreconditioner {
 public:
  // `scalar`: keep only each block's diagonal (plain Jacobi, every variable alone).
  void Build(const UnknownLayout& L, const std::vector<uint8_t>& active, double mu,
             const std::vector<float>& diag, const std::vector<float>& blocks, bool scalar, int threads) {
    layout_ = L;
    threads_ = threads;
    const int K = L.block_size(), T = K * (K + 1) / 2;
    pixels_.clear();
    for (size_t i = 0; i < L.pixels(); ++i) {
      bool any = false;
      for (int k = 0; k < K && !any; ++k) any = active[L.block_var(i, k)];
      if (any) pixels_.push_back(static_cast<unsigned>(i));
    }
    const long long m = static_cast<long long>(pixels_.size());
    const long long groups = (m + kLanes - 1) / kLanes;
    inverse_.assign(static_cast<size_t>(groups) * T * kLanes, 0.0f);
    using Block = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxBlock, kMaxBlock>;
#pragma omp parallel for num_threads(threads) schedule(static)
    for (long long j = 0; j < m; ++j) {
      const size_t i = pixels_[j];
      const float* blk = blocks.data() + i * K * K;
      Block a(K, K);
      for (int r = 0; r < K; ++r) {
        const bool ar = active[L.block_var(i, r)];
        for (int c = 0; c < K; ++c) {
          const bool ac = active[L.block_var(i, c)];
          a(r, c) = (ar && ac && (r == c || !scalar)) ? blk[r * K + c] : (r == c ? 1.0 : 0.0);
        }
        if (ar) a(r, r) += mu * diag[L.block_var(i, r)] + 1e-9;
      }
      const Block inv = Eigen::LDLT<Block>(a).solve(Block::Identity(K, K));
      float* out = inverse_.data() + (j / kLanes) * T * kLanes + j % kLanes;
      for (int r = 0, t = 0; r < K; ++r)
        for (int c = r; c < K; ++c, ++t) {
          const bool keep = active[L.block_var(i, r)] && active[L.block_var(i, c)];
          out[t * kLanes] = keep && std::isfinite(inv(r, c)) ? static_cast<float>(inv(r, c)) : 0.0f;
        }
    }
  }

  // z = M r on the preconditioned pixels (z is left as is elsewhere, where
  // it must already be zero); returns r . z.
  double Apply(const std::vector<float>& r, std::vector<float>* z) const {
    const int K = layout_.block_size(), T = K * (K + 1) / 2, C = layout_.channels;
    const size_t n = layout_.pixels();
    const long long m = static_cast<long long>(pixels_.size());
    const long long groups = (m + kLanes - 1) / kLanes;
    const float* rp = r.data();
    float* zp = z->data();
    double rz = 0.0;
#pragma omp parallel for num_threads(threads_) schedule(static) reduction(+ : rz)
    for (long long g = 0; g < groups; ++g) {
      float rv[kMaxBlock][kLanes], zv[kMaxBlock][kLanes];
      const int lanes = static_cast<int>(std::min<long long>(kLanes, m - g * kLanes));
      for (int l = 0; l < kLanes; ++l) {
        if (l >= lanes) {
          for (int k = 0; k < K; ++k) rv[k][l] = 0.0f;
          continue;
        }
        const size_t i = pixels_[g * kLanes + l];
        rv[0][l] = rp[i];
        for (int c = 0; c < C; ++c) {
          rv[1 + c][l] = rp[n + i * C + c];
          rv[1 + C + c][l] = rp[n * (1 + C) + i * C + c];
        }
      }
      rz += ApplyGroup(inverse_.data() + g * T * kLanes, K, rv, zv);
      for (int l = 0; l < lanes; ++l) {
        const size_t i = pixels_[g * kLanes + l];
        zp[i] = zv[0][l];
        for (int c = 0; c < C; ++c) {
          zp[n + i * C + c] = zv[1 + c][l];
          zp[n * (1 + C) + i * C + c] = zv[1 + C + c][l];
        }
      }
    }
    return rz;
  }

 private:
  UnknownLayout layout_;
  int threads_ = 1;
  std::vector<unsigned> pixels_;
  std::vector<float> inverse_;
};

}  // namespace

TermCosts EvaluateTerms(const MattingInput& input, const SolveOptions& options, const Unknowns& u) {
  LevelObjective objective(input, options, u);
  objective.RebuildRegularization(u);
  TermCosts terms;
  objective.Evaluate(u.values, &terms);
  return terms;
}

ObjectiveProbe ProbeObjective(const MattingInput& input, const SolveOptions& options, const Unknowns& u,
                              const std::vector<float>& direction) {
  DM_CHECK(direction.size() == u.layout.size(), "the direction must have one entry per unknown");
  LevelObjective objective(input, options, u);
  objective.RebuildRegularization(u);
  ObjectiveProbe probe;
  probe.cost = objective.Evaluate(u.values, nullptr);
  objective.Gradient(u.values, &probe.gradient);
  std::vector<float> d(direction);
  for (size_t k = 0; k < d.size(); ++k) d[k] = u.free[k] ? d[k] : 0.0f;
  objective.NormalTimes(u.values, d, &probe.normal_times);
  for (size_t k = 0; k < d.size(); ++k)
    if (!u.free[k]) probe.gradient[k] = probe.normal_times[k] = 0.0f;
  std::vector<float> with, without;
  objective.BlockDiagonal(u.values, &with, true);
  objective.BlockDiagonal(u.values, &without, false);
  const int K = u.layout.block_size();
  probe.regularization_diagonal.assign(u.layout.size(), 0.0f);
  for (size_t i = 0; i < u.layout.pixels(); ++i)
    for (int k = 0; k < K; ++k) {
      const size_t entry = i * K * K + k * K + k, var = u.layout.block_var(i, k);
      if (u.free[var]) probe.regularization_diagonal[var] = with[entry] - without[entry];
    }
  return probe;
}

namespace {

// D: the block diagonal, floored per kind of variable (alpha, F, B) at a
// share of its mean so that unobserved entries (F where alpha = 0) do not jump.
void FlooredDiagonal(const UnknownLayout& L, const std::vector<uint8_t>& active, const std::vector<float>& blocks,
                     double damping_floor, std::vector<float>* diag) {
  const int K = L.block_size();
  double mean[3] = {0, 0, 0};
  size_t count[3] = {0, 0, 0};
  for (size_t i = 0; i < L.pixels(); ++i)
    for (int k = 0; k < K; ++k) {
      const int kind = k == 0 ? 0 : k <= L.channels ? 1 : 2;
      if (!active[L.block_var(i, k)]) continue;
      mean[kind] += blocks[(i * K + k) * K + k];
      ++count[kind];
    }
  for (int kind = 0; kind < 3; ++kind) mean[kind] = count[kind] ? mean[kind] / count[kind] : 1.0;
  for (size_t i = 0; i < L.pixels(); ++i)
    for (int k = 0; k < K; ++k) {
      const int kind = k == 0 ? 0 : k <= L.channels ? 1 : 2;
      const float floor = static_cast<float>(std::max(damping_floor * mean[kind], 1e-9));
      (*diag)[L.block_var(i, k)] = std::max(blocks[(i * K + k) * K + k], floor);
    }
}

// Scratch vectors of the conjugate-gradient solve, kept across LM steps.
struct CgWork {
  std::vector<float> r, z, p, q;
};

// PCG on (J^T J + mu D) x = -g over the active variables, from x = 0 until
// the residual falls under `tolerance` (absolute), a step of negative
// curvature, or max_cg_iterations; counts its iterations in the summary.
void SolveDampedNormalEquations(LevelObjective& objective, const std::vector<float>& values,
                                const std::vector<float>& g, const std::vector<uint8_t>& active,
                                const std::vector<float>& diag, double mu,
                                const BlockPreconditioner& preconditioner, double tolerance, int max_cg_iterations,
                                SolveSummary* summary, CgWork* w, std::vector<float>* x_out) {
  const int threads = objective.threads();
  const size_t size = g.size();
  const long long count = static_cast<long long>(size);
  const float mu_f = static_cast<float>(mu);
  std::vector<float>& x = *x_out;
  std::vector<float>&r = w->r, &z = w->z, &p = w->p, &q = w->q;
  x.assign(size, 0.0f);
  r.resize(size);
  for (size_t k = 0; k < size; ++k) r[k] = -g[k];
  z.assign(size, 0.0f);
  double rz = preconditioner.Apply(r, &z);
  p = z;
  for (int k = 0; k < max_cg_iterations; ++k) {
    ThrowIfInterrupted();
    ++summary->cg_iterations;
    objective.NormalTimes(values, p, &q);
    double pq = 0.0;
#pragma omp parallel for num_threads(threads) schedule(static) reduction(+ : pq)
    for (long long j = 0; j < count; ++j) {
      q[j] = active[j] ? q[j] + mu_f * diag[j] * p[j] : 0.0f;
      pq += double(p[j]) * q[j];
    }
    if (!(pq > 0)) break;
    const float step = static_cast<float>(rz / pq);
    double rr = 0.0;
#pragma omp parallel for num_threads(threads) schedule(static) reduction(+ : rr)
    for (long long j = 0; j < count; ++j) {
      x[j] += step * p[j];
      r[j] -= step * q[j];
      rr += double(r[j]) * r[j];
    }
    if (std::sqrt(rr) < tolerance) break;
    const double rz_next = preconditioner.Apply(r, &z);
    const float beta = static_cast<float>(rz_next / rz);
    rz = rz_next;
#pragma omp parallel for num_threads(threads) schedule(static)
    for (long long j = 0; j < count; ++j) p[j] = z[j] + beta * p[j];
  }
}

// trial = values + x projected onto [0, 1] (active entries only); x becomes
// the projected step.  Returns the largest |change| of any entry.
double ProjectStep(const std::vector<float>& values, const std::vector<uint8_t>& active, std::vector<float>* x,
                   std::vector<float>* trial) {
  double largest_change = 0.0;
  for (size_t k = 0; k < values.size(); ++k) {
    (*trial)[k] = active[k] ? std::clamp(values[k] + (*x)[k], 0.0f, 1.0f) : values[k];
    largest_change = std::max(largest_change, double(std::abs((*trial)[k] - values[k])));
  }
  for (size_t k = 0; k < values.size(); ++k) (*x)[k] = (*trial)[k] - values[k];
  return largest_change;
}

// Which entries may move (free, and not pressed against a bound by the
// gradient); the gradient is zeroed elsewhere.  Returns its largest |entry|.
double ActiveSet(const Unknowns& u, float bound_margin, std::vector<float>* g, std::vector<uint8_t>* active) {
  double projected_norm = 0.0;
  for (size_t k = 0; k < g->size(); ++k) {
    (*active)[k] = CanMove(u.free[k], u.values[k], (*g)[k], bound_margin);
    if (!(*active)[k]) (*g)[k] = 0.0f;
    projected_norm = std::max(projected_norm, double(std::abs((*g)[k])));
  }
  return projected_norm;
}

// Mean |x| over the first `pixels` entries (alpha), per free alpha.
double MeanAlphaChange(const std::vector<float>& x, size_t pixels, size_t free_alpha) {
  double sum = 0.0;
  for (size_t i = 0; i < pixels; ++i) sum += std::abs(x[i]);
  return sum / static_cast<double>(std::max<size_t>(free_alpha, 1));
}

// Nielsen's damping update: mu shrinks by how well the model predicted an
// accepted step, and grows ever faster over rejected ones.
struct Damping {
  double mu;
  double nu = 2.0;

  void Accepted(double rho) {
    mu *= std::max(1.0 / 3.0, 1.0 - std::pow(2.0 * rho - 1.0, 3));
    nu = 2.0;
  }
  // false once the damping is hopeless (the level makes no progress)
  bool Rejected() {
    mu *= nu;
    nu *= 2.0;
    return mu <= 1e10;
  }
};

// A trial point values + t x with its cost, the model's predicted decrease
// and the mean alpha change it makes.
struct Trial {
  double cost;
  double predicted;
  double alpha_change;
};

// The projected step x (already in `trial`) shortened along itself, halving t
// at most `steps` times, until it lowers `cost`: a cost evaluation is far
// cheaper than the CG solve a rejection repeats.  It stays inside the bounds.
Trial Backtrack(LevelObjective& objective, const std::vector<float>& values, const std::vector<float>& x,
                double slope, double curvature, double cost, double alpha_change, int steps,
                std::vector<float>* trial) {
  Trial out{objective.Evaluate(*trial, nullptr), -(slope + 0.5 * curvature), alpha_change};
  float t = 1.0f;
  for (int back = 0; back < steps && !(out.cost < cost && std::isfinite(out.cost)); ++back) {
    t *= 0.5f;
    for (size_t k = 0; k < values.size(); ++k) (*trial)[k] = values[k] + t * x[k];
    out.predicted = -(t * slope + 0.5 * t * t * curvature);
    out.alpha_change *= 0.5;
    out.cost = objective.Evaluate(*trial, nullptr);
  }
  return out;
}

void LogStep(const SolveOptions& options, const UnknownLayout& L, int iteration, double seconds, double cost,
             const Trial& trial, double mu, int cg_iterations, const std::vector<float>& x,
             double largest_change) {
  double alpha_step = 0.0;
  for (size_t i = 0; i < L.pixels(); ++i) alpha_step = std::max(alpha_step, double(std::abs(x[i])));
  LogLine(options, "[%dx%d] step %d  %.2f s  cost %.5e -> %.5e (predicted decrease %.3e)  mu %.2e  cg %d  "
          "mean / max |d alpha| %.5f / %.4f  max |d u| %.4f", L.width, L.height, iteration, seconds, cost,
          trial.cost, trial.predicted, mu, cg_iterations, trial.alpha_change, alpha_step, largest_change);
}

// The workspace of one level's steps.
struct StepWork {
  std::vector<float> g, blocks, x, trial, diag;
  std::vector<uint8_t> active;
  CgWork cg;
  BlockPreconditioner preconditioner;
  double first_gradient_norm = -1.0;

  explicit StepWork(size_t size) : trial(size), diag(size), active(size) {}
};

// The damped Gauss-Newton step at the current point into work->x (projected
// onto the bounds; the trial point in work->trial), with its slope g.x and
// curvature |J x|^2.  Returns false when the projected gradient vanishes.
bool ComputeStep(LevelObjective& objective, const SolveOptions& options, const Unknowns& u, double mu,
                 SolveSummary* summary, StepWork* w, double* largest_change, double* slope, double* curvature) {
  const int threads = objective.threads();
  objective.Gradient(u.values, &w->g);
  if (ActiveSet(u, static_cast<float>(options.bound_margin), &w->g, &w->active) < 1e-10) return false;
  objective.BlockDiagonal(u.values, &w->blocks);
  FlooredDiagonal(u.layout, w->active, w->blocks, options.damping_floor, &w->diag);
  w->preconditioner.Build(u.layout, w->active, mu, w->diag, w->blocks, !options.block_preconditioner, threads);
  const double g_norm = std::sqrt(Dot(w->g, w->g, threads));
  // Inexact Newton (Eisenstat-Walker style): loose inner solves while the
  // gradient is large, down to cg_tolerance as it vanishes.
  if (w->first_gradient_norm < 0) w->first_gradient_norm = g_norm;
  const double forcing = options.adaptive_cg
      ? std::clamp(std::sqrt(g_norm / std::max(w->first_gradient_norm, 1e-300)), options.cg_tolerance, 0.1)
      : options.cg_tolerance;
  SolveDampedNormalEquations(objective, u.values, w->g, w->active, w->diag, mu, w->preconditioner,
                             forcing * g_norm, options.max_cg_iterations, summary, &w->cg, &w->x);
  *largest_change = ProjectStep(u.values, w->active, &w->x, &w->trial);
  *slope = Dot(w->g, w->x, threads);
  *curvature = objective.JacobianNormSquared(u.values, w->x);
  return true;
}

}  // namespace

void MinimizeLevel(const MattingInput& input, const SolveOptions& options, int level, Unknowns* u,
                   SolveSummary* summary) {
  using Clock = std::chrono::steady_clock;
  const auto level_start = Clock::now();
  LevelObjective objective(input, options, *u);
  const UnknownLayout& L = u->layout;
  objective.RebuildRegularization(*u);
  double cost = objective.Evaluate(u->values, nullptr);
  summary->cost_history.push_back(cost);
  Damping damping{options.initial_damping};
  StepWork work(L.size());
  summary->termination = "max_iterations";
  int small_steps = 0;
  const size_t free_alpha = std::count(u->free.begin(), u->free.begin() + L.pixels(), uint8_t{1});
  const double alpha_tolerance = options.alpha_tolerance * std::pow(options.coarse_tolerance_scale, level);
  for (int iteration = 0; iteration < options.max_iterations; ++iteration) {
    ThrowIfInterrupted();
    ++summary->iterations;
    double largest_change, slope, curvature;
    if (!ComputeStep(objective, options, *u, damping.mu, summary, &work, &largest_change, &slope, &curvature)) {
      summary->termination = "gradient_tolerance";
      break;
    }
    if (largest_change < options.step_tolerance) {
      summary->termination = "step_tolerance";
      break;
    }
    const Trial trial = Backtrack(objective, u->values, work.x, slope, curvature, cost,
                                  MeanAlphaChange(work.x, L.pixels(), free_alpha), options.backtracking_steps,
                                  &work.trial);
    if (options.log_iterations)
      LogStep(options, L, iteration, std::chrono::duration<double>(Clock::now() - level_start).count(), cost,
              trial, damping.mu, summary->cg_iterations, work.x, largest_change);
    const double actual = cost - trial.cost;
    if (!(actual > 0 && std::isfinite(trial.cost))) {
      objective.Evaluate(u->values, nullptr);  // back to the current point
      if (!damping.Rejected()) {
        summary->termination = "no_progress";
        break;
      }
      continue;
    }
    damping.Accepted(trial.predicted > 0 ? actual / trial.predicted : 1.0);
    u->values.swap(work.trial);
    const double relative = actual / std::max(cost, 1e-300);
    cost = trial.cost;
    summary->cost_history.push_back(cost);
    if (objective.RebuildAfterAcceptedStep(*u)) cost = objective.Evaluate(u->values, nullptr);
    // Converged when three accepted steps in a row each lower the cost by less than the tolerance.
    small_steps = relative < options.function_tolerance ? small_steps + 1 : 0;
    if (small_steps >= 3) {
      summary->termination = "function_tolerance";
      break;
    }
    if (trial.alpha_change < alpha_tolerance) {
      summary->termination = "alpha_tolerance";
      break;
    }
  }
}

}  // namespace dm
