#include "core/parallel.h"

#include <algorithm>
#include <thread>

namespace dm {

int ResolveThreads(int requested) {
  const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  return requested > 0 ? std::min(requested, cores) : cores;
}

}  // namespace dm
