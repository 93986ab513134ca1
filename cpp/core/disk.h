// The anti-aliased disk kernel of the defocus model (paper §5.1).
#pragma once

#include <vector>

namespace dm {

// disk(r): a normalised, anti-aliased disk of radius `r` pixels, stored as one
// run per row so that filtering costs O(r) per pixel instead of O(r^2).
//
// Row dy carries exactly the disk's area inside the strip [dy-1/2, dy+1/2].
// Within the row the mass is a run of constant weight with one fractional
// pixel at each end; its half-width gives the run the spread (second moment
// over dx) of the disk's exact area per pixel in that row, so the kernel is
// as wide as the disk a ray-traced lens draws on the pixel grid.
// Row dy then reads  w_inner * S_full + w_outer * S_full+1, where S_a is the
// sum of the 2a+1 pixels centred on x (S_-1 = 0).  r < 0.5 gives the impulse.
// The dense form equals reference.disk_kernel in the Python package.
struct DiskKernel {
  struct Row {
    int full = -1;         // half-width a of the run of full weight (-1: none)
    float w_inner = 0.0f;  // weight of the box sum S_a
    float w_outer = 0.0f;  // weight of the box sum S_(a+1)
  };

  double radius = 0.0;    // r in pixels
  int extent = 0;         // R: the kernel is (2R+1) x (2R+1)
  std::vector<Row> rows;  // rows[|dy|] for |dy| = 0..R (the disk is symmetric)

  // Builds disk(r); throws std::invalid_argument unless 0 <= r <= 1024.
  static DiskKernel Make(double r);

  bool IsIdentity() const { return extent == 0; }
  int MaxFull() const;

  // The (2R+1)^2 dense kernel, row-major, for tests and small-radius paths.
  std::vector<float> Dense() const;
};

}  // namespace dm
