#include "cli/interrupt.h"

#include <atomic>
#include <signal.h>

namespace dm::cli {
namespace {

std::atomic<bool> g_interrupt_requested{false};
static_assert(std::atomic<bool>::is_always_lock_free, "the SIGINT flag must be lock-free");

extern "C" void OnInterrupt(int) {
  g_interrupt_requested.store(true, std::memory_order_relaxed);
  // TODO(solver-safety): once branch solver-safety (cpp/solver/interrupt.h) is
  // merged, also call dm::RequestInterrupt() here (one atomic store, also
  // async-signal-safe) so that a running SolveMatte stops and throws
  // dm::Interrupted; main.cc then maps dm::Interrupted to exit code 130 like
  // dm::cli::Interrupted.  Until then Ctrl-C takes effect when the solve returns.
}

}  // namespace

void InstallInterruptHandler() {
  struct sigaction action {};
  action.sa_handler = OnInterrupt;
  sigemptyset(&action.sa_mask);
  action.sa_flags = SA_RESTART;
  sigaction(SIGINT, &action, nullptr);
}

bool InterruptRequested() { return g_interrupt_requested.load(std::memory_order_relaxed); }

void ThrowIfInterrupted() {
  if (InterruptRequested()) throw Interrupted();
}

}  // namespace dm::cli
