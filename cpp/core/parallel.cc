#include "core/parallel.h"

#include <algorithm>
#include <thread>

namespace dm {

int ResolveThreads(int requested) {
  const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  return requested > 0 ? std::min(requested, cores) : cores;
}

// (1 + 2^-12)^2 - (1 + 2^-11) is 2^-24 fused, 0 when the product is rounded first.
DM_MULTIVERSION bool HotLoopsFuseMultiplyAdd() {
  volatile float a = 1.0f + 0x1p-12f, c = -(1.0f + 0x1p-11f);
  const float x = a, z = c;
  return x * x + z != 0.0f;
}

}  // namespace dm
