// defocusmatte-cli solve: the C++ twin of `defocusmatte pull --trimap`, without post-processing.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include "cli/commands.h"
#include "cli/interrupt.h"
#include "cli/json.h"
#include "cli/matte_folder.h"
#include "cli/options.h"
#include "core/check.h"
#include "io/output_folder.h"

namespace dm::cli {
namespace {

struct SolveArgs {
  std::string pinhole, foreground, background, trimap, out;
  std::string preset = "camera";  // SolvePreset by name: "camera" (pull's) or "model"
  double rf = 0, rb = 0;
  double pinhole_bg_radius = 0;  // the pinhole image's own background blur (px)
  int threads = 0;
  int max_iterations = SolveOptions().max_iterations;
  double max_memory_gb = 0;  // 0: the memory available to the process
  bool linear = false, srgb = false, overwrite = false, quiet = false, verbose = false;

  Encoding encoding() const { return linear ? Encoding::kLinear : srgb ? Encoding::kSrgb : Encoding::kAuto; }
};

std::string FileRecord(const std::string& path) {
  std::error_code error;
  const auto bytes = std::filesystem::file_size(path, error);
  return "{\"path\": " + JsonString(path) + ", \"bytes\": " + (error ? "null" : std::to_string(bytes)) + "}";
}

ReportFields CommandReport(const SolveArgs& a) {
  const char* encoding = a.linear ? "linear" : a.srgb ? "srgb" : "auto";
  return {{"version", JsonString(DM_VERSION)},
          {"command", "{\"name\": \"solve\", \"encoding\": " + JsonString(encoding) + ", \"rf\": " +
                          JsonNumber(a.rf) + ", \"rb\": " + JsonNumber(a.rb) + ", \"preset\": " +
                          JsonString(a.preset) + ", \"pinhole_bg_radius\": " + JsonNumber(a.pinhole_bg_radius) +
                          ", \"threads\": " +
                          std::to_string(a.threads) + ", \"max_iterations\": " +
                          std::to_string(a.max_iterations) + "}"},
          {"inputs", "{\"pinhole\": " + FileRecord(a.pinhole) + ", \"foreground\": " +
                         FileRecord(a.foreground) + ", \"background\": " + FileRecord(a.background) +
                         ", \"trimap\": " + FileRecord(a.trimap) + "}"}};
}

int RunSolve(const SolveArgs& a) {
  OutputFolderOptions out;
  out.kind = "matte";
  out.owned = MatteFiles();
  out.inputs = {a.pinhole, a.foreground, a.background, a.trimap};
  out.overwrite = a.overwrite;
  CheckOutputFolder(a.out, out);  // before any work
  const SolveInputs in = ReadSolveInputs(a.pinhole, a.foreground, a.background, a.trimap, a.encoding());
  CheckBlurRadius("rf", a.rf, in.pinhole.height, in.pinhole.width);  // the solver's own rule, before any work
  CheckBlurRadius("rb", a.rb, in.pinhole.height, in.pinhole.width);
  ThrowIfInterrupted();

  SolveOptions options = PresetOptions(a.preset == "model" ? SolvePreset::kModel : SolvePreset::kCamera);
  options.pinhole_bg_radius = a.pinhole_bg_radius;
  options.num_threads = a.threads;
  options.max_iterations = a.max_iterations;
  options.memory_limit_bytes = a.max_memory_gb * 1e9;
  options.log_iterations = a.verbose;
  options.log = [](const std::string& line) { std::fprintf(stderr, "defocusmatte-cli solve: %s\n", line.c_str()); };
  const MattingInput input =
      ThreeSensorInput(in.pinhole.pixels.data(), in.foreground.pixels.data(), in.background.pixels.data(),
                       in.trimap.data(), in.pinhole.height, in.pinhole.width, 3, a.rf, a.rb, options);
  const MattingResult result = SolveMatte(input, options);  // checks the trimap's unknown pixels
  ThrowIfInterrupted();

  StagedOutputFolder folder(a.out, out);  // removed again unless committed
  WriteMatteFolder(folder.path(), result, in, a.rf, a.rb, CommandReport(a));
  folder.Commit();
  if (!a.quiet)
    std::printf("matte written to %s (%d iterations, stopped: %s)\n", folder.dest().c_str(),
                result.summary.iterations, result.summary.termination.c_str());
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
  command->add_option("--preset", a->preset, "solver options: camera (those of `defocusmatte pull`) or model "
                                             "(the solver's defaults, for the filter model's exact data)")
      ->check(CLI::IsMember({"camera", "model"}))->capture_default_str();
  command->add_option("--pinhole-bg-radius", a->pinhole_bg_radius,
                      "blur (px, >= 0) of the background in the pinhole image (what pull derives from "
                      "CAMERA.json's pinhole_fnumber)")
      ->check(CLI::Range(0.0, 1024.0))->capture_default_str()->type_name("PX");
  command->add_option("--out", a->out, "the matte folder to write (new, empty, or a previous matte with --overwrite)")
      ->required()->type_name("DIR");
  command->add_flag("--overwrite", a->overwrite, "replace a previous output of defocusmatte at --out");
  CLI::Option* linear = command->add_flag("--linear", a->linear, "the images hold linear values");
  CLI::Option* srgb = command->add_flag("--srgb", a->srgb, "the images hold sRGB-encoded values "
                                                           "(default: 8-bit files sRGB, others linear)");
  linear->excludes(srgb);
  command->add_option("--threads", a->threads, "OpenMP threads (0: all cores)")
      ->check(IntAtLeast(0))->capture_default_str();
  command->add_option("--max-iterations", a->max_iterations, "outer Levenberg-Marquardt iterations per level")
      ->check(IntAtLeast(1))->capture_default_str();
  command->add_option("--max-memory", a->max_memory_gb,
                      "refuse a solve estimated to need more than this many GB (default: what is available)")
      ->check(PositiveFinite())->type_name("GB");
  command->add_flag("--quiet", a->quiet, "print nothing on success");
  command->add_flag("--verbose", a->verbose, "one line per solver step on stderr");
  return [a] { return RunSolve(*a); };
}

}  // namespace dm::cli
