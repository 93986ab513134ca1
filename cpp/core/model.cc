#include "core/model.h"

#include <cmath>

#include "core/check.h"
#include "core/convolve.h"
#include "core/parallel.h"

namespace dm {
namespace {

double KernelKey(double r) { return r < 0.5 ? 0.0 : r; }

// Element-wise loops are memory-bound and short: below about 65 thousand values
// a parallel region costs more than it saves (a 320 x 240 frame is above it).
bool ParallelWorth(size_t pixels, size_t channels) { return pixels * (channels + 1) >= (size_t{1} << 16); }

// body(begin, end) over pixels [0, n), one contiguous range per thread (one
// thread when the loop is too short to be worth a parallel region).
template <typename Body>
void ForPixelRanges(size_t n, size_t channels, int threads, const Body& body) {
  const int count = static_cast<int>(n);  // (the frame's height x width, both int)
  const int parts = ParallelWorth(n, channels) ? threads : 1;
  if (parts <= 1) {
    body(0, count);
    return;
  }
#pragma omp parallel for num_threads(parts) schedule(static, 1)
  for (int t = 0; t < parts; ++t) body(SplitStart(count, parts, t), SplitStart(count, parts, t + 1));
}

// The per-pixel passes of the products.  Each is written once as an inlined
// template over the channel count (kC > 0: known when compiled, so its
// loops unroll; 0: `channels` at run time) and compiled into the
// DM_MULTIVERSION functions below it, for C = 3 and for any C.
#define DM_INLINE inline __attribute__((always_inline))

// [d(alpha F), d alpha]: packed[i] = [d_alpha F + alpha d_F, d_alpha] (stride C + 1).
template <int kC>
DM_INLINE void PackStepT(const float* __restrict d_alpha, const float* __restrict d_fg,
                         const float* __restrict alpha, const float* __restrict fg, int channels,
                         long long begin, long long end, float* __restrict packed) {
  const int C = kC > 0 ? kC : channels, P = C + 1;
  for (long long i = begin; i < end; ++i) {
    for (int c = 0; c < C; ++c) packed[i * P + c] = d_alpha[i] * fg[i * C + c] + alpha[i] * d_fg[i * C + c];
    packed[i * P + C] = d_alpha[i];
  }
}
DM_MULTIVERSION void PackStep3(const float* d_alpha, const float* d_fg, const float* alpha, const float* fg,
                               long long begin, long long end, float* packed) {
  PackStepT<3>(d_alpha, d_fg, alpha, fg, 3, begin, end, packed);
}
DM_MULTIVERSION void PackStepAny(const float* d_alpha, const float* d_fg, const float* alpha, const float* fg,
                                 int channels, long long begin, long long end, float* packed) {
  PackStepT<0>(d_alpha, d_fg, alpha, fg, channels, begin, end, packed);
}

// One sensor's planes in J^T J v: its weight squared, the scene's filtered
// planes, the step's, its pixel weights (or null) and the adjoint inputs it
// accumulates into; `first_h` / `first_g`: no earlier sensor shares that
// accumulator, so this one writes it instead of adding (no zeroing pass).
struct NormalSensorPlanes {
  float w2;
  const float *ph, *bgf, *dp, *db, *m;
  float *ah, *ag;
  bool first_h, first_g;
};

// y_s = J_s v for every sensor, straight into the adjoint inputs.
template <int kC>
DM_INLINE void NormalPixelsT(const NormalSensorPlanes* sp, int sensors, int channels, long long begin,
                             long long end) {
  const int C = kC > 0 ? kC : channels, P = C + 1;
  for (long long i = begin; i < end; ++i) {
    for (int s = 0; s < sensors; ++s) {
      const NormalSensorPlanes& q = sp[s];
      const float w2 = q.m ? q.w2 * q.m[i] * q.m[i] : q.w2;
      const float* __restrict ph = q.ph + i * P;
      const float* __restrict bgf = q.bgf + i * C;
      const float* __restrict dps = q.dp + i * P;
      const float* __restrict dbs = q.db + i * C;
      float* __restrict ah = q.ah + i * P;
      float* __restrict ag = q.ag + i * C;
      const float open = 1.0f - ph[C], d_coverage = dps[C];
      float dot = 0.0f;
      for (int c = 0; c < C; ++c) {
        const float v = w2 * (dps[c] - d_coverage * bgf[c] + open * dbs[c]);
        ah[c] = q.first_h ? v : ah[c] + v;
        dot += v * bgf[c];
        ag[c] = q.first_g ? v * open : ag[c] + v * open;
      }
      ah[C] = q.first_h ? dot : ah[C] + dot;
    }
  }
}
DM_MULTIVERSION void NormalPixels3(const NormalSensorPlanes* sp, int sensors, long long begin, long long end) {
  NormalPixelsT<3>(sp, sensors, 3, begin, end);
}
DM_MULTIVERSION void NormalPixelsAny(const NormalSensorPlanes* sp, int sensors, int channels, long long begin,
                                     long long end) {
  NormalPixelsT<0>(sp, sensors, channels, begin, end);
}

// J^T from the adjoint-filtered inputs: th[k] per fg blur (stride C + 1),
// tg[k] per bg blur (stride C), summed over the blurs.
template <int kC>
DM_INLINE void FoldAdjointsT(const float* const* th, int fg_blurs, const float* const* tg, int bg_blurs,
                             const float* __restrict alpha, const float* __restrict fg, int channels,
                             long long begin, long long end, float* __restrict g_alpha, float* __restrict g_fg,
                             float* __restrict g_bg) {
  const int C = kC > 0 ? kC : channels, P = C + 1;
  for (long long i = begin; i < end; ++i) {
    float ga = 0.0f;
    for (int c = 0; c < C; ++c) {
      float t = 0.0f, b = 0.0f;
      for (int k = 0; k < fg_blurs; ++k) t += th[k][i * P + c];
      for (int k = 0; k < bg_blurs; ++k) b += tg[k][i * C + c];
      g_fg[i * C + c] = alpha[i] * t;
      ga += fg[i * C + c] * t;
      g_bg[i * C + c] = b;
    }
    for (int k = 0; k < fg_blurs; ++k) ga -= th[k][i * P + C];
    g_alpha[i] = ga;
  }
}
DM_MULTIVERSION void FoldAdjoints3(const float* const* th, int fg_blurs, const float* const* tg, int bg_blurs,
                                   const float* alpha, const float* fg, long long begin, long long end,
                                   float* g_alpha, float* g_fg, float* g_bg) {
  FoldAdjointsT<3>(th, fg_blurs, tg, bg_blurs, alpha, fg, 3, begin, end, g_alpha, g_fg, g_bg);
}
DM_MULTIVERSION void FoldAdjointsAny(const float* const* th, int fg_blurs, const float* const* tg, int bg_blurs,
                                     const float* alpha, const float* fg, int channels, long long begin,
                                     long long end, float* g_alpha, float* g_fg, float* g_bg) {
  FoldAdjointsT<0>(th, fg_blurs, tg, bg_blurs, alpha, fg, channels, begin, end, g_alpha, g_fg, g_bg);
}

#undef DM_INLINE

}  // namespace

int CompositeModel::FindOrAdd(std::vector<Blur>* blurs, double radius) {
  for (size_t i = 0; i < blurs->size(); ++i)
    if (KernelKey((*blurs)[i].kernel.radius) == KernelKey(radius)) return static_cast<int>(i);
  blurs->push_back(Blur{DiskKernel::Make(radius), {}});
  return static_cast<int>(blurs->size()) - 1;
}

CompositeModel::CompositeModel(const Rig& rig, int height, int width, int channels,
                               int num_threads)
    : rig_(rig), height_(height), width_(width), channels_(channels),
      threads_(ResolveThreads(num_threads)) {
  rig_.Check();
  DM_CHECK(height > 0 && width > 0, "image size must be positive, got " << height << "x" << width);
  DM_CHECK(channels > 0 && channels <= 64, "channel count must be in [1, 64], got " << channels);
  for (const Sensor& s : rig_.sensors) {
    fg_index_.push_back(FindOrAdd(&fg_blurs_, s.fg_radius));
    bg_index_.push_back(FindOrAdd(&bg_blurs_, s.bg_radius));
  }
}

void CompositeModel::SetScene(const float* alpha, const float* fg, const float* bg) {
  const size_t n = pixels(), C = channels_, P = C + 1;
  alpha_.assign(alpha, alpha + n);
  fg_.assign(fg, fg + n * C);
  bg_.assign(bg, bg + n * C);
  std::vector<float>& packed = packed_;
  packed.resize(n * P);
#pragma omp parallel for num_threads(threads_) schedule(static) if (ParallelWorth(n, C))
  for (long long i = 0; i < static_cast<long long>(n); ++i) {
    for (size_t c = 0; c < C; ++c) packed[i * P + c] = alpha[i] * fg[i * C + c];
    packed[i * P + C] = alpha[i];
  }
  for (Blur& blur : fg_blurs_) {
    blur.filtered.resize(n * P);
    DiskFilter(ConstImageView(packed.data(), height_, width_, P), blur.kernel,
               ImageView{blur.filtered.data(), height_, width_, static_cast<int>(P)}, threads_);
  }
  for (Blur& blur : bg_blurs_) {
    blur.filtered.resize(n * C);
    DiskFilter(ConstImageView(bg, height_, width_, C), blur.kernel,
               ImageView{blur.filtered.data(), height_, width_, channels_}, threads_);
  }
}

void CompositeModel::SetPixelWeights(const std::vector<const float*>& weights) {
  DM_CHECK(weights.empty() || weights.size() == rig_.sensors.size(),
           "pixel weights must be given for every sensor or none, got " << weights.size() << " for "
                                                                         << rig_.sensors.size() << " sensors");
  pixel_weights_ = weights;
  bool any = false;
  for (const float* m : pixel_weights_) any = any || m != nullptr;
  if (!any) pixel_weights_.clear();
}

void CompositeModel::Composite(int sensor, float* out) const {
  DM_CHECK(sensor >= 0 && sensor < num_sensors(), "sensor index out of range");
  DM_CHECK(!alpha_.empty(), "SetScene must be called first");
  const size_t n = pixels(), C = channels_, P = C + 1;
  const float* ph = fg_blurs_[fg_index_[sensor]].filtered.data();
  const float* bgf = bg_blurs_[bg_index_[sensor]].filtered.data();
#pragma omp parallel for num_threads(threads_) schedule(static) if (ParallelWorth(n, C))
  for (long long i = 0; i < static_cast<long long>(n); ++i) {
    const float coverage = ph[i * P + C];
    for (size_t c = 0; c < C; ++c)
      out[i * C + c] = ph[i * P + c] + (1.0f - coverage) * bgf[i * C + c];
  }
}

double CompositeModel::Residuals(const float* const* images, float* const* residuals) const {
  DM_CHECK(!alpha_.empty(), "SetScene must be called first");
  const size_t n = pixels(), C = channels_, P = C + 1;
  double total = 0.0;
  for (int s = 0; s < num_sensors(); ++s) {
    const float w = static_cast<float>(rig_.sensors[s].weight);
    const float* ph = fg_blurs_[fg_index_[s]].filtered.data();
    const float* bgf = bg_blurs_[bg_index_[s]].filtered.data();
    const float* image = images[s];
    const float* m = PixelWeights(s);
    float* res = residuals ? residuals[s] : nullptr;
    double sum = 0.0;
#pragma omp parallel for num_threads(threads_) schedule(static) if (ParallelWorth(n, C)) reduction(+ : sum)
    for (long long i = 0; i < static_cast<long long>(n); ++i) {
      const float coverage = ph[i * P + C], wi = m ? w * m[i] : w;
      for (size_t c = 0; c < C; ++c) {
        const float e = wi * (ph[i * P + c] + (1.0f - coverage) * bgf[i * C + c] - image[i * C + c]);
        if (res) res[i * C + c] = e;
        sum += static_cast<double>(e) * e;
      }
    }
    total += sum;
  }
  return 0.5 * total;
}

void CompositeModel::FilterStep(const float* d_alpha, const float* d_fg, const float* d_bg,
                                std::vector<const float*>* dp, std::vector<const float*>* db) const {
  const size_t n = pixels(), C = channels_, P = C + 1;
  std::vector<float>& packed = packed_;
  packed.resize(n * P);
  ForPixelRanges(n, C, threads_, [&](long long begin, long long end) {
    if (C == 3)
      PackStep3(d_alpha, d_fg, alpha_.data(), fg_.data(), begin, end, packed.data());
    else
      PackStepAny(d_alpha, d_fg, alpha_.data(), fg_.data(), channels_, begin, end, packed.data());
  });
  work_h_.resize(fg_blurs_.size());
  work_g_.resize(bg_blurs_.size());
  dp->assign(fg_blurs_.size(), packed.data());
  db->assign(bg_blurs_.size(), d_bg);
  for (size_t k = 0; k < fg_blurs_.size(); ++k) {
    if (fg_blurs_[k].kernel.IsIdentity()) continue;
    work_h_[k].resize(n * P);
    DiskFilter(ConstImageView(packed.data(), height_, width_, P), fg_blurs_[k].kernel,
               ImageView{work_h_[k].data(), height_, width_, static_cast<int>(P)}, threads_);
    (*dp)[k] = work_h_[k].data();
  }
  for (size_t k = 0; k < bg_blurs_.size(); ++k) {
    if (bg_blurs_[k].kernel.IsIdentity()) continue;
    work_g_[k].resize(n * C);
    DiskFilter(ConstImageView(d_bg, height_, width_, C), bg_blurs_[k].kernel,
               ImageView{work_g_[k].data(), height_, width_, channels_}, threads_);
    (*db)[k] = work_g_[k].data();
  }
}

void CompositeModel::JacobianTimes(const float* d_alpha, const float* d_fg, const float* d_bg,
                                   float* const* out) const {
  DM_CHECK(!alpha_.empty(), "SetScene must be called first");
  const size_t n = pixels(), C = channels_, P = C + 1;
  std::vector<const float*> dp, db;
  FilterStep(d_alpha, d_fg, d_bg, &dp, &db);
  for (int s = 0; s < num_sensors(); ++s) {
    const float w = static_cast<float>(rig_.sensors[s].weight);
    const float* ph = fg_blurs_[fg_index_[s]].filtered.data();
    const float* bgf = bg_blurs_[bg_index_[s]].filtered.data();
    const float* dps = dp[fg_index_[s]];
    const float* dbs = db[bg_index_[s]];
    const float* m = PixelWeights(s);
    float* o = out[s];
#pragma omp parallel for num_threads(threads_) schedule(static) if (ParallelWorth(n, C))
    for (long long i = 0; i < static_cast<long long>(n); ++i) {
      const float coverage = ph[i * P + C], d_coverage = dps[i * P + C], wi = m ? w * m[i] : w;
      for (size_t c = 0; c < C; ++c)
        o[i * C + c] = wi * (dps[i * P + c] - d_coverage * bgf[i * C + c] +
                            (1.0f - coverage) * dbs[i * C + c]);
    }
  }
}

void CompositeModel::ResetAccumulators() const {
  const size_t n = pixels(), C = channels_, P = C + 1;
  acc_h_.resize(fg_blurs_.size());
  acc_g_.resize(bg_blurs_.size());
  for (auto& a : acc_h_) a.assign(n * P, 0.0f);
  for (auto& a : acc_g_) a.assign(n * C, 0.0f);
}

void CompositeModel::JacobianTransposeTimes(const float* const* y, float* g_alpha, float* g_fg,
                                            float* g_bg) const {
  DM_CHECK(!alpha_.empty(), "SetScene must be called first");
  const size_t n = pixels(), C = channels_, P = C + 1;
  ResetAccumulators();
  for (int s = 0; s < num_sensors(); ++s) {
    const float w = static_cast<float>(rig_.sensors[s].weight);
    const float* ph = fg_blurs_[fg_index_[s]].filtered.data();
    const float* bgf = bg_blurs_[bg_index_[s]].filtered.data();
    float* ah = acc_h_[fg_index_[s]].data();
    float* ag = acc_g_[bg_index_[s]].data();
    const float* ys = y[s];
    const float* m = PixelWeights(s);
#pragma omp parallel for num_threads(threads_) schedule(static) if (ParallelWorth(n, C))
    for (long long i = 0; i < static_cast<long long>(n); ++i) {
      const float open = 1.0f - ph[i * P + C], wi = m ? w * m[i] : w;
      float dot = 0.0f;
      for (size_t c = 0; c < C; ++c) {
        const float v = wi * ys[i * C + c];
        ah[i * P + c] += v;
        dot += v * bgf[i * C + c];
        ag[i * C + c] += v * open;
      }
      ah[i * P + C] += dot;
    }
  }
  ApplyAdjoints(g_alpha, g_fg, g_bg);
}

void CompositeModel::NormalTimes(const float* d_alpha, const float* d_fg, const float* d_bg,
                                 float* out_alpha, float* out_fg, float* out_bg) const {
  DM_CHECK(!alpha_.empty(), "SetScene must be called first");
  const size_t n = pixels(), C = channels_, P = C + 1;
  std::vector<const float*> dp, db;
  FilterStep(d_alpha, d_fg, d_bg, &dp, &db);
  acc_h_.resize(fg_blurs_.size());
  acc_g_.resize(bg_blurs_.size());
  for (auto& a : acc_h_) a.resize(n * P);  // written by the first sensor that uses it (no zeroing)
  for (auto& a : acc_g_) a.resize(n * C);
  const int S = num_sensors();
  std::vector<NormalSensorPlanes> planes(S);
  std::vector<bool> seen_h(fg_blurs_.size()), seen_g(bg_blurs_.size());
  for (int s = 0; s < S; ++s) {
    const double w = rig_.sensors[s].weight;
    const int h = fg_index_[s], g = bg_index_[s];
    planes[s] = {static_cast<float>(w * w), fg_blurs_[h].filtered.data(), bg_blurs_[g].filtered.data(),
                 dp[h], db[g], PixelWeights(s), acc_h_[h].data(), acc_g_[g].data(), !seen_h[h], !seen_g[g]};
    seen_h[h] = seen_g[g] = true;
  }
  ForPixelRanges(n, C, threads_, [&](long long begin, long long end) {
    if (C == 3)
      NormalPixels3(planes.data(), S, begin, end);
    else
      NormalPixelsAny(planes.data(), S, channels_, begin, end);
  });
  ApplyAdjoints(out_alpha, out_fg, out_bg);
}

void CompositeModel::ApplyAdjoints(float* g_alpha, float* g_fg, float* g_bg) const {
  const size_t n = pixels(), C = channels_, P = C + 1;
  // the adjoint of every kernel (an identity kernel's is its input itself)
  std::vector<const float*> th(fg_blurs_.size()), tg(bg_blurs_.size());
  adjoint_h_.resize(fg_blurs_.size());
  adjoint_g_.resize(bg_blurs_.size());
  for (size_t k = 0; k < fg_blurs_.size(); ++k) {
    th[k] = acc_h_[k].data();
    if (fg_blurs_[k].kernel.IsIdentity()) continue;
    adjoint_h_[k].resize(n * P);
    DiskFilterAdjoint(ConstImageView(acc_h_[k].data(), height_, width_, P), fg_blurs_[k].kernel,
                      ImageView{adjoint_h_[k].data(), height_, width_, static_cast<int>(P)}, threads_);
    th[k] = adjoint_h_[k].data();
  }
  for (size_t k = 0; k < bg_blurs_.size(); ++k) {
    tg[k] = acc_g_[k].data();
    if (bg_blurs_[k].kernel.IsIdentity()) continue;
    adjoint_g_[k].resize(n * C);
    DiskFilterAdjoint(ConstImageView(acc_g_[k].data(), height_, width_, C), bg_blurs_[k].kernel,
                      ImageView{adjoint_g_[k].data(), height_, width_, channels_}, threads_);
    tg[k] = adjoint_g_[k].data();
  }
  const int H = static_cast<int>(th.size()), G = static_cast<int>(tg.size());
  ForPixelRanges(n, C, threads_, [&](long long begin, long long end) {
    if (C == 3)
      FoldAdjoints3(th.data(), H, tg.data(), G, alpha_.data(), fg_.data(), begin, end, g_alpha, g_fg, g_bg);
    else
      FoldAdjointsAny(th.data(), H, tg.data(), G, alpha_.data(), fg_.data(), channels_, begin, end, g_alpha,
                      g_fg, g_bg);
  });
}

}  // namespace dm
