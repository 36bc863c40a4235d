#pragma once
// Number formatting for messages and files.

#include <charconv>
#include <string>

namespace lhmp {

/// The shortest text that reads back to the same double (so messages show what the user wrote,
/// and files round-trip exactly); "nan", "inf", "-inf" for non-finite values.
inline std::string formatNumber(double v) {
  char buf[64];
  const auto res = std::to_chars(buf, buf + sizeof(buf), v);
  return std::string(buf, res.ptr);
}

}  // namespace lhmp
