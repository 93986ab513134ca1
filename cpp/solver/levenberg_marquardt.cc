#include "solver/levenberg_marquardt.h"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <chrono>
#include <cstdio>

#include "core/check.h"
#include "core/convolve.h"
#include "core/model.h"
#include "core/parallel.h"
#include "solver/initial.h"
#include "solver/matting_laplacian.h"
#include "solver/regularization.h"

namespace dm {
namespace {

double Dot(const std::vector<float>& a, const std::vector<float>& b, int threads) {
  double sum = 0.0;
  const long long n = static_cast<long long>(a.size());
  (void)threads;  // memory-bound and short: a parallel region costs more than it saves
  for (long long i = 0; i < n; ++i) sum += double(a[i]) * b[i];
  return sum;
}

// Everything one level needs: the model, the regularisation rows and workspaces.
class LevelObjective {
 public:
  LevelObjective(const MattingInput& in, const SolveOptions& options, const Unknowns& u)
      : in_(in), options_(options), layout_(u.layout),
        threads_(ResolveThreads(options.num_threads)),
        model_(in.rig, in.height, in.width, in.channels, threads_) {
    roles_ = FindRoles(in.rig);
    pinhole_ = in.images[roles_.pinhole >= 0 ? roles_.pinhole : 0];
    if (options.regularization.background_frequency > 0) target_ = BackgroundFrequencyTarget(in, roles_, threads_);
    const size_t colour = layout_.pixels() * layout_.channels;
    residuals_.assign(in.rig.sensors.size(), std::vector<float>(colour));
    jp_.assign(in.rig.sensors.size(), std::vector<float>(colour));
  }

  int threads() const { return threads_; }

  void RebuildRegularization(const Unknowns& u) {
    reg_.Build(u, pinhole_, target_.empty() ? nullptr : target_.data(), options_.regularization, threads_);
    if (laplacian_weight() > 0 && laplacian_.empty())
      laplacian_.Build(pinhole_, u, options_.regularization.laplacian_epsilon);
  }
  double laplacian_weight() const {
    return options_.regularization.matting_laplacian * options_.regularization.matting_laplacian;
  }

  // Sets the point and returns the total cost; per-term costs into `terms` if given.
  double Evaluate(const std::vector<float>& values, TermCosts* terms) {
    const size_t n = layout_.pixels();
    model_.SetScene(values.data(), values.data() + n, values.data() + n * (1 + layout_.channels));
    std::vector<const float*> images(in_.images.begin(), in_.images.end());
    std::vector<float*> res;
    for (auto& r : residuals_) res.push_back(r.data());
    model_.Residuals(images.data(), res.data());
    double total = 0.0;
    for (size_t s = 0; s < residuals_.size(); ++s) {
      const double c = 0.5 * Dot(residuals_[s], residuals_[s], threads_);
      total += c;
      if (terms) (*terms)["data_" + (in_.rig.sensors[s].name.empty() ? std::to_string(s) : in_.rig.sensors[s].name)] += c;
    }
    TermCosts reg_terms;
    reg_.Residuals(values, &reg_rows_, &reg_terms);
    reg_terms["matting_laplacian"] = laplacian_weight() > 0 ? laplacian_weight() * laplacian_.Cost(values.data()) : 0.0;
    for (const auto& [name, c] : reg_terms) {
      total += c;
      if (terms) (*terms)[name] += c;
    }
    return total;
  }

  // g = J^T r at the current point.
  void Gradient(const std::vector<float>& values, std::vector<float>* g) {
    g->assign(layout_.size(), 0.0f);
    JacobianTranspose(residuals_, values, reg_rows_, g);
    if (laplacian_weight() > 0) laplacian_.AddTimes(values.data(), laplacian_weight(), g->data());
  }

  // out = J^T J p (data and regularisation rows) at the current point.
  void NormalTimes(const std::vector<float>& values, const std::vector<float>& p, std::vector<float>* out) {
    const size_t n = layout_.pixels(), C = layout_.channels;
    out->resize(layout_.size());
    model_.NormalTimes(p.data(), p.data() + n, p.data() + n * (1 + C), out->data(), out->data() + n,
                       out->data() + n * (1 + C));
    reg_.AddNormalTimes(values, p, out);
    if (laplacian_weight() > 0) laplacian_.AddTimes(p.data(), laplacian_weight(), out->data());
  }

  // p^T (J^T J) p at the current point (|J p|^2 plus the Laplacian's quadratic form).
  double JacobianNormSquared(const std::vector<float>& values, const std::vector<float>& p) {
    Jacobian(values, p);
    double sum = Dot(reg_jp_, reg_jp_, threads_);
    if (laplacian_weight() > 0) sum += 2.0 * laplacian_weight() * laplacian_.Cost(p.data());
    for (auto& v : jp_) sum += Dot(v, v, threads_);
    return sum;
  }

  // Block-diagonal of J^T J per pixel, (1 + 2C)^2 entries each, approximating
  // sum_x h^2[x - i] f(x) by |h|^2 (f (x) h)(i).
  void BlockDiagonal(const std::vector<float>& values, std::vector<float>* blocks) {
    const int C = layout_.channels, K = layout_.block_size();
    const size_t n = layout_.pixels();
    blocks->assign(n * K * K, 0.0f);
    const float* alpha = values.data();
    const float* F = values.data() + n;
    std::vector<float> packed(n * (C + 1)), filtered(n * (C + 1)), open2(n), open2_filtered(n);
    for (int s = 0; s < model_.num_sensors(); ++s) {
      const double w2 = in_.rig.sensors[s].weight * in_.rig.sensors[s].weight;
      const DiskKernel& h = model_.ForegroundKernel(s);
      const DiskKernel& g = model_.BackgroundKernel(s);
      const std::vector<float> hd = h.Dense(), gd = g.Dense();
      const double hh = std::inner_product(hd.begin(), hd.end(), hd.begin(), 0.0);
      const double gg = std::inner_product(gd.begin(), gd.end(), gd.begin(), 0.0);
      double hg = 0.0;  // <h, g>, kernels centred
      {
        const int Rh = h.extent, Rg = g.extent, R = std::min(Rh, Rg);
        for (int dy = -R; dy <= R; ++dy)
          for (int dx = -R; dx <= R; ++dx)
            hg += hd[(dy + Rh) * (2 * Rh + 1) + dx + Rh] * gd[(dy + Rg) * (2 * Rg + 1) + dx + Rg];
      }
      const float* P = model_.FilteredForeground(s);  // stride C + 1, last = alpha (x) h
      const float* Bg = model_.FilteredBackground(s);
      // [Bg_c (x) h, sum_c Bg_c^2 (x) h] and (1 - A)^2 (x) g
      for (size_t i = 0; i < n; ++i) {
        double sq = 0.0;
        for (int c = 0; c < C; ++c) {
          packed[i * (C + 1) + c] = Bg[i * C + c];
          sq += double(Bg[i * C + c]) * Bg[i * C + c];
        }
        packed[i * (C + 1) + C] = static_cast<float>(sq);
        const float open = 1.0f - P[i * (C + 1) + C];
        open2[i] = open * open;
      }
      DiskFilter(ConstImageView(packed.data(), in_.height, in_.width, C + 1), h,
                 ImageView{filtered.data(), in_.height, in_.width, C + 1}, threads_);
      DiskFilter(ConstImageView(open2.data(), in_.height, in_.width, 1), g,
                 ImageView{open2_filtered.data(), in_.height, in_.width, 1}, threads_);
      const long long nn = static_cast<long long>(n);
      for (long long i = 0; i < nn; ++i) {
        float* blk = blocks->data() + i * K * K;
        const double a = alpha[i], open = 1.0 - P[i * (C + 1) + C];
        double aa = filtered[i * (C + 1) + C];
        for (int c = 0; c < C; ++c) {
          const double f = F[i * C + c], m1 = filtered[i * (C + 1) + c];
          aa += f * f - 2.0 * f * m1;
          blk[0 * K + (1 + c)] += static_cast<float>(w2 * hh * a * (f - m1));
          blk[(1 + c) * K + (1 + c)] += static_cast<float>(w2 * hh * a * a);
          const double ab = w2 * hg * (f - Bg[i * C + c]) * open;
          blk[0 * K + (1 + C + c)] += static_cast<float>(ab);
          blk[(1 + c) * K + (1 + C + c)] += static_cast<float>(w2 * hg * a * open);
          blk[(1 + C + c) * K + (1 + C + c)] += static_cast<float>(w2 * gg * open2_filtered[i]);
        }
        blk[0] += static_cast<float>(w2 * hh * std::max(aa, 0.0));
      }
    }
    // symmetrise (upper triangle was filled) and add the regularisation diagonal
    std::vector<float> reg_diag(layout_.size(), 0.0f);
    reg_.AddDiagonal(values, &reg_diag);
    if (laplacian_weight() > 0) laplacian_.AddDiagonal(laplacian_weight(), reg_diag.data());
    for (size_t i = 0; i < n; ++i) {
      float* blk = blocks->data() + i * K * K;
      for (int r = 0; r < K; ++r)
        for (int c = r + 1; c < K; ++c) blk[c * K + r] = blk[r * K + c];
      for (int k = 0; k < K; ++k) blk[k * K + k] += reg_diag[layout_.block_var(i, k)];
    }
  }

 private:
  void Jacobian(const std::vector<float>& values, const std::vector<float>& p) {
    const size_t n = layout_.pixels();
    std::vector<float*> out;
    for (auto& v : jp_) out.push_back(v.data());
    model_.JacobianTimes(p.data(), p.data() + n, p.data() + n * (1 + layout_.channels), out.data());
    reg_.JacobianTimes(values, p, &reg_jp_);
  }

  void JacobianTranspose(const std::vector<std::vector<float>>& data_rows, const std::vector<float>& values,
                         const std::vector<float>& reg_rows, std::vector<float>* g) {
    const size_t n = layout_.pixels();
    std::vector<const float*> ptr;
    for (auto& v : data_rows) ptr.push_back(v.data());
    model_.JacobianTransposeTimes(ptr.data(), g->data(), g->data() + n, g->data() + n * (1 + layout_.channels));
    reg_.AddJacobianTransposeTimes(values, reg_rows, g);
  }

  const MattingInput& in_;
  const SolveOptions& options_;
  UnknownLayout layout_;
  int threads_;
  CompositeModel model_;
  SensorRoles roles_;
  const float* pinhole_ = nullptr;
  std::vector<float> target_;
  Regularization reg_;
  MattingLaplacian laplacian_;
  std::vector<std::vector<float>> residuals_, jp_;
  std::vector<float> reg_rows_, reg_jp_;
};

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
  void Build(const UnknownLayout& L, const std::vector<uint8_t>& active, double mu,
             const std::vector<float>& diag, const std::vector<float>& blocks, int threads) {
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
          a(r, c) = (ar && ac) ? blk[r * K + c] : (r == c ? 1.0 : 0.0);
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
  return probe;
}

void MinimizeLevel(const MattingInput& input, const SolveOptions& options, int level, Unknowns* u,
                   SolveSummary* summary) {
  using Clock = std::chrono::steady_clock;
  const auto level_start = Clock::now();
  LevelObjective objective(input, options, *u);
  const int threads = objective.threads();
  const UnknownLayout& L = u->layout;
  const size_t size = L.size();
  objective.RebuildRegularization(*u);
  double cost = objective.Evaluate(u->values, nullptr);
  summary->cost_history.push_back(cost);
  double mu = options.initial_damping, nu = 2.0;
  std::vector<float> g, blocks, x, r, z, p, q, trial(size), diag(size);
  BlockPreconditioner preconditioner;
  std::vector<uint8_t> active(size);
  summary->termination = "max_iterations";
  int accepted_since_rebuild = 0, small_steps = 0;
  const size_t free_alpha = std::count(u->free.begin(), u->free.begin() + L.pixels(), uint8_t{1});
  const double alpha_tolerance = options.alpha_tolerance * std::pow(options.coarse_tolerance_scale, level);
  double first_gradient_norm = -1.0;
  for (int iteration = 0; iteration < options.max_iterations; ++iteration) {
    ++summary->iterations;
    objective.Gradient(u->values, &g);
    double projected_norm = 0.0;
    for (size_t k = 0; k < size; ++k) {
      const float v = u->values[k];
      active[k] = u->free[k] && !((v <= 0.0f && g[k] > 0) || (v >= 1.0f && g[k] < 0));
      if (!active[k]) g[k] = 0.0f;
      projected_norm = std::max(projected_norm, double(std::abs(g[k])));
    }
    if (projected_norm < 1e-10) {
      summary->termination = "gradient_tolerance";
      break;
    }
    objective.BlockDiagonal(u->values, &blocks);
    const int K = L.block_size();
    // D: the block diagonal, floored per kind of variable (alpha, F, B) at a
    // share of its mean so that unobserved entries (F where alpha = 0) do not jump.
    {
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
          const float floor = static_cast<float>(std::max(options.damping_floor * mean[kind], 1e-9));
          diag[L.block_var(i, k)] = std::max(blocks[(i * K + k) * K + k], floor);
        }
    }
    preconditioner.Build(L, active, mu, diag, blocks, threads);

    // PCG on (J^T J + mu D) x = -g over the active variables.
    const long long count = static_cast<long long>(size);
    const float mu_f = static_cast<float>(mu);
    x.assign(size, 0.0f);
    r.resize(size);
    for (size_t k = 0; k < size; ++k) r[k] = -g[k];
    z.assign(size, 0.0f);
    double rz = preconditioner.Apply(r, &z);
    p = z;
    const double r0 = std::sqrt(Dot(r, r, threads));
    // Inexact Newton (Eisenstat-Walker style): loose inner solves while the
    // gradient is large, down to cg_tolerance as it vanishes.
    if (first_gradient_norm < 0) first_gradient_norm = r0;
    const double forcing = options.adaptive_cg
        ? std::clamp(std::sqrt(r0 / std::max(first_gradient_norm, 1e-300)), options.cg_tolerance, 0.1)
        : options.cg_tolerance;
    for (int k = 0; k < options.max_cg_iterations; ++k) {
      ++summary->cg_iterations;
      objective.NormalTimes(u->values, p, &q);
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
      if (std::sqrt(rr) < forcing * r0) break;
      const double rz_next = preconditioner.Apply(r, &z);
      const float beta = static_cast<float>(rz_next / rz);
      rz = rz_next;
#pragma omp parallel for num_threads(threads) schedule(static)
      for (long long j = 0; j < count; ++j) p[j] = z[j] + beta * p[j];
    }

    // Projected trial point and the model's predicted decrease.
    double largest_change = 0.0;
    for (size_t k = 0; k < size; ++k) {
      trial[k] = active[k] ? std::clamp(u->values[k] + x[k], 0.0f, 1.0f) : u->values[k];
      largest_change = std::max(largest_change, double(std::abs(trial[k] - u->values[k])));
    }
    for (size_t k = 0; k < size; ++k) x[k] = trial[k] - u->values[k];
    const double predicted = -(Dot(g, x, threads) + 0.5 * objective.JacobianNormSquared(u->values, x));
    if (largest_change < options.step_tolerance) {
      summary->termination = "step_tolerance";
      break;
    }
    double alpha_change = 0.0;  // mean |d alpha| over the free alpha
    for (size_t i = 0; i < L.pixels(); ++i) alpha_change += std::abs(x[i]);
    alpha_change /= static_cast<double>(std::max<size_t>(free_alpha, 1));
    const double trial_cost = objective.Evaluate(trial, nullptr);
    const double actual = cost - trial_cost;
    if (options.log_iterations) {
      double alpha_step = 0.0;
      for (size_t i = 0; i < L.pixels(); ++i) alpha_step = std::max(alpha_step, double(std::abs(x[i])));
      std::fprintf(stderr,
                   "[%dx%d] step %d  %.2f s  cost %.5e -> %.5e (predicted decrease %.3e)  mu %.2e  cg %d  "
                   "mean / max |d alpha| %.5f / %.4f  max |d u| %.4f\n",
                   L.width, L.height, iteration, std::chrono::duration<double>(Clock::now() - level_start).count(),
                   cost, trial_cost, predicted, mu, summary->cg_iterations, alpha_change,
                   alpha_step, largest_change);
    }
    if (actual > 0 && std::isfinite(trial_cost)) {
      const double rho = predicted > 0 ? actual / predicted : 1.0;
      u->values.swap(trial);
      const double relative = actual / std::max(cost, 1e-300);
      cost = trial_cost;
      summary->cost_history.push_back(cost);
      mu *= std::max(1.0 / 3.0, 1.0 - std::pow(2.0 * rho - 1.0, 3));
      nu = 2.0;
      if (++accepted_since_rebuild >= 5) {  // F coherence depends on |grad alpha|
        objective.RebuildRegularization(*u);
        cost = objective.Evaluate(u->values, nullptr);
        accepted_since_rebuild = 0;
      }
      // Converged when three accepted steps in a row each lower the cost by less than the tolerance.
      small_steps = relative < options.function_tolerance ? small_steps + 1 : 0;
      if (small_steps >= 3) {
        summary->termination = "function_tolerance";
        break;
      }
      if (alpha_change < alpha_tolerance) {
        summary->termination = "alpha_tolerance";
        break;
      }
    } else {
      objective.Evaluate(u->values, nullptr);  // back to the current point
      mu *= nu;
      nu *= 2.0;
      if (mu > 1e10) {
        summary->termination = "no_progress";
        break;
      }
    }
  }
}

}  // namespace dm
