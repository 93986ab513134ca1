#include "solver/interrupt.h"

#include <atomic>
#include <utility>

namespace dm {

struct InterruptPollState {
  std::function<bool()> poll;
  std::chrono::steady_clock::time_point last;
  bool stopped = false;
};

namespace {

std::atomic<bool> requested{false};
static_assert(std::atomic<bool>::is_always_lock_free, "RequestInterrupt must be usable in a signal handler");

thread_local InterruptPollState* current = nullptr;

}  // namespace

void RequestInterrupt() noexcept { requested.store(true, std::memory_order_relaxed); }
void ClearInterrupt() noexcept { requested.store(false, std::memory_order_relaxed); }

ScopedInterruptPoll::ScopedInterruptPoll(std::function<bool()> poll)
    : self_(new InterruptPollState{std::move(poll), std::chrono::steady_clock::now(), false}), previous_(current) {
  current = self_;
}

ScopedInterruptPoll::~ScopedInterruptPoll() {
  current = previous_;
  delete self_;
}

bool InterruptRequested() {
  if (requested.load(std::memory_order_relaxed)) return true;
  InterruptPollState* state = current;
  if (state == nullptr || !state->poll) return false;
  if (state->stopped) return true;
  const auto now = std::chrono::steady_clock::now();
  if (now - state->last < kPollInterval) return false;
  state->last = now;
  state->stopped = state->poll();
  return state->stopped;
}

}  // namespace dm
