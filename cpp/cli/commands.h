// Sub-commands of defocusmatte-cli.  Each throws std::invalid_argument for bad
// input (main turns it into one line on stderr and exit code 2).
#pragma once

#include <map>
#include <string>
#include <vector>

namespace dm::cli {

// Parses "--key value" pairs and "--flag" switches (listed in `flags`).
// Throws std::invalid_argument on unknown options or missing values.
std::map<std::string, std::string> ParseOptions(const std::vector<std::string>& args,
                                                const std::vector<std::string>& valued,
                                                const std::vector<std::string>& flags);
double ParseNumber(const std::map<std::string, std::string>& options, const std::string& key,
                   double fallback);

int RunSolve(const std::vector<std::string>& args);
int RunBenchModel(const std::vector<std::string>& args);

}  // namespace dm::cli
