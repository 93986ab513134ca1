// Ctrl-C in defocusmatte-cli: SIGINT requests a stop (solver/interrupt.h), which
// the solver polls between its steps and the commands check between their
// stages (dm::ThrowIfInterrupted), so an interrupted run writes nothing (the
// staged output folder is removed as the stack unwinds) and exits with 130.
#pragma once

#include "solver/interrupt.h"

namespace dm::cli {

// Installs the SIGINT handler; it only calls dm::RequestInterrupt (one
// lock-free atomic store, async-signal-safe).  Call once, in main, before any work.
void InstallInterruptHandler();

}  // namespace dm::cli
