// Convolution with disk(r) in O(r) per pixel, and its exact adjoint.
#pragma once

#include "core/disk.h"
#include "core/image.h"

namespace dm {

// out = in (x) kernel, extending edge values (paper §5.1).  `in` and `out`
// have the same shape and must not overlap.  All channels are filtered
// independently.  Uses `num_threads` threads (<= 0: all cores).
void DiskFilter(ConstImageView in, const DiskKernel& kernel, ImageView out, int num_threads = 0);

// out = adjoint of DiskFilter applied to `in`: the zero-extended (full)
// convolution folded back onto the border pixels.  Equals DiskFilter away
// from the border; exact everywhere, so <DiskFilter(u), v> = <u, adjoint(v)>.
void DiskFilterAdjoint(ConstImageView in, const DiskKernel& kernel, ImageView out,
                       int num_threads = 0);

}  // namespace dm
