#include <algorithm>
#include <chrono>
#include <cstdio>
#include <random>
#include <vector>

#include "cli/commands.h"
#include "core/check.h"
#include "core/model.h"

namespace dm::cli {

// Times SetScene + Residuals + J^T e (composite and exact gradient) on random
// images and prints one JSON line with the median milliseconds.
int RunBenchModel(const std::vector<std::string>& args) {
  const auto options = ParseOptions(args, {"width", "height", "radius", "threads", "repeats"}, {});
  const int W = static_cast<int>(ParseNumber(options, "width", 320));
  const int H = static_cast<int>(ParseNumber(options, "height", 240));
  const double r = ParseNumber(options, "radius", 6.7);
  const int threads = static_cast<int>(ParseNumber(options, "threads", 0));
  const int repeats = static_cast<int>(ParseNumber(options, "repeats", 21));
  DM_CHECK(W > 0 && H > 0 && repeats > 0, "sizes and repeats must be positive");
  const int C = 3;
  const size_t n = static_cast<size_t>(H) * W;
  std::mt19937 rng(1);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  auto random = [&](size_t count) {
    std::vector<float> v(count);
    for (float& x : v) x = u(rng);
    return v;
  };
  std::vector<float> alpha = random(n), fg = random(n * C), bg = random(n * C);
  std::vector<std::vector<float>> images = {random(n * C), random(n * C), random(n * C)};
  std::vector<std::vector<float>> residuals(3, std::vector<float>(n * C));
  std::vector<float> ga(n), gf(n * C), gb(n * C);
  const float* image_ptr[3] = {images[0].data(), images[1].data(), images[2].data()};
  float* res_ptr[3] = {residuals[0].data(), residuals[1].data(), residuals[2].data()};
  const float* res_cptr[3] = {residuals[0].data(), residuals[1].data(), residuals[2].data()};
  CompositeModel model(Rig::ThreeSensor(r, r), H, W, C, threads);
  std::vector<double> ms;
  for (int i = 0; i < repeats + 2; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    model.SetScene(alpha.data(), fg.data(), bg.data());
    model.Residuals(image_ptr, res_ptr);
    model.JacobianTransposeTimes(res_cptr, ga.data(), gf.data(), gb.data());
    const auto t1 = std::chrono::steady_clock::now();
    if (i >= 2) ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
  }
  std::sort(ms.begin(), ms.end());
  std::printf("{\"width\": %d, \"height\": %d, \"radius\": %g, \"threads\": %d, \"median_ms\": %.4f, "
              "\"min_ms\": %.4f}\n", W, H, r, threads, ms[ms.size() / 2], ms.front());
  return 0;
}

}  // namespace dm::cli
