// Option checks shared by the sub-commands of defocusmatte-cli.
//
// CLI11 validators that run on the option's text before it is converted, so a
// bad value is a usage error naming the option (exit code 2) rather than a
// silent truncation (CLI11 itself turns "2.7" into a conversion error, lets
// "nan" through PositiveNumber and prints DBL_MAX in its range messages).
#pragma once

#include <CLI/CLI.hpp>

namespace dm::cli {

// A whole number (decimal, optional sign) in [minimum, INT_MAX].
CLI::Validator IntAtLeast(int minimum);

// A finite number > 0 ("nan", "inf", "0", "-1" and "1px" are refused).
CLI::Validator PositiveFinite();

}  // namespace dm::cli
