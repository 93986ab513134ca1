// Reading and writing images with OpenImageIO (PNG, TIFF, EXR, ...).
#pragma once

#include <string>
#include <vector>

namespace dm {

// How stored values map to linear radiance.
enum class Encoding {
  kAuto,    // 8-bit files are sRGB, 16-bit and float files linear
  kSrgb,    // stored values are sRGB-encoded
  kLinear,  // stored values are linear
};

// An owning interleaved float image (see core/image.h for the layout).
struct Image {
  int height = 0, width = 0, channels = 0;
  std::vector<float> pixels;
};

// sRGB transfer function and its inverse, on [0, 1] (values outside are clamped).
float SrgbToLinear(float v);
float LinearToSrgb(float v);

// Reads `path` as linear floats in [0, 1], colour channels as stored (an alpha
// channel is returned as it is, never multiplied into the colours).  Throws std::invalid_argument with a
// one-line reason when the file is missing, unreadable or holds non-finite values.
Image ReadImage(const std::string& path, Encoding encoding = Encoding::kAuto);

// Writes `image` (linear values, clamped to [0, 1] for integer formats).  With
// 2 or 4 channels the last is alpha and the colours are stored straight.
// bits: 8 or 16 for integer files (8-bit files are sRGB-encoded under kAuto),
// 32 for float (EXR/TIFF).  Writes to a temporary name and renames, so a
// failed write leaves no partial file.  Throws std::invalid_argument on failure.
void WriteImage(const std::string& path, const Image& image, int bits = 16,
                Encoding encoding = Encoding::kAuto);

}  // namespace dm
