#include <algorithm>
#include <cmath>
#include <cstdlib>

#include "cli/commands.h"
#include "core/check.h"

namespace dm::cli {

std::map<std::string, std::string> ParseOptions(const std::vector<std::string>& args,
                                                const std::vector<std::string>& valued,
                                                const std::vector<std::string>& flags) {
  std::map<std::string, std::string> out;
  for (size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    DM_CHECK(a.rfind("--", 0) == 0, "unexpected argument '" << a << "'");
    const std::string key = a.substr(2);
    if (std::find(flags.begin(), flags.end(), key) != flags.end()) {
      out[key] = "1";
    } else if (std::find(valued.begin(), valued.end(), key) != valued.end()) {
      DM_CHECK(i + 1 < args.size(), "option --" << key << " needs a value");
      out[key] = args[++i];
    } else {
      DM_CHECK(false, "unknown option --" << key);
    }
  }
  return out;
}

double ParseNumber(const std::map<std::string, std::string>& options, const std::string& key,
                   double fallback) {
  auto it = options.find(key);
  if (it == options.end()) return fallback;
  char* end = nullptr;
  const double v = std::strtod(it->second.c_str(), &end);
  DM_CHECK(end && *end == '\0' && std::isfinite(v),
           "--" << key << " must be a number, got '" << it->second << "'");
  return v;
}

}  // namespace dm::cli
