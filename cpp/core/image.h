// Non-owning views of interleaved float images.
#pragma once

#include <cstddef>

namespace dm {

// Row-major, channel-interleaved, contiguous: pixel (y, x) channel c lives at
// data[(y * width + x) * channels + c].
struct ImageView {
  float* data = nullptr;
  int height = 0;
  int width = 0;
  int channels = 1;
  size_t size() const { return static_cast<size_t>(height) * width * channels; }
};

struct ConstImageView {
  const float* data = nullptr;
  int height = 0;
  int width = 0;
  int channels = 1;
  ConstImageView() = default;
  ConstImageView(const float* d, int h, int w, int c) : data(d), height(h), width(w), channels(c) {}
  ConstImageView(const ImageView& v)  // NOLINT: implicit by design
      : data(v.data), height(v.height), width(v.width), channels(v.channels) {}
  size_t size() const { return static_cast<size_t>(height) * width * channels; }
};

}  // namespace dm
