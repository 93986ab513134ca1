#include "core/disk.h"

#include <algorithm>
#include <cmath>

#include "core/check.h"

namespace dm {
namespace {

// Integral over u in [0, x] (x >= 0) of min(t, c(u)), c(u) = sqrt(r^2 - u^2)
// within the disk and 0 beyond it; t >= 0.
double CappedChordIntegral(double r, double t, double x) {
  const auto chord_integral = [r](double u) {  // integral of c over [0, u], u <= r
    return 0.5 * (u * std::sqrt(std::max(r * r - u * u, 0.0)) + r * r * std::asin(std::min(u / r, 1.0)));
  };
  x = std::min(x, r);
  const double crossing = t >= r ? 0.0 : std::sqrt(r * r - t * t);  // c(u) = t there
  if (x <= crossing) return t * x;
  return t * crossing + chord_integral(x) - chord_integral(crossing);
}

// Area of the disk inside the strip [dy - 1/2, dy + 1/2] (dy >= 0) and the
// columns [-x, x].
double StripArea(double r, int dy, double x) {
  if (dy == 0) return 4.0 * CappedChordIntegral(r, 0.5, x);
  return 2.0 * (CappedChordIntegral(r, dy + 0.5, x) - CappedChordIntegral(r, dy - 0.5, x));
}

// sum_dx dx^2 p(dx) / sum_dx p(dx) of the run profile clamp(hw - |dx| + 1/2, 0, 1).
double RunSpread(double hw, int R) {
  double mass = 0.0, moment = 0.0;
  for (int dx = -R; dx <= R; ++dx) {
    const double p = std::clamp(hw - std::abs(dx) + 0.5, 0.0, 1.0);
    mass += p;
    moment += p * dx * dx;
  }
  return moment / mass;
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
    // The disk's area in each pixel of the row (exact), its total and its
    // spread; the run takes the same total and the same spread.
    double mass = 0.0, moment = 0.0;
    for (int dx = 0; dx <= R; ++dx) {
      const double cell = dx == 0 ? StripArea(r, dy, 0.5)  // (both pixels +-dx for dx > 0)
                                  : StripArea(r, dy, dx + 0.5) - StripArea(r, dy, dx - 0.5);
      mass += cell;
      moment += cell * dx * dx;
    }
    if (!(mass > 0.0)) continue;
    double lo = 0.0, hi = R + 0.5;  // the run's spread grows with its half-width
    for (int step = 0; step < 60; ++step) {
      const double mid = 0.5 * (lo + hi);
      (RunSpread(mid, R) < moment / mass ? lo : hi) = mid;
    }
    const double hw = 0.5 * (lo + hi);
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
