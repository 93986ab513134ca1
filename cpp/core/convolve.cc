#include "core/convolve.h"

#include <algorithm>
#include <cstring>
#include <vector>

#include "core/check.h"
#include "core/parallel.h"

namespace dm {
namespace {

// box[a][j] = sum_{|d| <= a} row[j + d * stride], built incrementally.
DM_MULTIVERSION void BoxSums(const float* padded, int n, int stride, int pad, int max_a,
                             float* box) {
  const float* centre = padded + static_cast<size_t>(pad) * stride;
  std::memcpy(box, centre, sizeof(float) * n);
  for (int a = 1; a <= max_a; ++a) {
    const float* prev = box + static_cast<size_t>(a - 1) * n;
    float* cur = box + static_cast<size_t>(a) * n;
    const float* left = centre - static_cast<size_t>(a) * stride;
    const float* right = centre + static_cast<size_t>(a) * stride;
    for (int j = 0; j < n; ++j) cur[j] = prev[j] + left[j] + right[j];
  }
}

// out = (kSet) or += (otherwise) w_inner * inner + w_outer * outer (inner may be null: S_-1 = 0).
template <bool kSet>
inline __attribute__((always_inline)) void AddRowT(const float* __restrict inner, float w_inner,
                                                   const float* __restrict outer, float w_outer, int n,
                                                   float* __restrict out) {
  if (inner == nullptr) {
    for (int j = 0; j < n; ++j) {
      const float v = w_outer * outer[j];
      out[j] = kSet ? v : out[j] + v;
    }
  } else {
    for (int j = 0; j < n; ++j) {
      const float v = w_inner * inner[j] + w_outer * outer[j];
      out[j] = kSet ? v : out[j] + v;
    }
  }
}
DM_MULTIVERSION void AddRow(const float* inner, float w_inner, const float* outer, float w_outer, int n,
                            bool set, float* out) {
  if (set)
    AddRowT<true>(inner, w_inner, outer, w_outer, n, out);
  else
    AddRowT<false>(inner, w_inner, outer, w_outer, n, out);
}

// The same into two output rows at once (the rows dy above and below a source row share its box sums):
// the sums are read once for both.  Each output row is set or added to as kSetA / kSetB say.
template <bool kSetA, bool kSetB>
inline __attribute__((always_inline)) void AddRowPairT(const float* __restrict inner, float w_inner,
                                                       const float* __restrict outer, float w_outer, int n,
                                                       float* __restrict out_a, float* __restrict out_b) {
  if (inner == nullptr) {
    for (int j = 0; j < n; ++j) {
      const float v = w_outer * outer[j];
      out_a[j] = kSetA ? v : out_a[j] + v;
      out_b[j] = kSetB ? v : out_b[j] + v;
    }
  } else {
    for (int j = 0; j < n; ++j) {
      const float v = w_inner * inner[j] + w_outer * outer[j];
      out_a[j] = kSetA ? v : out_a[j] + v;
      out_b[j] = kSetB ? v : out_b[j] + v;
    }
  }
}
DM_MULTIVERSION void AddRowPair(const float* inner, float w_inner, const float* outer, float w_outer, int n,
                                bool set_a, bool set_b, float* out_a, float* out_b) {
  if (set_a && set_b)
    AddRowPairT<true, true>(inner, w_inner, outer, w_outer, n, out_a, out_b);
  else if (set_a)
    AddRowPairT<true, false>(inner, w_inner, outer, w_outer, n, out_a, out_b);
  else if (set_b)
    AddRowPairT<false, true>(inner, w_inner, outer, w_outer, n, out_a, out_b);
  else
    AddRowPairT<false, false>(inner, w_inner, outer, w_outer, n, out_a, out_b);
}

// Filters output rows [y_begin, y_end) of an image whose output domain is the
// input domain grown by `margin` pixels on every side.  With zero_border the
// input is extended by zeros, otherwise by its edge values.
void FilterBlock(ConstImageView in, const DiskKernel& k, bool zero_border, int margin,
                 ImageView out, int y_begin, int y_end) {
  const int C = in.channels, H = in.height, W = in.width;
  const int R = k.extent;
  const int pad = R + 1;  // S_(a+1) reaches a + 1 <= R + 1 pixels out
  const int out_w = out.width;
  const int n = out_w * C;
  const int max_a = std::max(k.MaxFull() + 1, 0);
  std::vector<float> padded(static_cast<size_t>(out_w + 2 * pad) * C);
  std::vector<float> box(static_cast<size_t>(max_a + 1) * n);
  // each output row is written by the first source row that reaches it and added to after (no zeroing
  // pass); a row no source row reaches is zeroed at the end
  std::vector<char> written(static_cast<size_t>(std::max(y_end - y_begin, 0)), 0);

  for (int yi = y_begin - margin - R; yi < y_end - margin + R; ++yi) {
    if (zero_border && (yi < 0 || yi >= H)) continue;
    const float* src = in.data + static_cast<size_t>(std::clamp(yi, 0, H - 1)) * W * C;
    // the row at x = jx - pad - margin: the image row itself in [0, W), then
    // zeros or the edge pixel repeated
    const int first = pad + margin;  // jx of x = 0
    std::memcpy(padded.data() + static_cast<size_t>(first) * C, src, sizeof(float) * W * C);
    for (int jx = 0; jx < first; ++jx)
      for (int c = 0; c < C; ++c) padded[static_cast<size_t>(jx) * C + c] = zero_border ? 0.0f : src[c];
    for (int jx = first + W; jx < out_w + 2 * pad; ++jx)
      for (int c = 0; c < C; ++c)
        padded[static_cast<size_t>(jx) * C + c] = zero_border ? 0.0f : src[static_cast<size_t>(W - 1) * C + c];
    BoxSums(padded.data(), n, C, pad, max_a, box.data());
    for (int dy = 0; dy <= R; ++dy) {
      const DiskKernel::Row& row = k.rows[dy];
      if (row.w_inner == 0.0f && row.w_outer == 0.0f) continue;
      const float* inner = row.full >= 0 ? box.data() + static_cast<size_t>(row.full) * n : nullptr;
      const float* outer = box.data() + static_cast<size_t>(row.full + 1) * n;
      const int above = yi - dy + margin, below = yi + dy + margin;
      const bool has_above = above >= y_begin && above < y_end;
      const bool has_below = dy > 0 && below >= y_begin && below < y_end;
      if (has_above && has_below) {
        char& set_a = written[above - y_begin];
        char& set_b = written[below - y_begin];
        AddRowPair(inner, row.w_inner, outer, row.w_outer, n, !set_a, !set_b,
                   out.data + static_cast<size_t>(above) * n, out.data + static_cast<size_t>(below) * n);
        set_a = set_b = 1;
      } else if (has_above || has_below) {
        const int y = has_above ? above : below;
        AddRow(inner, row.w_inner, outer, row.w_outer, n, !written[y - y_begin],
               out.data + static_cast<size_t>(y) * n);
        written[y - y_begin] = 1;
      }
    }
  }
  for (int y = y_begin; y < y_end; ++y)
    if (!written[y - y_begin])
      std::fill(out.data + static_cast<size_t>(y) * n, out.data + static_cast<size_t>(y + 1) * n, 0.0f);
}

void CheckShapes(ConstImageView in, ImageView out) {
  DM_CHECK(in.data != nullptr && out.data != nullptr, "image data must not be null");
  DM_CHECK(in.height > 0 && in.width > 0 && in.channels > 0, "image must not be empty");
  DM_CHECK(in.height == out.height && in.width == out.width && in.channels == out.channels,
           "input and output images must have the same shape");
}

void FilterParallel(ConstImageView in, const DiskKernel& k, bool zero_border, int margin,
                    ImageView out, int num_threads) {
  const int threads = std::min(ResolveThreads(num_threads), out.height);
#pragma omp parallel for num_threads(threads) schedule(static, 1)
  for (int t = 0; t < threads; ++t) {
    FilterBlock(in, k, zero_border, margin, out, SplitStart(out.height, threads, t),
                SplitStart(out.height, threads, t + 1));
  }
}

}  // namespace

void DiskFilter(ConstImageView in, const DiskKernel& kernel, ImageView out, int num_threads) {
  CheckShapes(in, out);
  if (kernel.IsIdentity()) {
    std::memcpy(out.data, in.data, sizeof(float) * in.size());
    return;
  }
  FilterParallel(in, kernel, /*zero_border=*/false, /*margin=*/0, out, num_threads);
}

void DiskFilterAdjoint(ConstImageView in, const DiskKernel& kernel, ImageView out,
                       int num_threads) {
  CheckShapes(in, out);
  if (kernel.IsIdentity()) {
    std::memcpy(out.data, in.data, sizeof(float) * in.size());
    return;
  }
  const int R = kernel.extent, H = in.height, W = in.width, C = in.channels;
  const int EH = H + 2 * R, EW = W + 2 * R;
  thread_local std::vector<float> ext_storage;  // reused: large, and page faults are slow
  ext_storage.resize(static_cast<size_t>(EH) * EW * C);
  const float* ext = ext_storage.data();  // (thread_local names differ inside the workers)
  FilterParallel(in, kernel, /*zero_border=*/true, /*margin=*/R,
                 ImageView{ext_storage.data(), EH, EW, C}, num_threads);
  // Fold: every extended pixel goes to the input pixel its clamped index names
  // (each output row gathers its own extended rows, so rows run in parallel).
  const int threads = std::min(ResolveThreads(num_threads), H);
#pragma omp parallel for num_threads(threads) schedule(static)
  for (int y = 0; y < H; ++y) {
    const int row_begin = y == 0 ? 0 : y + R;
    const int row_end = y == H - 1 ? EH : y + R + 1;
    float* dst = out.data + static_cast<size_t>(y) * W * C;
    std::fill(dst, dst + static_cast<size_t>(W) * C, 0.0f);
    for (int Y = row_begin; Y < row_end; ++Y) {
      const float* src = ext + static_cast<size_t>(Y) * EW * C;
      for (int j = 0; j < W * C; ++j) dst[j] += src[R * C + j];
      for (int X = 0; X < R; ++X)
        for (int c = 0; c < C; ++c) dst[c] += src[X * C + c];
      for (int X = W + R; X < EW; ++X)
        for (int c = 0; c < C; ++c) dst[(W - 1) * C + c] += src[X * C + c];
    }
  }
}

}  // namespace dm
