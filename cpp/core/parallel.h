// Thread-count and vectorisation helpers shared by the core and the solver.
#pragma once

// Compiles a hot function twice, for the x86-64-v3 level (AVX2, FMA, BMI2: Intel Haswell, AMD Zen and
// later) and for any x86-64, and picks one when the library loads by the CPU's features.  (Not
// "arch=haswell": GCC dispatches that clone by CPU model, so no AMD processor ever ran it.)
#if defined(__GNUC__) && defined(__x86_64__) && !defined(__clang__)
#define DM_MULTIVERSION __attribute__((target_clones("arch=x86-64-v3", "default")))
#else
#define DM_MULTIVERSION
#endif

namespace dm {

// The number of worker threads to use for `requested`: <= 0 means all cores,
// and more than the cores is clamped to the cores (std::thread::
// hardware_concurrency), so no user value reaches OpenMP or Ceres unbounded
// (10000 threads made libgomp abort the process under a memory limit).
// Every thread count of the core and the solver goes through here.
int ResolveThreads(int requested);

// Whether the hot loops (DM_MULTIVERSION) run their clone with fused multiply-adds (x86-64-v3), as
// the dispatch chose on this CPU: a multiply-add that rounds differently when fused tells.
bool HotLoopsFuseMultiplyAdd();

// Splits [0, n) into `parts` contiguous ranges; returns the start of range i.
inline int SplitStart(int n, int parts, int i) {
  return static_cast<int>((static_cast<long long>(n) * i) / parts);
}

}  // namespace dm
