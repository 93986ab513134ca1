#include "cli/interrupt.h"

#include <signal.h>

namespace dm::cli {
namespace {

extern "C" void OnInterrupt(int) { dm::RequestInterrupt(); }

}  // namespace

void InstallInterruptHandler() {
  struct sigaction action {};
  action.sa_handler = OnInterrupt;
  sigemptyset(&action.sa_mask);
  action.sa_flags = SA_RESTART;
  sigaction(SIGINT, &action, nullptr);
}

}  // namespace dm::cli
