#include "solver/regularization.h"

#include <cmath>

#include "core/convolve.h"
#include "solver/interrupt.h"

namespace dm {

std::vector<float> BackgroundFrequencyTarget(const MattingInput& in, const SensorRoles& roles,
                                             int threads) {
  if (roles.background_focused < 0 || roles.foreground_focused < 0) return {};
  const size_t size = static_cast<size_t>(in.height) * in.width * in.channels;
  std::vector<float> target(size);
  const DiskKernel h = DiskKernel::Make(in.rig.sensors[roles.background_focused].fg_radius);
  DiskFilter(ConstImageView(in.images[roles.foreground_focused], in.height, in.width, in.channels), h,
             ImageView{target.data(), in.height, in.width, in.channels}, threads);
  for (size_t k = 0; k < size; ++k) target[k] = in.images[roles.background_focused][k] - target[k];
  return target;
}

const char* Regularization::TermName(int term) {
  switch (term) {
    case kAlphaCoherence: return "alpha_coherence";
    case kForegroundCoherence: return "foreground_coherence";
    case kBackgroundCoherence: return "background_coherence";
    case kBackgroundFrequency: return "background_frequency";
    default: return "discrimination";
  }
}

void Regularization::Build(const Unknowns& u, const float* pinhole, const float* background_target,
                           const RegularizationWeights& w, int num_threads) {
  threads_ = num_threads;
  pairs_.clear();
  singles_.clear();
  const UnknownLayout& L = u.layout;
  layout_ = L;
  right_w2_.assign(L.size(), 0.0f);
  down_w2_.assign(L.size(), 0.0f);
  const int H = L.height, W = L.width, C = L.channels;
  const float* alpha = u.alpha();
  int dir = 0;  // 0: b is a's right neighbour, 1: its lower one
  auto add_pair = [&](size_t a, size_t b, double weight, float target, Term term) {
    if (weight <= 0 || (!u.free[a] && !u.free[b])) return;
    (dir == 0 ? right_w2_ : down_w2_)[a] += static_cast<float>(weight * weight);
    pairs_.push_back(PairRow{static_cast<unsigned>(a), static_cast<unsigned>(b),
                             static_cast<float>(weight), target, static_cast<unsigned char>(term)});
  };
  for (int y = 0; y < H; ++y) {
    if (y % 16 == 0) ThrowIfInterrupted();
    for (int x = 0; x < W; ++x) {
      const size_t i = static_cast<size_t>(y) * W + x;
      for (dir = 0; dir < 2; ++dir) {
        const int nx = x + (dir == 0), ny = y + (dir == 1);
        if (nx >= W || ny >= H) continue;
        const size_t j = static_cast<size_t>(ny) * W + nx;
        double edge = 0.0;  // |d I_P| along this direction, over channels
        for (int c = 0; c < C; ++c) edge = std::max(edge, std::abs(double(pinhole[j * C + c]) - pinhole[i * C + c]));
        const double relax = 1.0 / (1.0 + (edge / w.edge_scale) * (edge / w.edge_scale));
        add_pair(L.alpha(i), L.alpha(j), w.alpha_coherence * relax, 0.0f, kAlphaCoherence);
        const bool alpha_edge = std::abs(alpha[j] - alpha[i]) > w.alpha_edge;
        for (int c = 0; c < C; ++c) {
          add_pair(L.fg(i, c), L.fg(j, c), w.foreground_coherence * (alpha_edge ? 10.0 : 1.0), 0.0f,
                   kForegroundCoherence);
          add_pair(L.bg(i, c), L.bg(j, c), w.background_coherence, 0.0f, kBackgroundCoherence);
          if (background_target)
            add_pair(L.bg(i, c), L.bg(j, c), w.background_frequency,
                     background_target[j * C + c] - background_target[i * C + c], kBackgroundFrequency);
        }
      }
      if (w.discrimination > 0 && u.free[L.alpha(i)])
        singles_.push_back(SingleRow{static_cast<unsigned>(L.alpha(i)), static_cast<float>(w.discrimination)});
    }
  }
}

void Regularization::Residuals(const std::vector<float>& v, std::vector<float>* rows,
                               TermCosts* costs) const {
  rows->resize(num_rows());
  double sums[kNumTerms] = {0, 0, 0, 0, 0};
  const long long np = static_cast<long long>(pairs_.size());
  for (long long k = 0; k < np; ++k) {
    const PairRow& r = pairs_[k];
    const float e = r.weight * (v[r.b] - v[r.a] - r.target);
    (*rows)[k] = e;
    sums[r.term] += double(e) * e;
  }
  for (size_t k = 0; k < singles_.size(); ++k) {
    const SingleRow& r = singles_[k];
    const float a = v[r.a];
    const float e = r.weight * (a - a * a);
    (*rows)[pairs_.size() + k] = e;
    sums[kDiscrimination] += double(e) * e;
  }
  if (costs)
    for (int t = 0; t < kNumTerms; ++t) (*costs)[TermName(t)] += 0.5 * sums[t];
}

void Regularization::JacobianTimes(const std::vector<float>& v, const std::vector<float>& p,
                                   std::vector<float>* out) const {
  out->resize(num_rows());
  const long long np = static_cast<long long>(pairs_.size());
  for (long long k = 0; k < np; ++k) {
    const PairRow& r = pairs_[k];
    (*out)[k] = r.weight * (p[r.b] - p[r.a]);
  }
  for (size_t k = 0; k < singles_.size(); ++k) {
    const SingleRow& r = singles_[k];
    (*out)[pairs_.size() + k] = r.weight * (1.0f - 2.0f * v[r.a]) * p[r.a];
  }
}

void Regularization::AddJacobianTransposeTimes(const std::vector<float>& v,
                                               const std::vector<float>& rows,
                                               std::vector<float>* g) const {
  for (size_t k = 0; k < pairs_.size(); ++k) {
    const PairRow& r = pairs_[k];
    const float t = r.weight * rows[k];
    (*g)[r.b] += t;
    (*g)[r.a] -= t;
  }
  for (size_t k = 0; k < singles_.size(); ++k) {
    const SingleRow& r = singles_[k];
    (*g)[r.a] += r.weight * (1.0f - 2.0f * v[r.a]) * rows[pairs_.size() + k];
  }
}

namespace {

// Calls visit(begin, end, x_stride, y_stride) for each image row of each plane
// of the layout: entries [begin, end) of one row, neighbours x_stride / y_stride apart.
template <typename Visit>
void ForEachPlaneRow(const UnknownLayout& L, int threads, Visit visit) {
  const long long H = L.height;
  const size_t n = L.pixels(), C = L.channels;
  const size_t offsets[3] = {0, n, n * (1 + C)};
  const size_t widths[3] = {1, C, C};
#pragma omp parallel for num_threads(threads) schedule(dynamic, 16) collapse(2)  // alpha rows are C times shorter
  for (int plane = 0; plane < 3; ++plane)
    for (long long y = 0; y < H; ++y) {
      const size_t row = widths[plane] * L.width;
      const size_t begin = offsets[plane] + static_cast<size_t>(y) * row;
      visit(begin, begin + row, widths[plane], row, static_cast<int>(y));
    }
}

}  // namespace

void Regularization::AddNormalTimes(const std::vector<float>& v, const std::vector<float>& p,
                                    std::vector<float>* out) const {
  float* o = out->data();
  const float* pp = p.data();
  const float* rw = right_w2_.data();
  const float* dw = down_w2_.data();
  const int H = layout_.height;
  ForEachPlaneRow(layout_, threads_, [&](size_t begin, size_t end, size_t sx, size_t sy, int y) {
    // right, left, lower and upper neighbour in turn (branch-free loops that vectorise)
    for (size_t k = begin; k + sx < end; ++k) o[k] += rw[k] * (pp[k] - pp[k + sx]);
    for (size_t k = begin + sx; k < end; ++k) o[k] += rw[k - sx] * (pp[k] - pp[k - sx]);
    if (y + 1 < H)
      for (size_t k = begin; k < end; ++k) o[k] += dw[k] * (pp[k] - pp[k + sy]);
    if (y > 0)
      for (size_t k = begin; k < end; ++k) o[k] += dw[k - sy] * (pp[k] - pp[k - sy]);
  });
  for (const SingleRow& r : singles_) {
    const float d = r.weight * (1.0f - 2.0f * v[r.a]);
    o[r.a] += d * d * pp[r.a];
  }
}

void Regularization::AddDiagonal(const std::vector<float>& v, std::vector<float>* diag) const {
  float* o = diag->data();
  const float* rw = right_w2_.data();
  const float* dw = down_w2_.data();
  ForEachPlaneRow(layout_, threads_, [&](size_t begin, size_t end, size_t sx, size_t sy, int y) {
    for (size_t k = begin; k < end; ++k) {
      float sum = rw[k] + dw[k];
      if (k >= begin + sx) sum += rw[k - sx];
      if (y > 0) sum += dw[k - sy];
      o[k] += sum;
    }
  });
  for (const SingleRow& r : singles_) {
    const float d = r.weight * (1.0f - 2.0f * v[r.a]);
    o[r.a] += d * d;
  }
}

}  // namespace dm
