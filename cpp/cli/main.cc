// defocusmatte-cli: the C++ command-line tool.
//
// A table of sub-commands; each RunX only parses its options and calls a
// tested library function.  Bad input: a one-line message, exit code 2.
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <stdexcept>
#include <string>
#include <vector>

#include "cli/commands.h"

namespace {

struct Command {
  const char* name;
  const char* summary;
  int (*run)(const std::vector<std::string>& args);
};

const Command kCommands[] = {
    {"solve", "solve for alpha, F and B given three images, radii and a trimap", dm::cli::RunSolve},
    {"bench-model", "time the composite + gradient of the three-sensor model", dm::cli::RunBenchModel},
};

void PrintUsage() {
  std::printf("usage: defocusmatte-cli <command> [options]\n\ncommands:\n");
  for (const Command& c : kCommands) std::printf("  %-12s %s\n", c.name, c.summary);
}

}  // namespace

int main(int argc, char** argv) {
  // OpenMP threads should spin only briefly between parallel regions, then
  // sleep (libgomp's 300 ms default steals the cores on a loaded machine;
  // sleeping at once costs a wake-up per region), as the Python package sets
  // it.  libgomp reads it when it loads, so set it and start again once; an
  // explicit setting of either variable wins.
  if (std::getenv("OMP_WAIT_POLICY") == nullptr && std::getenv("GOMP_SPINCOUNT") == nullptr) {
    setenv("GOMP_SPINCOUNT", "50000", 1);
    execv("/proc/self/exe", argv);  // on failure just go on with the default
  }
  if (argc < 2 || !std::strcmp(argv[1], "--help") || !std::strcmp(argv[1], "-h")) {
    PrintUsage();
    return argc < 2 ? 2 : 0;
  }
  const std::vector<std::string> args(argv + 2, argv + argc);
  for (const Command& c : kCommands) {
    if (std::strcmp(argv[1], c.name) != 0) continue;
    try {
      return c.run(args);
    } catch (const std::invalid_argument& e) {
      std::fprintf(stderr, "defocusmatte-cli %s: %s\n", c.name, e.what());
      return 2;
    } catch (const std::exception& e) {
      std::fprintf(stderr, "defocusmatte-cli %s: internal error: %s\n", c.name, e.what());
      return 1;
    }
  }
  std::fprintf(stderr, "defocusmatte-cli: unknown command '%s' (see --help)\n", argv[1]);
  return 2;
}
