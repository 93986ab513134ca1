// Ctrl-C in defocusmatte-cli: a stop request checked between the stages of a
// command, so that an interrupted run writes nothing (the staged output folder
// is removed as the stack unwinds) and exits with code 130.
#pragma once

#include <stdexcept>

namespace dm::cli {

// Thrown by ThrowIfInterrupted; main turns it into "interrupted", exit code 130.
class Interrupted : public std::runtime_error {
 public:
  Interrupted() : std::runtime_error("interrupted") {}
};

// Installs the SIGINT handler.  The handler only sets a lock-free atomic flag
// (async-signal-safe); nothing else happens in signal context.  Call once, in
// main, before any work.
void InstallInterruptHandler();

// Whether SIGINT arrived since InstallInterruptHandler.
bool InterruptRequested();

// Throws Interrupted if SIGINT arrived.  Commands call it between stages (after
// reading, after solving, between written files, before Commit).
void ThrowIfInterrupted();

}  // namespace dm::cli
