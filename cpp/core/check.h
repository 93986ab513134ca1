// Input checks that throw instead of aborting.
//
// Every public entry point of the core, the solver and the I/O layer checks
// its arguments with these macros.  They throw std::invalid_argument (a Python
// ValueError through pybind11), so no user input can reach a Ceres/glog CHECK
// that would abort the process.
#pragma once

#include <sstream>
#include <stdexcept>
#include <string>

namespace dm {

[[noreturn]] inline void ThrowInvalid(const std::string& message) {
  throw std::invalid_argument(message);
}

}  // namespace dm

// DM_CHECK(condition, streamable message...): throws std::invalid_argument
// with the message when the condition is false.
#define DM_CHECK(condition, message)                 \
  do {                                               \
    if (!(condition)) {                              \
      std::ostringstream dm_check_stream_;           \
      dm_check_stream_ << message;                   \
      ::dm::ThrowInvalid(dm_check_stream_.str());    \
    }                                                \
  } while (false)
