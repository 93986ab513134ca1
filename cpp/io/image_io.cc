#include "io/image_io.h"

#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>

#include "core/check.h"

namespace dm {

float SrgbToLinear(float v) {
  v = std::clamp(v, 0.0f, 1.0f);
  return v <= 0.04045f ? v / 12.92f : std::pow((v + 0.055f) / 1.055f, 2.4f);
}

float LinearToSrgb(float v) {
  v = std::clamp(v, 0.0f, 1.0f);
  return v <= 0.0031308f ? v * 12.92f : 1.055f * std::pow(v, 1.0f / 2.4f) - 0.055f;
}

namespace {

bool IsSrgb(Encoding encoding, bool eight_bit) {
  if (encoding == Encoding::kSrgb) return true;
  if (encoding == Encoding::kLinear) return false;
  return eight_bit;
}

}  // namespace

Image ReadImage(const std::string& path, Encoding encoding) {
  // RGB as stored: no premultiplication by an alpha channel on read.
  OIIO::ImageSpec config;
  config.attribute("oiio:UnassociatedAlpha", 1);
  auto input = OIIO::ImageInput::open(path, &config);
  DM_CHECK(input, "cannot read image '" << path << "': " << OIIO::geterror());
  const OIIO::ImageSpec& spec = input->spec();
  DM_CHECK(spec.width > 0 && spec.height > 0 && spec.nchannels > 0,
           "image '" << path << "' is empty");
  DM_CHECK(static_cast<long long>(spec.width) * spec.height <= (1LL << 28),
           "image '" << path << "' is too large");
  Image image;
  image.height = spec.height;
  image.width = spec.width;
  image.channels = spec.nchannels;
  image.pixels.resize(static_cast<size_t>(spec.width) * spec.height * spec.nchannels);
  const bool eight_bit = spec.format == OIIO::TypeDesc::UINT8;
  const bool ok = input->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, image.pixels.data());
  const std::string error = ok ? "" : input->geterror();
  input->close();
  DM_CHECK(ok, "cannot decode image '" << path << "': " << error);
  for (float v : image.pixels)
    DM_CHECK(std::isfinite(v), "image '" << path << "' holds non-finite values");
  if (IsSrgb(encoding, eight_bit)) {
    const int alpha_channel = spec.alpha_channel;
    for (size_t i = 0; i < image.pixels.size(); ++i) {
      if (static_cast<int>(i % image.channels) == alpha_channel) continue;
      image.pixels[i] = SrgbToLinear(image.pixels[i]);
    }
  }
  return image;
}

void WriteImage(const std::string& path, const Image& image, int bits, Encoding encoding) {
  DM_CHECK(image.height > 0 && image.width > 0 && image.channels > 0, "cannot write an empty image");
  DM_CHECK(image.pixels.size() == static_cast<size_t>(image.height) * image.width * image.channels,
           "image buffer does not match its shape");
  DM_CHECK(bits == 8 || bits == 16 || bits == 32, "bits must be 8, 16 or 32");
  const OIIO::TypeDesc format = bits == 8 ? OIIO::TypeDesc::UINT8
                                : bits == 16 ? OIIO::TypeDesc::UINT16 : OIIO::TypeDesc::FLOAT;
  std::vector<float> values(image.pixels);
  const bool srgb = bits != 32 && IsSrgb(encoding, bits == 8);
  const bool has_alpha = image.channels == 4 || image.channels == 2;
  for (size_t i = 0; i < values.size(); ++i) {
    DM_CHECK(std::isfinite(values[i]), "cannot write non-finite values to '" << path << "'");
    const bool is_alpha = has_alpha && static_cast<int>(i % image.channels) == image.channels - 1;
    if (bits != 32) values[i] = std::clamp(values[i], 0.0f, 1.0f);
    if (srgb && !is_alpha) values[i] = LinearToSrgb(values[i]);
  }
  // Keep the extension last so that OpenImageIO picks the format from it.
  const size_t slash = path.find_last_of('/');
  const std::string dir = slash == std::string::npos ? "" : path.substr(0, slash + 1);
  const std::string temp = dir + ".tmp-" + path.substr(dir.size());
  auto output = OIIO::ImageOutput::create(temp);
  DM_CHECK(output, "cannot write '" << path << "': unknown image format");
  OIIO::ImageSpec spec(image.width, image.height, image.channels, format);
  if (has_alpha) {
    spec.alpha_channel = image.channels - 1;
    spec.attribute("oiio:UnassociatedAlpha", 1);  // straight colour: stored as given
  }
  if (!output->open(temp, spec)) {
    const std::string error = output->geterror();
    DM_CHECK(false, "cannot write '" << path << "': " << error);
  }
  const bool ok = output->write_image(OIIO::TypeDesc::FLOAT, values.data());
  const std::string error = ok ? "" : output->geterror();
  output->close();
  if (!ok) {
    std::remove(temp.c_str());
    DM_CHECK(false, "cannot write '" << path << "': " << error);
  }
  DM_CHECK(std::rename(temp.c_str(), path.c_str()) == 0, "cannot move the written image to '" << path << "'");
}

}  // namespace dm
