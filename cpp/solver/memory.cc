#include "solver/memory.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>

#include "core/check.h"

namespace dm {
namespace {

// Bytes per pixel (frame) and per unknown pixel (free) at the finest level of
// the three-sensor rig, from the data structures; K = 1 + 2C entries a pixel.
//
// Checked against peak RSS (VmHWM after clear_refs, minus RSS before the
// solve, the images already allocated; 2 cores, 2026-12-16) with
//   benchmarks/adhoc/solve_memory.py H W SHARE R '{options}' ...
// (noise scene, the top SHARE of the rows unknown); estimate / measured:
//   matrix-free, defaults, r 6.7:  320x240 share 1.00: 1482 / 1336 B/px, 0.25: 1095 / 971
//                                  640x480 share 1.00: 1482 / 1329 B/px, 0.25: 1095 / 944
//   r 3, all unknown (the test):   256x192 1.14, 384x288 1.17, 640x480 1.17
//   projected gradient, r 3:       256x192 1.01, 384x288 1.06, 640x480 0.97
//   matting_laplacian 0.1, r 3:    256x192 1.05, 384x288 1.07, 640x480 1.17;
//                        r 6.7:    320x240 share 0.25: 1145 / 1039 B/px
//   Ceres, levels 1, 160x120:      r 3 share 0.25: 8272 / 9337 B/px, 0.50: 16097 / 16667;
//                                  r 6.7 share 0.25: 32301 / 27141
struct Footprint {
  double frame = 0.0, free = 0.0;
};

constexpr int kSensors = 3;
constexpr double kF = sizeof(float);

// Disk support (pixels) of a blur radius, as the Ceres data rows see it.
double Support(double r) { return r < 0.5 ? 1.0 : 3.14159265 * (r + 0.5) * (r + 0.5) + 1.0; }

}  // namespace

double EstimateSolveBytes(int height, int width, int channels, size_t unknown_pixels,
                          const SolveOptions& options, double max_radius) {
  DM_CHECK(height > 0 && width > 0 && channels >= 1 && channels <= 16, "bad frame size for a memory estimate");
  const double n = static_cast<double>(height) * width;
  const double unknown = std::min(static_cast<double>(unknown_pixels), n);
  const double C = channels, K = 1 + 2 * C;
  const RegularizationWeights& w = options.regularization;

  const double unknowns = (kF + 1) * K;                    // values + free flags
  const double data_rows = 2 * kSensors * C * kF;          // residuals and J p per sensor
  const double reg_weights = 2 * K * kF;                   // right / down weight sums
  // The model: the scene, and per blur (two each of h and g) its filtered planes and the
  // work, accumulator and adjoint planes of the products; the filter's padded copy.
  const double blur_planes = 2 * (C + 1) + 2 * C;
  const double model = K * kF + kF * (C + 1) + 4 * kF * blur_planes + kF * (C + 1);
  const double coarse = options.levels > 1 ? (kSensors * C * kF + 1 + unknowns) / 3 : 0.0;  // n/4 + n/16 ..
  const double target = w.background_frequency > 0 ? C * kF : 0.0;
  const double pair_rows = 2 * K + (w.background_frequency > 0 ? 2 * C : 0.0);  // right and down rows
  const double rows = pair_rows * (20 + 2 * kF) + (w.discrimination > 0 ? 8 : 0);  // PairRow, r and J p
  const double setup_frame = unknowns + data_rows + reg_weights + model + coarse + target;

  Footprint minimiser;
  if (options.path == SolverPath::kProjectedGradient) {
    minimiser.frame = setup_frame + 4 * K * kF;  // g, d, trial, best
    minimiser.free = rows;
  } else {
    const double cg = 8 * K * kF + K;                      // g x r z p q trial diag, active
    const double blocks = K * K * kF + K * kF + 2 * (C + 1) * kF + 2 * kF;  // blocks + BlockDiagonal's temporaries
    const double preconditioner = K * (K + 1) / 2 * kF + 4;
    minimiser.frame = setup_frame + cg + blocks;
    minimiser.free = rows + preconditioner;
  }
  double bytes = minimiser.frame * n + minimiser.free * unknown;
  if (w.matting_laplacian > 0) {
    const double matrix = 25 * 2 * kF;                     // about 25 entries a row, value + index
    const double triplets = 81 * 3 * kF;                   // one 9 x 9 window per free pixel
    const double unsummed = 81 * 2 * kF;                   // setFromTriplets' copy before summing
    bytes = std::max(bytes + matrix * unknown,             // while minimising
                     setup_frame * n + (rows + triplets + unsummed + matrix) * unknown);  // building L
  }

  // The Ceres path, where it would run: its Jacobian (values + the CRS copy)
  // and the residual blocks around it.
  const double lens = Support(max_radius), pinhole = Support(options.pinhole_bg_radius);
  const double jacobian = (2 * lens + pinhole) * C * K * sizeof(double) * 2;
  const bool ceres_fits = jacobian * unknown <= options.ceres_memory_limit_mb * 1e6;
  const bool ceres = options.path == SolverPath::kCeres ||
                     (options.path == SolverPath::kAuto && max_radius <= options.ceres_max_radius && ceres_fits);
  if (ceres) bytes = std::max(bytes, setup_frame * n + (1.15 * jacobian + rows) * unknown);
  return bytes;
}

double AvailableMemoryBytes() {
  double available = std::numeric_limits<double>::infinity();
  {
    std::ifstream meminfo("/proc/meminfo");
    std::string key;
    double kb;
    std::string unit;
    while (meminfo >> key >> kb) {
      std::getline(meminfo, unit);
      if (key == "MemAvailable:") {
        available = kb * 1024.0;
        break;
      }
    }
  }
  // cgroup v2: this process's group (from /proc/self/cgroup "0::/path"), else the mount's root.
  std::string group;
  {
    std::ifstream cgroup("/proc/self/cgroup");
    std::string line;
    while (std::getline(cgroup, line))
      if (line.rfind("0::", 0) == 0) group = line.substr(3);
  }
  for (const std::string& dir : {"/sys/fs/cgroup" + group, std::string("/sys/fs/cgroup")}) {
    std::ifstream max_file(dir + "/memory.max"), current_file(dir + "/memory.current");
    std::string max_text;
    double current = 0.0;
    if (!(max_file >> max_text)) continue;
    if (max_text != "max" && (current_file >> current)) {
      available = std::min(available, std::max(0.0, std::stod(max_text) - current));
    }
    break;
  }
  return std::isfinite(available) ? available : 0.0;
}

void CheckSolveMemory(int height, int width, int channels, size_t unknown_pixels, const SolveOptions& options,
                      double max_radius) {
  const double needed = EstimateSolveBytes(height, width, channels, unknown_pixels, options, max_radius);
  const bool automatic = options.memory_limit_bytes <= 0;
  const double limit = automatic ? AvailableMemoryBytes() : options.memory_limit_bytes;
  if (automatic && limit <= 0) return;  // nothing known about the memory: no refusal
  auto gb = [](double bytes) {
    char text[32];
    std::snprintf(text, sizeof text, bytes < 1e8 ? "%.3f GB" : "%.1f GB", bytes / 1e9);
    return std::string(text);
  };
  DM_CHECK(needed <= limit, "this " << width << "x" << height << " solve needs about " << gb(needed) << ", "
                                    << gb(limit) << (automatic ? " is available" : " is allowed (memory_limit_bytes)")
                                    << "; solve a smaller frame or raise memory_limit_bytes / --max-memory");
}

}  // namespace dm
