#include "cli/commands.h"
#include "core/check.h"

namespace dm::cli {

int RunSolve(const std::vector<std::string>& args) {
  (void)args;
  DM_CHECK(false, "solve: not built yet");
  return 2;
}

}  // namespace dm::cli
