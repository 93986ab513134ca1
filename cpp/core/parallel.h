// Thread-count helpers shared by the core and the solver.
#pragma once

namespace dm {

// The number of worker threads to use for `requested` (<= 0 means all cores).
int ResolveThreads(int requested);

// Splits [0, n) into `parts` contiguous ranges; returns the start of range i.
inline int SplitStart(int n, int parts, int i) {
  return static_cast<int>((static_cast<long long>(n) * i) / parts);
}

}  // namespace dm
