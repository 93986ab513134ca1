#include "core/parallel.h"

#include <algorithm>
#include <thread>

namespace dm {

int ResolveThreads(int requested) {
  if (requested > 0) return requested;
  return std::max(1u, std::thread::hardware_concurrency());
}

}  // namespace dm
