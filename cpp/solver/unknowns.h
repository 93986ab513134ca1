// The layout of the unknown vector u = [alpha (H x W), F (H x W x C), B (H x W x C)].
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace dm {

struct UnknownLayout {
  int height = 0, width = 0, channels = 3;

  size_t pixels() const { return static_cast<size_t>(height) * width; }
  size_t size() const { return pixels() * (1 + 2 * channels); }
  size_t alpha(size_t i) const { return i; }
  size_t fg(size_t i, int c) const { return pixels() + i * channels + c; }
  size_t bg(size_t i, int c) const { return pixels() * (1 + channels) + i * channels + c; }
  int block_size() const { return 1 + 2 * channels; }
  // Index of the k-th variable of pixel i's block [alpha, F_0.., B_0..].
  size_t block_var(size_t i, int k) const {
    return k == 0 ? alpha(i) : k <= channels ? fg(i, k - 1) : bg(i, k - 1 - channels);
  }
};

// A full-size vector in the layout above plus which entries are free.
struct Unknowns {
  UnknownLayout layout;
  std::vector<float> values;
  std::vector<uint8_t> free;  // 1 where the solver may change the entry

  float* alpha() { return values.data(); }
  float* fg() { return values.data() + layout.pixels(); }
  float* bg() { return values.data() + layout.pixels() * (1 + layout.channels); }
  const float* alpha() const { return values.data(); }
  const float* fg() const { return values.data() + layout.pixels(); }
  const float* bg() const { return values.data() + layout.pixels() * (1 + layout.channels); }
};

}  // namespace dm
