#include <algorithm>
#include <chrono>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "core/check.h"
#include "solver/ceres_path.h"
#include "solver/confidence.h"
#include "solver/initial.h"
#include "solver/interrupt.h"
#include "solver/levenberg_marquardt.h"
#include "solver/memory.h"
#include "solver/projected_gradient.h"
#include "solver/problem.h"

namespace dm {
namespace {

using Clock = std::chrono::steady_clock;

double Seconds(Clock::time_point since) {
  return std::chrono::duration<double>(Clock::now() - since).count();
}

// One level of the pyramid, owning its images.
struct Level {
  MattingInput input;
  std::vector<std::vector<float>> images;
  std::vector<uint8_t> trimap;
  std::vector<float> start[3];  // alpha, F, B averaged down from a given start (else empty)
  std::vector<float> untextured_alpha;  // averaged down (else empty)
  std::vector<std::vector<float>> pixel_weights;  // per sensor, averaged down (empty: 1 everywhere)

  void Bind() {
    input.images.clear();
    for (auto& image : images) input.images.push_back(image.data());
    input.trimap = trimap.data();
    input.initial_alpha = start[0].empty() ? nullptr : start[0].data();
    input.initial_fg = start[1].empty() ? nullptr : start[1].data();
    input.initial_bg = start[2].empty() ? nullptr : start[2].data();
    input.untextured_alpha = untextured_alpha.empty() ? nullptr : untextured_alpha.data();
    if (!input.pixel_weights.empty())
      for (size_t s = 0; s < pixel_weights.size(); ++s)
        input.pixel_weights[s] = pixel_weights[s].empty() ? nullptr : pixel_weights[s].data();
  }
};

cv::Mat Wrap(const float* data, int H, int W, int C) {
  return cv::Mat(H, W, CV_32FC(C), const_cast<float*>(data));
}

// Half size: images averaged, a trimap pixel known only if all its sources
// agree; with `start`, the level's start is that (the finer level's) averaged.
Level Downsample(const MattingInput& in, const Unknowns* start) {
  Level out;
  const int H = in.height / 2, W = in.width / 2, C = in.channels;
  out.input = in;
  out.input.height = H;
  out.input.width = W;
  for (Sensor& s : out.input.rig.sensors) {
    s.fg_radius /= 2;
    s.bg_radius /= 2;
  }
  auto half = [&](const float* image, int channels) {
    std::vector<float> small(static_cast<size_t>(H) * W * channels);
    cv::Mat dst(H, W, CV_32FC(channels), small.data());
    cv::resize(Wrap(image, in.height, in.width, channels)(cv::Rect(0, 0, 2 * W, 2 * H)), dst, cv::Size(W, H),
               0, 0, cv::INTER_AREA);
    return small;
  };
  for (const float* image : in.images) out.images.push_back(half(image, C));
  if (start) {
    out.start[0] = half(start->alpha(), 1);
    out.start[1] = half(start->fg(), C);
    out.start[2] = half(start->bg(), C);
  }
  if (in.untextured_alpha) out.untextured_alpha = half(in.untextured_alpha, 1);
  out.pixel_weights.resize(in.pixel_weights.size());
  for (size_t s = 0; s < in.pixel_weights.size(); ++s)
    if (in.pixel_weights[s]) out.pixel_weights[s] = half(in.pixel_weights[s], 1);
  out.trimap.resize(static_cast<size_t>(H) * W);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const uint8_t a = in.trimap[(2 * y) * in.width + 2 * x];
      bool same = a == kTrimapForeground || a == kTrimapBackground;
      for (int k = 1; k < 4 && same; ++k) same = in.trimap[(2 * y + k / 2) * in.width + 2 * x + k % 2] == a;
      out.trimap[static_cast<size_t>(y) * W + x] = same ? a : kTrimapUnknown;
    }
  out.Bind();
  return out;
}

// Resizes one plane of u (offset, channels) to the fine layout.
void ResizePlane(const float* src, int h, int w, int C, float* dst, int H, int W) {
  cv::Mat out(H, W, CV_32FC(C), dst);
  cv::resize(Wrap(src, h, w, C), out, cv::Size(W, H), 0, 0, cv::INTER_LINEAR);
}

// fine = estimate + up(coarse - down(estimate)) on the free entries: the coarse
// solution's low frequencies with the fine estimate's detail.
void Prolong(const Unknowns& coarse, Unknowns* fine) {
  const UnknownLayout& cl = coarse.layout;
  const UnknownLayout& fl = fine->layout;
  const int C = fl.channels;
  struct Plane { size_t coarse_offset, fine_offset; int channels; };
  const Plane planes[3] = {{0, 0, 1}, {cl.pixels(), fl.pixels(), C},
                           {cl.pixels() * (1 + C), fl.pixels() * (1 + C), C}};
  for (const Plane& plane : planes) {
    const int ch = plane.channels;
    const float* est = fine->values.data() + plane.fine_offset;
    std::vector<float> down(cl.pixels() * ch), diff(cl.pixels() * ch), up(fl.pixels() * ch);
    cv::Mat down_mat(cl.height, cl.width, CV_32FC(ch), down.data());
    cv::resize(Wrap(est, fl.height, fl.width, ch)(cv::Rect(0, 0, 2 * cl.width, 2 * cl.height)), down_mat,
               cv::Size(cl.width, cl.height), 0, 0, cv::INTER_AREA);
    for (size_t k = 0; k < diff.size(); ++k) diff[k] = coarse.values[plane.coarse_offset + k] - down[k];
    ResizePlane(diff.data(), cl.height, cl.width, ch, up.data(), fl.height, fl.width);
    for (size_t k = 0; k < up.size(); ++k) {
      const size_t idx = plane.fine_offset + k;
      if (fine->free[idx]) fine->values[idx] = std::clamp(fine->values[idx] + up[k], 0.0f, 1.0f);
    }
  }
}

// A level's start: the initial estimate with the level's given start (if any) on the free entries.
Unknowns StartOf(const MattingInput& level, const SolveOptions& options) {
  Unknowns u = InitialUnknowns(level, options);
  if (!level.initial_alpha) return u;
  const size_t n = u.layout.pixels(), C = u.layout.channels;
  for (size_t i = 0; i < n; ++i) {
    if (u.free[u.layout.alpha(i)]) u.values[u.layout.alpha(i)] = std::clamp(level.initial_alpha[i], 0.0f, 1.0f);
    for (size_t c = 0; c < C; ++c) {
      if (u.free[u.layout.fg(i, c)]) u.values[u.layout.fg(i, c)] = std::clamp(level.initial_fg[i * C + c], 0.0f, 1.0f);
      if (u.free[u.layout.bg(i, c)]) u.values[u.layout.bg(i, c)] = std::clamp(level.initial_bg[i * C + c], 0.0f, 1.0f);
    }
  }
  return u;
}

bool UseCeres(const MattingInput& level, const SolveOptions& options, const Unknowns& u) {
  if (options.path == SolverPath::kMatrixFree || !level.pixel_weights.empty()) return false;
  const double bytes = EstimatedJacobianBytes(level, u);
  if (options.path == SolverPath::kCeres) {
    DM_CHECK(bytes <= options.ceres_memory_limit_mb * 1e6,
             "the Ceres path would need about " << static_cast<long long>(bytes / 1e6)
             << " MB for its Jacobian (limit " << options.ceres_memory_limit_mb
             << " MB): use the matrix-free path or a smaller frame");
    return true;
  }
  double max_radius = 0.0;
  for (const Sensor& s : level.rig.sensors) max_radius = std::max({max_radius, s.fg_radius, s.bg_radius});
  return max_radius <= options.ceres_max_radius && bytes <= options.ceres_memory_limit_mb * 1e6;
}

}  // namespace

void CheckBlurRadius(const std::string& name, double radius, int height, int width) {
  DM_CHECK(std::isfinite(radius) && radius >= 0, name << " must be a finite number of pixels >= 0, got " << radius);
  const double limit = std::min(height, width) / 4.0;
  DM_CHECK(height <= 0 || width <= 0 || radius <= limit,
           name << " = " << radius << " px is larger than a quarter of the image (" << limit << " px)");
}

void MattingInput::Check() const {
  rig.Check();
  DM_CHECK(height > 0 && width > 0, "image size must be positive");
  for (const Sensor& s : rig.sensors) {
    const std::string sensor = s.name.empty() ? std::string("a sensor's") : "sensor '" + s.name + "':";
    CheckBlurRadius(sensor + " foreground blur", s.fg_radius, height, width);
    CheckBlurRadius(sensor + " background blur", s.bg_radius, height, width);
  }
  DM_CHECK(channels >= 1 && channels <= 16, "channel count must be in [1, 16]");
  DM_CHECK(images.size() == rig.sensors.size(), "one image per sensor is needed (" << rig.sensors.size()
                                                   << "), got " << images.size());
  DM_CHECK(trimap != nullptr, "a trimap is needed");
  DM_CHECK((initial_alpha == nullptr) == (initial_fg == nullptr) && (initial_fg == nullptr) == (initial_bg == nullptr),
           "a starting point needs alpha, F and B together");
  const size_t n = static_cast<size_t>(height) * width;
  for (const float* image : images) {
    DM_CHECK(image != nullptr, "image data must not be null");
    for (size_t k = 0; k < n * channels; ++k) DM_CHECK(std::isfinite(image[k]), "images hold non-finite values");
  }
  DM_CHECK(pixel_weights.empty() || pixel_weights.size() == rig.sensors.size(),
           "pixel weights must be given for every sensor or none (" << rig.sensors.size() << " sensors), got "
                                                                    << pixel_weights.size());
  for (const float* m : pixel_weights)
    if (m)
      for (size_t k = 0; k < n; ++k)
        DM_CHECK(m[k] >= 0.0f && m[k] <= 1.0f, "pixel weights must lie in [0, 1] (and be finite)");
  if (untextured_alpha)
    for (size_t k = 0; k < n; ++k)
      DM_CHECK(untextured_alpha[k] >= 0.0f && untextured_alpha[k] <= 1.0f,
               "the untextured alpha start must lie in [0, 1] (and be finite)");
  if (initial_alpha) {
    for (size_t k = 0; k < n; ++k) DM_CHECK(std::isfinite(initial_alpha[k]), "the start holds non-finite values");
    for (size_t k = 0; k < n * channels; ++k)
      DM_CHECK(std::isfinite(initial_fg[k]) && std::isfinite(initial_bg[k]), "the start holds non-finite values");
  }
  size_t unknown = 0;
  for (size_t i = 0; i < n; ++i) unknown += trimap[i] != kTrimapForeground && trimap[i] != kTrimapBackground;
  DM_CHECK(unknown > 0, "the trimap has no unknown pixels");
  DM_CHECK(rig.sensors.size() >= 2 || unknown < n, "one sensor and no known pixel: nothing to solve from");
}

MattingInput ThreeSensorInput(const float* pinhole, const float* foreground_focused,
                              const float* background_focused, const uint8_t* trimap, int height,
                              int width, int channels, double rf, double rb, const SolveOptions& options) {
  CheckBlurRadius("rf", rf, height, width);
  CheckBlurRadius("rb", rb, height, width);
  CheckBlurRadius("pinhole_bg_radius", options.pinhole_bg_radius, height, width);
  MattingInput in;
  in.rig = Rig::ThreeSensor(rf, rb, options.pinhole_weight);
  in.rig.sensors[0].bg_radius = options.pinhole_bg_radius;
  in.height = height;
  in.width = width;
  in.channels = channels;
  in.images = {pinhole, foreground_focused, background_focused};
  in.trimap = trimap;
  return in;
}

MattingResult SolveMatte(const MattingInput& input, const SolveOptions& options) {
  options.Check();
  input.Check();
  DM_CHECK(input.pixel_weights.empty() || options.path != SolverPath::kCeres,
           "per-pixel sensor weights need the matrix-free path, not path 'ceres'");
  {
    const size_t n = static_cast<size_t>(input.height) * input.width;
    size_t unknown = 0;
    for (size_t i = 0; i < n; ++i)
      unknown += input.trimap[i] != kTrimapForeground && input.trimap[i] != kTrimapBackground;
    double max_radius = 0.0;
    for (const Sensor& s : input.rig.sensors) max_radius = std::max({max_radius, s.fg_radius, s.bg_radius});
    CheckSolveMemory(input.height, input.width, input.channels, unknown, options, max_radius);
  }
  const auto start = Clock::now();
  MattingResult result;
  SolveSummary& summary = result.summary;

  // The pyramid: level 0 is the input; each further level halves the size.
  // A start seeding every level is averaged down level by level from the
  // finer level's start (its estimate with the start on the free entries).
  const bool seed_levels = input.initial_alpha && options.start_at_every_level;
  const int levels = input.initial_alpha && !seed_levels ? 1 : options.levels;  // else a start replaces the pyramid
  std::vector<Level> coarse;
  std::vector<Unknowns> starts;  // per level when seed_levels
  const MattingInput* finer = &input;
  auto t_start = Clock::now();
  if (seed_levels) starts.push_back(StartOf(input, options));
  for (int k = 1; k < levels; ++k) {
    ThrowIfInterrupted();
    if (std::min(finer->height, finer->width) / 2 < options.min_level_size) break;
    Level level = Downsample(*finer, seed_levels ? &starts.back() : nullptr);
    size_t unknown = 0;
    for (uint8_t t : level.trimap) unknown += t != kTrimapForeground && t != kTrimapBackground;
    if (unknown == 0) break;
    coarse.push_back(std::move(level));
    coarse.back().Bind();
    finer = &coarse.back().input;
    if (seed_levels) starts.push_back(StartOf(*finer, options));
  }
  const double start_seconds = Seconds(t_start);

  Unknowns solution;
  for (int k = static_cast<int>(coarse.size()); k >= 0; --k) {
    const MattingInput& level = k == 0 ? input : coarse[k - 1].input;
    ThrowIfInterrupted();
    auto t0 = Clock::now();
    Unknowns u = seed_levels ? std::move(starts[k]) : StartOf(level, options);
    if (k < static_cast<int>(coarse.size())) Prolong(solution, &u);  // start + up(coarse - down(start))
    if (seed_levels && k == 0) summary.seconds["seed_levels"] = start_seconds;
    summary.seconds["initial_level" + std::to_string(k)] = Seconds(t0);
    t0 = Clock::now();
    SolveSummary level_summary;
    ThrowIfInterrupted();
    if (k == 0) summary.initial_costs = EvaluateTerms(level, options, u);
    if (options.path == SolverPath::kProjectedGradient) {
      MinimizeLevelProjectedGradient(level, options, &u, &level_summary);
      summary.level_paths.insert(summary.level_paths.begin(), "projected_gradient");
    } else if (UseCeres(level, options, u)) {
      MinimizeLevelCeres(level, options, &u, &level_summary);
      summary.level_paths.insert(summary.level_paths.begin(), "ceres");
    } else {
      MinimizeLevel(level, options, k, &u, &level_summary);
      summary.level_paths.insert(summary.level_paths.begin(), "matrix_free");
    }
    summary.seconds["solve_level" + std::to_string(k)] = Seconds(t0);
    summary.iterations += level_summary.iterations;
    summary.cg_iterations += level_summary.cg_iterations;
    summary.termination = level_summary.termination;
    if (k == 0) {
      summary.cost_history = level_summary.cost_history;
      summary.final_costs = EvaluateTerms(level, options, u);
    }
    solution = std::move(u);
  }
  const size_t n = solution.layout.pixels(), C = input.channels;
  result.alpha.assign(solution.alpha(), solution.alpha() + n);
  result.fg.assign(solution.fg(), solution.fg() + n * C);
  result.bg.assign(solution.bg(), solution.bg() + n * C);
  ThrowIfInterrupted();
  const auto t_sigma = Clock::now();
  AlphaSigma sigma = ComputeAlphaSigma(input, options, solution);
  result.alpha_sigma = std::move(sigma.sigma);
  result.noise_variance = sigma.noise_variance;
  summary.seconds["alpha_sigma"] = Seconds(t_sigma);
  summary.seconds["total"] = Seconds(start);
  return result;
}

}  // namespace dm
