#include "cli/matte_folder.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "cli/interrupt.h"
#include "cli/json.h"
#include "core/check.h"
#include "io/matte_images.h"

namespace dm::cli {
namespace {

namespace fs = std::filesystem;

Image ReadRgb(const std::string& path, Encoding encoding, const char* what) {
  DM_CHECK(fs::is_regular_file(path), what << " image not found: " << path);
  Image image = ReadImage(path, encoding);
  DM_CHECK(image.channels == 3 || image.channels == 4,
           what << " image must be RGB, got " << image.channels << " channel(s): " << path);
  if (image.channels == 4) {
    Image rgb{image.height, image.width, 3, {}};
    rgb.pixels.reserve(static_cast<size_t>(image.height) * image.width * 3);
    for (size_t i = 0; i < image.pixels.size(); i += 4)
      rgb.pixels.insert(rgb.pixels.end(), image.pixels.begin() + i, image.pixels.begin() + i + 3);
    return rgb;
  }
  return image;
}

std::string Json(const TermCosts& costs) {
  std::string s = "{";
  for (const auto& [k, v] : costs) s += (s.size() > 1 ? ", " : "") + JsonString(k) + ": " + JsonNumber(v);
  return s + "}";
}

}  // namespace

SolveInputs ReadSolveInputs(const std::string& pinhole, const std::string& foreground,
                            const std::string& background, const std::string& trimap, Encoding encoding) {
  SolveInputs in;
  in.pinhole = ReadRgb(pinhole, encoding, "pinhole");
  in.foreground = ReadRgb(foreground, encoding, "foreground");
  in.background = ReadRgb(background, encoding, "background");
  const int H = in.pinhole.height, W = in.pinhole.width;
  for (const Image* image : {&in.foreground, &in.background})
    DM_CHECK(image->height == H && image->width == W, "the three images differ in size: " << W << "x" << H
                                                          << " vs " << image->width << "x" << image->height);
  DM_CHECK(fs::is_regular_file(trimap), "trimap not found: " << trimap);
  const Image t = ReadImage(trimap, Encoding::kLinear);
  DM_CHECK(t.height == H && t.width == W,
           "trimap is " << t.width << "x" << t.height << " but the images are " << W << "x" << H);
  const size_t n = static_cast<size_t>(H) * W;
  in.trimap.resize(n);
  // defocusmatte.trimap.read_trimap's rule: a share of full scale rounded to 8 bits, 0 background,
  // 255 foreground, else unknown (a float file whose maximum exceeds 1 holds 0..255)
  float top = 0;
  for (size_t i = 0; i < n; ++i) {
    const float v = t.pixels[i * t.channels];
    DM_CHECK(std::isfinite(v), "trimap holds NaN or infinite values: " << trimap);
    top = std::max(top, v);
  }
  const double scale = top > 1.0f ? 1.0 : 255.0;
  size_t known = 0;
  for (size_t i = 0; i < n; ++i) {
    const long v = std::lround(t.pixels[i * t.channels] * scale);
    in.trimap[i] = v == 0 ? kTrimapBackground : v == 255 ? kTrimapForeground : kTrimapUnknown;
    known += in.trimap[i] != kTrimapUnknown;
  }
  DM_CHECK(known > 0, "trimap has no known pixels");
  return in;
}

void WriteMatteFolder(const std::string& dir_name, const MattingResult& r, const SolveInputs& in, double rf,
                      double rb, const ReportFields& extra) {
  const fs::path dir(dir_name);
  const int H = in.pinhole.height, W = in.pinhole.width;
  const size_t n = static_cast<size_t>(H) * W;
  MatteLayers layers;
  layers.height = H;
  layers.width = W;
  layers.alpha = r.alpha.data();
  layers.foreground = r.fg.data();
  layers.background = r.bg.data();
  layers.alpha_sigma = r.alpha_sigma.data();
  layers.pinhole = in.pinhole.pixels.data();
  layers.trimap = in.trimap.data();
  WriteMatteImages(dir.string(), layers, [] { ThrowIfInterrupted(); });

  const SolveSummary& s = r.summary;
  size_t unknown = 0;
  double sigma_sum = 0.0;
  for (size_t i = 0; i < n; ++i) {
    unknown += in.trimap[i] == kTrimapUnknown;
    if (in.trimap[i] == kTrimapUnknown && i < r.alpha_sigma.size()) sigma_sum += r.alpha_sigma[i];
  }
  ReportFields fields = extra;
  fields.insert(fields.end(), {
      {"rf_px", JsonNumber(rf)},
      {"rb_px", JsonNumber(rb)},
      {"width", std::to_string(W)},
      {"height", std::to_string(H)},
      {"trimap", "{\"source\": \"user\", \"unknown_share\": " + JsonNumber(double(unknown) / n) + "}"},
      {"iterations", std::to_string(s.iterations)},
      {"cg_iterations", std::to_string(s.cg_iterations)},
      {"termination", JsonString(s.termination)},
      {"seconds", Json(s.seconds)},
      {"initial_costs", Json(s.initial_costs)},
      {"final_costs", Json(s.final_costs)},
      {"alpha_sigma", "{\"noise_sigma\": " + JsonNumber(std::sqrt(std::max(r.noise_variance, 0.0))) +
                          ", \"mean_unknown\": " + JsonNumber(unknown ? sigma_sum / unknown : 0.0) + "}"},
  });
  std::ofstream report(dir / "report.json");
  report << "{";
  for (size_t i = 0; i < fields.size(); ++i)
    report << (i ? ",\n  " : "\n  ") << JsonString(fields[i].first) << ": " << fields[i].second;
  report << "\n}\n";
  report.close();
  DM_CHECK(report.good(), "cannot write " << (dir / "report.json").string());
}

}  // namespace dm::cli
