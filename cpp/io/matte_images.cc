#include "io/matte_images.h"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "io/image_io.h"

namespace dm {
namespace {

Image Preview(const MatteLayers& m) {
  const int H = m.height, W = m.width;
  const int gap = 4, panels = 5, PW = panels * W + (panels - 1) * gap;
  Image preview{H, PW, 3, std::vector<float>(static_cast<size_t>(H) * PW * 3, 1.0f)};
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const size_t i = static_cast<size_t>(y) * W + x;
      const float a = m.alpha[i];
      const float checker = ((y / 16 + x / 16) % 2) ? 0.75f : 0.25f;
      const float fresh[3] = {0.15f + 0.6f * x / std::max(W - 1, 1), 0.3f + 0.3f * float(std::sin(M_PI * y / H)),
                              0.7f - 0.5f * y / std::max(H - 1, 1)};
      // trimap and alpha are display values: stored linear so that they read as drawn
      for (int c = 0; c < 3; ++c) {
        const float f = m.foreground[i * 3 + c];
        const float values[panels] = {m.pinhole[i * 3 + c], SrgbToLinear(m.trimap[i] / 255.0f), SrgbToLinear(a),
                                      a * f + (1 - a) * checker, a * f + (1 - a) * fresh[c]};
        for (int p = 0; p < panels; ++p)
          preview.pixels[(static_cast<size_t>(y) * PW + p * (W + gap) + x) * 3 + c] = std::clamp(values[p], 0.f, 1.f);
      }
    }
  return preview;
}

}  // namespace

const std::vector<std::string>& MatteFiles() {
  static const std::vector<std::string> files = {"alpha.png", "foreground.png", "background.png", "trimap.png",
                                                 "rgba.png",  "preview.png",    "alpha_sigma.png", "report.json"};
  return files;
}

void WriteMatteImages(const std::string& dir_name, const MatteLayers& m, const std::function<void()>& between,
                      LayerFormat format) {
  const std::filesystem::path dir(dir_name);
  const int H = m.height, W = m.width;
  const size_t n = static_cast<size_t>(H) * W;
  auto write = [&](const std::string& name, Image image, int bits, Encoding encoding = Encoding::kAuto) {
    WriteImage((dir / name).string(), image, bits, encoding);
    if (between) between();
  };
  const bool exr = format == LayerFormat::kExr32;
  const std::string ext = exr ? ".exr" : ".png";
  const int layer_bits = exr ? 32 : 16;
  write("alpha" + ext, Image{H, W, 1, std::vector<float>(m.alpha, m.alpha + n)}, layer_bits);
  write("foreground" + ext, Image{H, W, 3, std::vector<float>(m.foreground, m.foreground + 3 * n)}, layer_bits);
  write("background" + ext, Image{H, W, 3, std::vector<float>(m.background, m.background + 3 * n)}, layer_bits);
  Image tri{H, W, 1, std::vector<float>(n)};
  for (size_t i = 0; i < n; ++i) tri.pixels[i] = m.trimap[i] / 255.0f;
  write("trimap.png", tri, 8, Encoding::kLinear);
  Image rgba{H, W, 4, std::vector<float>(n * 4)};
  for (size_t i = 0; i < n; ++i) {
    for (int c = 0; c < 3; ++c) rgba.pixels[i * 4 + c] = m.foreground[i * 3 + c];
    rgba.pixels[i * 4 + 3] = m.alpha[i];
  }
  write("rgba" + ext, rgba, layer_bits);
  if (m.pinhole) write("preview.png", Preview(m), 8);
  write("alpha_sigma.png", Image{H, W, 1, std::vector<float>(m.alpha_sigma, m.alpha_sigma + n)}, 16,
        Encoding::kLinear);
}

}  // namespace dm
