#include "core/disk.h"

#include <algorithm>
#include <cmath>

#include "core/check.h"

namespace dm {
namespace {

// Area of the disk of radius r between heights 0 and t, 0 <= t.
double StripArea(double r, double t) {
  t = std::min(t, r);
  return t * std::sqrt(std::max(r * r - t * t, 0.0)) + r * r * std::asin(t / r);
}

}  // namespace

DiskKernel DiskKernel::Make(double r) {
  DM_CHECK(std::isfinite(r) && r >= 0.0 && r <= 1024.0,
           "disk radius must be finite and in [0, 1024] pixels, got " << r);
  DiskKernel k;
  k.radius = r;
  if (r < 0.5) {
    k.rows.push_back(Row{-1, 0.0f, 1.0f});  // S_0 = the pixel itself
    return k;
  }
  const int R = static_cast<int>(std::ceil(r + 0.5)) - 1;
  k.extent = R;
  std::vector<double> inner(R + 1, 0.0), outer(R + 1, 0.0);
  std::vector<int> full(R + 1, -1);
  double total = 0.0;
  for (int dy = 0; dy <= R; ++dy) {
    const double t_in = std::max(dy - 0.5, 0.0);
    if (t_in >= r) continue;
    const double mass = dy == 0 ? 2.0 * StripArea(r, 0.5)
                                : StripArea(r, dy + 0.5) - StripArea(r, dy - 0.5);
    const double hw = std::sqrt(r * r - t_in * t_in);
    // Profile clamp(hw - |dx| + 1/2, 0, 1): full pixels |dx| <= a, then one
    // fractional pixel of weight f on each side.
    const int a = static_cast<int>(std::floor(hw - 0.5));
    const double f = hw - (a + 1) + 0.5;
    double profile_sum = (2 * a + 1) + 2.0 * f;  // a >= 0
    if (a < 0) profile_sum = f;                   // only the centre pixel, weight f
    const double c = mass / profile_sum;
    full[dy] = a;
    inner[dy] = c * (1.0 - f);
    outer[dy] = c * f;
    total += (dy == 0 ? 1.0 : 2.0) * mass;
  }
  for (int dy = 0; dy <= R; ++dy) {
    k.rows.push_back(Row{full[dy], static_cast<float>(inner[dy] / total),
                         static_cast<float>(outer[dy] / total)});
  }
  return k;
}

int DiskKernel::MaxFull() const {
  int m = -1;
  for (const Row& row : rows) m = std::max(m, row.full);
  return m;
}

std::vector<float> DiskKernel::Dense() const {
  const int R = extent, n = 2 * R + 1;
  std::vector<float> dense(static_cast<size_t>(n) * n, 0.0f);
  for (int dy = -R; dy <= R; ++dy) {
    const Row& row = rows[std::abs(dy)];
    for (int dx = -R; dx <= R; ++dx) {
      float w = 0.0f;
      if (std::abs(dx) <= row.full) w += row.w_inner + row.w_outer;
      else if (std::abs(dx) == row.full + 1) w += row.w_outer;
      dense[(dy + R) * n + (dx + R)] = w;
    }
  }
  return dense;
}

}  // namespace dm
