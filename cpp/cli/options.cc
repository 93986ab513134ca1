#include "cli/options.h"

#include <cerrno>
#include <climits>
#include <cmath>
#include <cstdlib>
#include <string>

namespace dm::cli {

CLI::Validator IntAtLeast(int minimum) {
  const std::string wanted = "must be a whole number >= " + std::to_string(minimum);
  return CLI::Validator(
      [minimum, wanted](std::string& text) -> std::string {
        char* end = nullptr;
        errno = 0;
        const long long v = std::strtoll(text.c_str(), &end, 10);
        if (text.empty() || *end != '\0' || errno == ERANGE || v < minimum || v > INT_MAX)
          return wanted + ", got '" + text + "'";
        return "";
      },
      "", "IntAtLeast");
}

CLI::Validator PositiveFinite() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        char* end = nullptr;
        const double v = std::strtod(text.c_str(), &end);
        if (text.empty() || *end != '\0' || !std::isfinite(v) || !(v > 0))
          return "must be a positive finite number, got '" + text + "'";
        return "";
      },
      "", "PositiveFinite");
}

}  // namespace dm::cli
