// The objective of one pyramid level as the matrix-free minimisers see it:
// the model's data rows, the regularisation rows and the matting Laplacian,
// with cost, gradient, Gauss-Newton products and the per-pixel block diagonal.
#pragma once

#include <algorithm>
#include <cstdint>
#include <numeric>
#include <string>
#include <vector>

#include "core/convolve.h"
#include "core/model.h"
#include "core/parallel.h"
#include "solver/initial.h"
#include "solver/matting_laplacian.h"
#include "solver/problem.h"
#include "solver/regularization.h"
#include "solver/unknowns.h"

namespace dm {

// Whether an entry may move this step: free, and not at a bound that the
// gradient g pushes it beyond.
inline bool CanMove(uint8_t free, float value, float g, float margin = 0.0f) {
  return free && !((value <= margin && g > 0) || (value >= 1.0f - margin && g < 0));
}

// The kernel k^2 / |k|^2 (same support and row structure as k): filtering
// with it gives sum_x k^2[x - i] f(x) / |k|^2.
inline DiskKernel SquaredKernel(const DiskKernel& k) {
  DiskKernel out = k;
  const std::vector<float> dense = k.Dense();
  double kk = 0.0;
  for (float w : dense) kk += double(w) * w;
  if (kk <= 0) return out;
  for (DiskKernel::Row& row : out.rows) {
    const double full = double(row.w_inner) + row.w_outer, edge = row.w_outer;  // |dx| <= a, |dx| = a + 1
    row.w_outer = static_cast<float>(edge * edge / kk);
    row.w_inner = static_cast<float>((full * full - edge * edge) / kk);
  }
  return out;
}

// sum_k a_k b_k in double.
inline double Dot(const std::vector<float>& a, const std::vector<float>& b, int threads) {
  double sum = 0.0;
  const long long n = static_cast<long long>(a.size());
  (void)threads;  // memory-bound and short: a parallel region costs more than it saves
  for (long long i = 0; i < n; ++i) sum += double(a[i]) * b[i];
  return sum;
}

// Everything one level needs: the model, the regularisation rows and
// workspaces.  Evaluate sets the point that Gradient, NormalTimes and
// BlockDiagonal then refer to.  Not thread-safe.
class LevelObjective {
 public:
  LevelObjective(const MattingInput& in, const SolveOptions& options, const Unknowns& u)
      : in_(in), options_(options), layout_(u.layout),
        threads_(ResolveThreads(options.num_threads)),
        model_(in.rig, in.height, in.width, in.channels, threads_) {
    model_.SetPixelWeights(in.pixel_weights);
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
    if (laplacian_weight() > 0 && laplacian_.empty()) {
      const std::vector<float> scale = LaplacianWindowScale();
      laplacian_.Build(pinhole_, u, options_.regularization.laplacian_epsilon, scale.empty() ? nullptr : scale.data());
    }
  }
  // Called after each accepted step: every fifth one rebuilds the rows that
  // depend on the point (F coherence depends on |grad alpha|).  Returns true
  // when it rebuilt, so that the caller re-evaluates the cost.
  bool RebuildAfterAcceptedStep(const Unknowns& u) {
    if (++accepted_since_rebuild_ < 5) return false;
    RebuildRegularization(u);
    accepted_since_rebuild_ = 0;
    return true;
  }
  double laplacian_weight() const {
    return options_.regularization.matting_laplacian * options_.regularization.matting_laplacian;
  }
  // Each Laplacian window's share: 1 where the background shows no texture,
  // laplacian_textured where it does (BackgroundTexture); empty when uniform.
  std::vector<float> LaplacianWindowScale() const {
    const double textured = options_.regularization.laplacian_textured;
    if (textured >= 1.0) return {};
    std::vector<float> scale = BackgroundTexture(in_, threads_);
    for (float& t : scale) t = static_cast<float>(1.0 - (1.0 - textured) * t);
    return scale;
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

  // The weighted data residuals of each sensor (H x W x C) at the point of
  // the last Evaluate.
  const std::vector<std::vector<float>>& data_residuals() const { return residuals_; }

  // Block-diagonal of J^T J per pixel, (1 + 2C)^2 entries each, approximating
  // sum_x h^2[x - i] f(x) by |h|^2 (f (x) h)(i); with pixel weights, each
  // sensor's contribution is scaled by its weight squared at the pixel itself.  `regularization` false:
  // the data rows alone (no regularisation or Laplacian diagonal).
  // `exact_kernels`: filter with h^2 / |h|^2 (and g^2 / |g|^2) instead, which
  // makes each sensor's block exact away from the border when one of its
  // kernels is an impulse (every sensor of the three-sensor rig); the
  // preconditioner keeps the cheaper approximation.
  void BlockDiagonal(const std::vector<float>& values, std::vector<float>* blocks, bool regularization = true,
                     bool exact_kernels = false) {
    const int C = layout_.channels, K = layout_.block_size();
    const size_t n = layout_.pixels();
    blocks->assign(n * K * K, 0.0f);
    const float* alpha = values.data();
    const float* F = values.data() + n;
    std::vector<float> packed(n * (C + 1)), filtered(n * (C + 1)), open2(n), open2_filtered(n);
    for (int s = 0; s < model_.num_sensors(); ++s) {
      const double w2_sensor = in_.rig.sensors[s].weight * in_.rig.sensors[s].weight;
      const DiskKernel& h = model_.ForegroundKernel(s);
      const DiskKernel& g = model_.BackgroundKernel(s);
      const DiskKernel h_filter = exact_kernels ? SquaredKernel(h) : h;
      const DiskKernel g_filter = exact_kernels ? SquaredKernel(g) : g;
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
      const float* m = model_.PixelWeights(s);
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
      DiskFilter(ConstImageView(packed.data(), in_.height, in_.width, C + 1), h_filter,
                 ImageView{filtered.data(), in_.height, in_.width, C + 1}, threads_);
      DiskFilter(ConstImageView(open2.data(), in_.height, in_.width, 1), g_filter,
                 ImageView{open2_filtered.data(), in_.height, in_.width, 1}, threads_);
      const long long nn = static_cast<long long>(n);
      for (long long i = 0; i < nn; ++i) {
        float* blk = blocks->data() + i * K * K;
        // the pixel's own weight on the whole contribution: exact through an
        // identity kernel, an approximation within a radius of a weight's change
        const double w2 = m ? w2_sensor * m[i] * m[i] : w2_sensor;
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
    if (regularization) {
      reg_.AddDiagonal(values, &reg_diag);
      if (laplacian_weight() > 0) laplacian_.AddDiagonal(laplacian_weight(), reg_diag.data());
    }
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
  int accepted_since_rebuild_ = 0;
};

}  // namespace dm
