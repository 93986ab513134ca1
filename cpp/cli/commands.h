// Sub-commands of defocusmatte-cli (the table in main.cc).
//
// Each AddXCommand declares the command's options on its CLI11 sub-command
// (help text, defaults, ranges: a bad value is a usage error) and returns the
// function that runs the command once they are parsed: RunX, which only calls
// tested library functions.  A run throws std::invalid_argument for bad input
// (main: one line on stderr, exit code 2) and dm::cli::Interrupted after
// Ctrl-C (exit code 130); it returns the exit code otherwise.
#pragma once

#include <functional>

namespace CLI {
class App;
}

namespace dm::cli {

using Runner = std::function<int()>;

Runner AddSolveCommand(CLI::App* command);
Runner AddBenchModelCommand(CLI::App* command);

}  // namespace dm::cli
