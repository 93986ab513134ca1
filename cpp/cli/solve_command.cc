// defocusmatte-cli solve: the C++ twin of `defocusmatte pull --trimap`, without post-processing.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "cli/commands.h"
#include "cli/options.h"
#include "core/check.h"
#include "io/image_io.h"
#include "solver/problem.h"

namespace dm::cli {
namespace {

struct SolveArgs {
  std::string pinhole, foreground, background, trimap, out;
  double rf = 0, rb = 0;
  int threads = 0;
  int max_iterations = SolveOptions().max_iterations;
  bool linear = false, srgb = false, quiet = false;

  Encoding encoding() const { return linear ? Encoding::kLinear : srgb ? Encoding::kSrgb : Encoding::kAuto; }
};

namespace fs = std::filesystem;

// RGB channels of a 3- or 4-channel image.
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
  std::ostringstream s;
  s << "{";
  bool first = true;
  for (const auto& [k, v] : costs) {
    s << (first ? "" : ", ") << "\"" << k << "\": " << v;
    first = false;
  }
  s << "}";
  return s.str();
}

// Writes the matte folder of NOTES §4 into `dir` (a fresh, empty folder).
void WriteOutputs(const fs::path& dir, const MattingResult& r, const Image& pinhole,
                  const std::vector<uint8_t>& trimap, double rf, double rb) {
  const int H = pinhole.height, W = pinhole.width;
  const size_t n = static_cast<size_t>(H) * W;
  WriteImage((dir / "alpha.png").string(), Image{H, W, 1, r.alpha}, 16);
  WriteImage((dir / "foreground.png").string(), Image{H, W, 3, r.fg}, 16);
  WriteImage((dir / "background.png").string(), Image{H, W, 3, r.bg}, 16);
  Image tri{H, W, 1, std::vector<float>(n)};
  for (size_t i = 0; i < n; ++i) tri.pixels[i] = trimap[i] / 255.0f;
  WriteImage((dir / "trimap.png").string(), tri, 8, Encoding::kLinear);
  Image rgba{H, W, 4, std::vector<float>(n * 4)};
  for (size_t i = 0; i < n; ++i) {
    for (int c = 0; c < 3; ++c) rgba.pixels[i * 4 + c] = r.fg[i * 3 + c];
    rgba.pixels[i * 4 + 3] = r.alpha[i];
  }
  WriteImage((dir / "rgba.png").string(), rgba, 16);
  // preview: pinhole | trimap | alpha | F over a checkerboard | F over a new background
  const int gap = 4, panels = 5, PW = panels * W + (panels - 1) * gap;
  Image preview{H, PW, 3, std::vector<float>(static_cast<size_t>(H) * PW * 3, 1.0f)};
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const size_t i = static_cast<size_t>(y) * W + x;
      const float a = r.alpha[i];
      const float checker = ((y / 16 + x / 16) % 2) ? 0.75f : 0.25f;
      const float fresh[3] = {0.15f + 0.6f * x / std::max(W - 1, 1), 0.3f + 0.3f * float(std::sin(M_PI * y / H)),
                              0.7f - 0.5f * y / std::max(H - 1, 1)};
      for (int c = 0; c < 3; ++c) {
        const float values[panels] = {pinhole.pixels[i * 3 + c], SrgbToLinear(trimap[i] / 255.0f),
                                      SrgbToLinear(a), a * r.fg[i * 3 + c] + (1 - a) * checker,
                                      a * r.fg[i * 3 + c] + (1 - a) * fresh[c]};
        for (int p = 0; p < panels; ++p)
          preview.pixels[(static_cast<size_t>(y) * PW + p * (W + gap) + x) * 3 + c] = values[p];
      }
    }
  WriteImage((dir / "preview.png").string(), preview, 8);
  std::ofstream report(dir / "report.json");
  const SolveSummary& s = r.summary;
  size_t unknown = 0;
  for (uint8_t t : trimap) unknown += t != kTrimapForeground && t != kTrimapBackground;
  report << "{\n  \"rf_px\": " << rf << ",\n  \"rb_px\": " << rb << ",\n  \"width\": " << W
         << ",\n  \"height\": " << H << ",\n  \"trimap\": {\"source\": \"user\", \"unknown_share\": "
         << double(unknown) / n << "},\n  \"iterations\": " << s.iterations << ",\n  \"cg_iterations\": "
         << s.cg_iterations << ",\n  \"termination\": \"" << s.termination << "\",\n  \"seconds\": "
         << Json(s.seconds) << ",\n  \"initial_costs\": " << Json(s.initial_costs)
         << ",\n  \"final_costs\": " << Json(s.final_costs) << "\n}\n";
  DM_CHECK(report.good(), "cannot write report.json");
}

int RunSolve(const SolveArgs& a) {
  const Encoding encoding = a.encoding();
  const Image pinhole = ReadRgb(a.pinhole, encoding, "pinhole");
  const Image foreground = ReadRgb(a.foreground, encoding, "foreground");
  const Image background = ReadRgb(a.background, encoding, "background");
  for (const Image* image : {&foreground, &background})
    DM_CHECK(image->height == pinhole.height && image->width == pinhole.width,
             "the three images differ in size: " << pinhole.width << "x" << pinhole.height << " vs "
                                                  << image->width << "x" << image->height);
  DM_CHECK(fs::is_regular_file(a.trimap), "trimap not found: " << a.trimap);
  const Image trimap_image = ReadImage(a.trimap, Encoding::kLinear);
  DM_CHECK(trimap_image.height == pinhole.height && trimap_image.width == pinhole.width,
           "trimap is " << trimap_image.width << "x" << trimap_image.height << " but the images are "
                        << pinhole.width << "x" << pinhole.height);
  const size_t n = static_cast<size_t>(pinhole.height) * pinhole.width;
  std::vector<uint8_t> trimap(n);
  size_t known = 0;
  for (size_t i = 0; i < n; ++i) {
    const long v = std::lround(trimap_image.pixels[i * trimap_image.channels] * 255.0f);
    trimap[i] = v == 0 ? kTrimapBackground : v == 255 ? kTrimapForeground : kTrimapUnknown;
    known += trimap[i] != kTrimapUnknown;
  }
  DM_CHECK(known > 0, "trimap has no known pixels");
  const double rf = a.rf, rb = a.rb;
  const double limit = std::min(pinhole.height, pinhole.width) / 4.0;
  for (double r : {rf, rb})
    DM_CHECK(r <= limit, "radius " << r << " px is larger than a quarter of the image (" << limit << " px)");
  SolveOptions options;
  options.num_threads = a.threads;
  options.max_iterations = a.max_iterations;
  const MattingInput input = ThreeSensorInput(pinhole.pixels.data(), foreground.pixels.data(),
                                              background.pixels.data(), trimap.data(), pinhole.height,
                                              pinhole.width, 3, rf, rb, options);
  const MattingResult result = SolveMatte(input, options);  // checks the trimap's unknown pixels

  // Write into a temporary folder next to --out, then rename: never half-written.
  const fs::path out = fs::absolute(a.out);
  DM_CHECK(fs::is_directory(out.parent_path()), "output folder's parent does not exist: " << out.parent_path());
  DM_CHECK(!fs::exists(out) || fs::is_directory(out), "output path exists and is not a folder: " << out);
  const fs::path temp = out.parent_path() / ("." + out.filename().string() + ".tmp-" + std::to_string(getpid()));
  fs::remove_all(temp);
  fs::create_directory(temp);
  try {
    WriteOutputs(temp, result, pinhole, trimap, rf, rb);
    if (fs::exists(out)) fs::remove_all(out);
    fs::rename(temp, out);
  } catch (...) {
    std::error_code ignored;
    fs::remove_all(temp, ignored);
    throw;
  }
  if (!a.quiet)
    std::printf("matte written to %s (%d iterations, stopped: %s)\n", out.c_str(), result.summary.iterations,
                result.summary.termination.c_str());
  return 0;
}

}  // namespace

Runner AddSolveCommand(CLI::App* command) {
  auto a = std::make_shared<SolveArgs>();
  command->add_option("--pinhole", a->pinhole, "the all-in-focus (pinhole) image")->required()->type_name("FILE");
  command->add_option("--foreground", a->foreground, "the foreground-focused image")->required()->type_name("FILE");
  command->add_option("--background", a->background, "the background-focused image")->required()->type_name("FILE");
  command->add_option("--trimap", a->trimap, "0 = background, 255 = foreground, anything else unknown")
      ->required()->type_name("FILE");
  command->add_option("--rf", a->rf, "blur (px, > 0) of the foreground plane in the background-focused image")
      ->required()->check(PositiveFinite())->type_name("PX");
  command->add_option("--rb", a->rb, "blur (px, > 0) of the background plane in the foreground-focused image")
      ->required()->check(PositiveFinite())->type_name("PX");
  command->add_option("--out", a->out, "the matte folder to write (replaced whole)")
      ->required()->type_name("DIR");
  CLI::Option* linear = command->add_flag("--linear", a->linear, "the images hold linear values");
  CLI::Option* srgb = command->add_flag("--srgb", a->srgb, "the images hold sRGB-encoded values "
                                                           "(default: 8-bit files sRGB, others linear)");
  linear->excludes(srgb);
  command->add_option("--threads", a->threads, "OpenMP threads (0: all cores)")
      ->check(IntAtLeast(0))->capture_default_str();
  command->add_option("--max-iterations", a->max_iterations, "outer Levenberg-Marquardt iterations per level")
      ->check(IntAtLeast(1))->capture_default_str();
  command->add_flag("--quiet", a->quiet, "print nothing on success");
  return [a] { return RunSolve(*a); };
}

}  // namespace dm::cli
