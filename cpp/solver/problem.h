// The matting problem of paper §7 and the entry point that solves it.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/camera.h"
#include "solver/options.h"

namespace dm {

// Trimap codes (any other value of a user trimap means unknown).
constexpr uint8_t kTrimapBackground = 0;
constexpr uint8_t kTrimapForeground = 255;
constexpr uint8_t kTrimapUnknown = 128;

// What is measured: one image per sensor of `rig` (H x W x C, linear,
// interleaved, in the rig's order) and a trimap (H x W).  The pointers must
// stay valid during the solve.
struct MattingInput {
  Rig rig;                          // the rig's weights are used as given
  int height = 0, width = 0, channels = 3;
  std::vector<const float*> images;
  const uint8_t* trimap = nullptr;
  // Optional starting point for the free entries (e.g. the previous video
  // frame's matte): H x W alpha and H x W x C F and B, used at the finest
  // level instead of the estimate (with SolveOptions::start_at_every_level,
  // averaged down to seed every coarser level too).  All null or all set.
  const float* initial_alpha = nullptr;
  const float* initial_fg = nullptr;
  const float* initial_bg = nullptr;
  // Optional H x W start of alpha where the background shows no texture
  // (InitialEstimate::kDefocus), in place of 1/2 or of painting the trusted
  // estimates in (SolveOptions::paint_untextured): there the data barely move alpha,
  // so the start decides (e.g. a colour model's P(foreground | I_P)).
  // Averaged down the pyramid; values in [0, 1].
  const float* untextured_alpha = nullptr;
  // Optional per-pixel weights on each sensor's data rows: empty, or one
  // H x W array per sensor in the rig's order (null: 1 everywhere), values in
  // [0, 1] (CompositeModel::SetPixelWeights).  0 drops the sensor's rows at a
  // pixel it did not see (the border a registration warp moved in, a
  // saturated pixel).  Averaged down the pyramid.  The matrix-free and
  // projected-gradient paths only: SolveMatte refuses path kCeres with them
  // and never picks Ceres itself then.
  std::vector<const float*> pixel_weights;

  // Throws std::invalid_argument for a bad rig, a radius CheckBlurRadius
  // refuses, sizes, non-finite pixel values, pixel weights outside [0, 1] or
  // not one per sensor, or a trimap without unknown pixels.
  void Check() const;
};

// The blur radii a solve accepts on a `height` x `width` frame: finite, >= 0
// and at most a quarter of the shorter side (a larger disk leaves little of
// the frame that constrains alpha, and the solve crawls: 500 px on 96 x 72
// took 172 s).  Throws std::invalid_argument naming `name`, e.g. "rf = 40 px
// is larger than a quarter of the image (18 px)".  Every front end gets this
// through ThreeSensorInput and MattingInput::Check; `pull` calls it before
// its trimap stage (the binding _core.check_blur_radius).
void CheckBlurRadius(const std::string& name, double radius, int height, int width);

struct MattingResult {
  std::vector<float> alpha;  // H x W
  std::vector<float> fg;     // H x W x C, straight (not premultiplied) colour
  std::vector<float> bg;     // H x W x C
  // H x W: the standard deviation of alpha from the data's local Gauss-Newton
  // information at the solution (solver/confidence.h); 0 in known pixels.
  std::vector<float> alpha_sigma;
  double noise_variance = 0.0;  // the sigma_n^2 that alpha_sigma used
  SolveSummary summary;
};

// Minimises the data rows of every sensor plus the regularisation rows over
// alpha, F and B (bounds [0, 1]) in the unknown region and what the data
// needs around it; known pixels stay fixed.  Coarse-to-fine, matrix-free
// Levenberg-Marquardt with block-Jacobi preconditioned CG.  Throws
// std::invalid_argument for bad input or options, or when the solve would
// need more memory than options.memory_limit_bytes allows (solver/memory.h;
// checked before anything large is allocated), and dm::Interrupted
// (solver/interrupt.h) when a stop is requested during the solve.
MattingResult SolveMatte(const MattingInput& input, const SolveOptions& options);

// The three-sensor convenience: images = pinhole, foreground-focused,
// background-focused; rig = Rig::ThreeSensor(rf, rb, options.pinhole_weight).
// Checks rf, rb and options.pinhole_bg_radius with CheckBlurRadius.
MattingInput ThreeSensorInput(const float* pinhole, const float* foreground_focused,
                              const float* background_focused, const uint8_t* trimap, int height,
                              int width, int channels, double rf, double rb,
                              const SolveOptions& options);

}  // namespace dm
