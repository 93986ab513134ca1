#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <memory>
#include <random>
#include <vector>

#include "cli/commands.h"
#include "cli/options.h"
#include "core/model.h"

namespace dm::cli {
namespace {

struct BenchModelArgs {
  int width = 320, height = 240, threads = 0, repeats = 21;
  double radius = 6.7;
};

// Times SetScene + Residuals + J^T e (composite and exact gradient) on random
// images and prints one JSON line with the median milliseconds.
int RunBenchModel(const BenchModelArgs& a) {
  const int W = a.width, H = a.height, C = 3;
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
  CompositeModel model(Rig::ThreeSensor(a.radius, a.radius), H, W, C, a.threads);
  std::vector<double> ms;
  for (int i = 0; i < a.repeats + 2; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    model.SetScene(alpha.data(), fg.data(), bg.data());
    model.Residuals(image_ptr, res_ptr);
    model.JacobianTransposeTimes(res_cptr, ga.data(), gf.data(), gb.data());
    const auto t1 = std::chrono::steady_clock::now();
    if (i >= 2) ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
  }
  std::sort(ms.begin(), ms.end());
  std::printf("{\"width\": %d, \"height\": %d, \"radius\": %g, \"threads\": %d, \"median_ms\": %.4f, "
              "\"min_ms\": %.4f}\n", W, H, a.radius, a.threads, ms[ms.size() / 2], ms.front());
  return 0;
}

}  // namespace

Runner AddBenchModelCommand(CLI::App* command) {
  auto a = std::make_shared<BenchModelArgs>();
  command->add_option("--width", a->width, "image width (px)")->check(IntAtLeast(1))->capture_default_str();
  command->add_option("--height", a->height, "image height (px)")->check(IntAtLeast(1))->capture_default_str();
  command->add_option("--radius", a->radius, "blur radius of both planes (px, > 0)")
      ->check(PositiveFinite())->type_name("PX")->capture_default_str();
  command->add_option("--threads", a->threads, "OpenMP threads (0: all cores)")
      ->check(IntAtLeast(0))->capture_default_str();
  command->add_option("--repeats", a->repeats, "timed repetitions (after 2 warm-ups)")
      ->check(IntAtLeast(1))->capture_default_str();
  return [a] { return RunBenchModel(*a); };
}

}  // namespace dm::cli
