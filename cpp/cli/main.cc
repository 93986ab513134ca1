// defocusmatte-cli: the C++ command-line tool.
//
// A table of sub-commands (commands.h).  Usage errors and bad input: one line
// on stderr, exit code 2; --help and --version: stdout, exit code 0; Ctrl-C:
// exit code 130 with nothing written.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <stdexcept>
#include <string>
#include <vector>

#include "cli/commands.h"
#include "cli/interrupt.h"

namespace {

struct Command {
  const char* name;
  const char* summary;
  dm::cli::Runner (*add)(CLI::App* command);
};

const Command kCommands[] = {
    {"solve", "solve for alpha, F and B given three images, radii and a trimap", dm::cli::AddSolveCommand},
    {"bench-model", "time the composite + gradient of the three-sensor model", dm::cli::AddBenchModelCommand},
};

// `message` on one line (CLI11's messages may hold newlines).
void PrintError(const std::string& prefix, const std::string& message) {
  std::string line = message;
  for (char& c : line)
    if (c == '\n' || c == '\r') c = ' ';
  std::fprintf(stderr, "%s: %s\n", prefix.c_str(), line.c_str());
}

std::string CommandNames() {
  std::string names;
  for (const Command& c : kCommands) names += std::string(names.empty() ? "" : ", ") + c.name;
  return names;
}

}  // namespace

int main(int argc, char** argv) {
  // OpenMP threads should spin only briefly between parallel regions, then
  // sleep (libgomp's 300 ms default steals the cores on a loaded machine;
  // sleeping at once costs a wake-up per region), as the Python package sets
  // it.  libgomp reads it when it loads, so set it and start again once; an
  // explicit setting of either variable wins.
  if (std::getenv("OMP_WAIT_POLICY") == nullptr && std::getenv("GOMP_SPINCOUNT") == nullptr) {
    setenv("GOMP_SPINCOUNT", "5000", 1);
    execv("/proc/self/exe", argv);  // on failure just go on with the default
  }
  dm::cli::InstallInterruptHandler();

  CLI::App app("Alpha mattes from defocus (three sensors): the C++ tool.", "defocusmatte-cli");
  app.set_version_flag("--version", "defocusmatte-cli " DM_VERSION, "print the version and exit");
  app.set_help_flag("-h,--help", "print this help and exit");
  app.require_subcommand(0, 1);
  std::vector<std::pair<CLI::App*, dm::cli::Runner>> runners;
  for (const Command& c : kCommands) {
    CLI::App* command = app.add_subcommand(c.name, c.summary);
    command->set_help_flag("-h,--help", "print this help and exit");
    runners.emplace_back(command, c.add(command));
  }
  std::string prefix = "defocusmatte-cli";
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help, --version
    CLI::App* in = &app;
    for (const auto& [command, run] : runners)
      if (command->parsed()) prefix += " " + command->get_name(), in = command;
    std::string message = std::string(e.what()) + " (see --help)";
    if (dynamic_cast<const CLI::ExtrasError*>(&e)) {  // CLI11 lists these in reverse order
      std::string extras;
      for (const std::string& arg : in->remaining()) extras += (extras.empty() ? "" : " ") + arg;
      const bool command = in == &app && argc > 1 && argv[1][0] != '-';
      message = command ? "unknown command '" + std::string(argv[1]) + "': " + CommandNames() + " (see --help)"
                        : "unknown option or argument: " + extras + " (see --help)";
    }
    PrintError(prefix, message);
    return 2;
  }
  for (const auto& [command, run] : runners) {
    if (!command->parsed()) continue;
    prefix += " " + command->get_name();
    try {
      return run();
    } catch (const dm::Interrupted&) {
      PrintError(prefix, "interrupted");
      return 130;
    } catch (const std::invalid_argument& e) {
      PrintError(prefix, e.what());
      return 2;
    } catch (const std::exception& e) {
      PrintError(prefix, std::string("internal error: ") + e.what());
      return 1;
    }
  }
  PrintError(prefix, "a command is required: " + CommandNames() + " (see --help)");
  return 2;
}
