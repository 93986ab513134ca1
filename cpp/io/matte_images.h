// The images of a matte folder (NOTES §4), written by both front ends,
// `defocusmatte pull` (through the bindings) and `defocusmatte-cli solve`;
// each writes its own report.json beside them.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace dm {

// Every file of a matte folder, report.json included: the owned patterns of
// its output manifest (io/output_folder.h, kind "matte").
const std::vector<std::string>& MatteFiles();

// One matte, H x W, all linear: alpha and alpha_sigma one value per pixel,
// foreground, background (straight colour) and the pinhole image three, the
// trimap one byte (0 background, 255 foreground, anything else unknown).
struct MatteLayers {
  int height = 0, width = 0;
  const float* alpha = nullptr;
  const float* foreground = nullptr;
  const float* background = nullptr;
  const float* alpha_sigma = nullptr;
  const float* pinhole = nullptr;
  const uint8_t* trimap = nullptr;
};

// How alpha, foreground, background and rgba are stored.
enum class LayerFormat {
  kPng16,  // alpha.png, foreground.png, background.png, rgba.png: 16-bit (a matte folder)
  kExr32,  // alpha.exr, ... rgba.exr: 32-bit float (video's --format exr)
};

// Writes into the existing folder `dir`: alpha.png (16-bit grey),
// foreground.png and background.png (16-bit), trimap.png (8-bit 0/128/255),
// rgba.png (16-bit, straight colour), preview.png (8-bit sRGB: pinhole |
// trimap | alpha | F over a checkerboard | F over a new background) and
// alpha_sigma.png (16-bit grey, linear, 65535 = 1.0); no preview.png when
// `pinhole` is null (video frames have none).  With LayerFormat::kExr32 the
// four layers are float EXR files instead (the rest stay as above).
// `between` runs after each file (the CLI stops there on Ctrl-C).  Throws
// std::invalid_argument when a file cannot be written.
void WriteMatteImages(const std::string& dir, const MatteLayers& m, const std::function<void()>& between = {},
                      LayerFormat format = LayerFormat::kPng16);

}  // namespace dm
