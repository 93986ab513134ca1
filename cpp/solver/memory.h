// How much memory a solve needs, how much the process may use, and the
// check between the two that SolveMatte makes before it allocates anything
// large.
#pragma once

#include <cstddef>

#include "solver/options.h"

namespace dm {

// Peak bytes SolveMatte allocates for a `height` x `width` x `channels`
// frame with `unknown_pixels` unknown trimap pixels (the caller's images not
// included).  `max_radius`, the largest blur of the rig, matters only where
// the Ceres path may run (its Jacobian grows with the radius squared).  A
// formula from the data structures of the finest level (solve.cc,
// levenberg_marquardt.cc, objective.h, core/model.cc, regularization.h,
// matting_laplacian.cc, ceres_path.cc); it was 0.89-1.19 times the measured
// peak RSS on 120x160 to 480x640 frames, every path (memory.cc).  About
// 1.1-1.5 KB a pixel on the matrix-free path; the Ceres path 8-32 KB an
// unknown pixel at r = 3-6.7.
double EstimateSolveBytes(int height, int width, int channels, size_t unknown_pixels,
                          const SolveOptions& options, double max_radius = 0.0);

// Bytes this process may still allocate: MemAvailable of /proc/meminfo, or
// less where its cgroup v2 memory.max (minus memory.current) is lower.  0
// where neither can be read.
double AvailableMemoryBytes();

// Throws std::invalid_argument when the estimate exceeds
// options.memory_limit_bytes (0: AvailableMemoryBytes()), in one line: "this
// solve needs about 31.2 GB, 22.8 GB is available; solve a smaller frame or
// raise memory_limit_bytes / --max-memory".
void CheckSolveMemory(int height, int width, int channels, size_t unknown_pixels,
                      const SolveOptions& options, double max_radius);

}  // namespace dm
