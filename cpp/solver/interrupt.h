// Stopping a running solve from outside: Ctrl-C, a cancel button, a caller's
// deadline.
//
// The solver asks InterruptRequested() between Levenberg-Marquardt steps, CG
// iterations, Ceres iterations and the rows of the longer set-up loops (the
// matting Laplacian, the regularisation rows, the Ceres problem), always on
// the thread that called SolveMatte and outside OpenMP regions; when it says
// yes the solve throws dm::Interrupted and frees what it allocated.  Measured
// at 640 x 480 (2 cores, 24 request times over the whole solve, default and
// pull's options): the matrix-free and projected-gradient paths stop within
// 0.035 s of the request.  The Ceres path stops at its next iteration only
// (its CG has no hook): up to 1.4 s at 320 x 240 with 7.8k unknown pixels.
//
// Two sources, either is enough:
//   - RequestInterrupt(): a process-wide flag, async-signal-safe (one
//     lock-free atomic store), so a SIGINT handler may call it.  It stays set,
//     stopping every solve in every thread, until ClearInterrupt().
//   - a poll installed with ScopedInterruptPoll: a callback of the installing
//     thread only (thread-local), run at most every kPollInterval, that returns
//     true to stop.  The Python binding installs one that runs the Python
//     signal handlers (PyErr_CheckSignals), so KeyboardInterrupt stops a solve
//     while a handler that does not raise lets it finish.
//
// A command-line front end needs only:
//   std::signal(SIGINT, [](int) { dm::RequestInterrupt(); });
//   try { ... SolveMatte(...) ... } catch (const dm::Interrupted&) { return 130; }
#pragma once

#include <chrono>
#include <functional>
#include <stdexcept>

namespace dm {

// Thrown by SolveMatte (and every minimiser) when a stop was requested.  Not
// a std::invalid_argument: nothing was wrong with the input.
class Interrupted : public std::runtime_error {
 public:
  Interrupted() : std::runtime_error("the solve was interrupted") {}
};

// Sets / clears the process-wide request.  Both are async-signal-safe.
void RequestInterrupt() noexcept;
void ClearInterrupt() noexcept;

// How often, at most, an installed poll is called.
constexpr std::chrono::milliseconds kPollInterval{25};

// Installs `poll` for the calling thread for the lifetime of this object (the
// previous poll comes back after it; nest them, destroy on the same thread).  Once the poll has returned true,
// InterruptRequested() stays true on this thread until the object goes.
class ScopedInterruptPoll {
 public:
  explicit ScopedInterruptPoll(std::function<bool()> poll);
  ~ScopedInterruptPoll();
  ScopedInterruptPoll(const ScopedInterruptPoll&) = delete;
  ScopedInterruptPoll& operator=(const ScopedInterruptPoll&) = delete;

 private:
  struct InterruptPollState* self_;
  InterruptPollState* previous_;
};

// True when the flag is set or this thread's poll said stop (polls it if the
// last call is kPollInterval old).  Call from the solving thread only, never
// inside an OpenMP region.
bool InterruptRequested();

// Throws Interrupted when InterruptRequested().
inline void ThrowIfInterrupted() {
  if (InterruptRequested()) throw Interrupted();
}

}  // namespace dm
