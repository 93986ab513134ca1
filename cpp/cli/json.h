// The pieces of JSON that defocusmatte-cli writes (report.json).
#pragma once

#include <string>
#include <string_view>

namespace dm::cli {

// `text` as a JSON string literal, quotes included.  '"', '\\' and the control
// characters U+0000-U+001F and U+007F are escaped; valid UTF-8 passes through
// unchanged; each byte that is not part of valid UTF-8 (a non-UTF-8 file name)
// becomes the escape \udcXX of Python's surrogateescape, so that
// os.fsencode(json.loads(...)) gives the original bytes back.
std::string JsonString(std::string_view text);

// `value` as a JSON number that reads back to the same double (17 significant
// digits at most); null for NaN and infinities, which JSON cannot hold.
std::string JsonNumber(double value);

}  // namespace dm::cli
