// Checks the fuzz targets share on what a reader reports: an error message located as
// "<source>:<line>:<col>: <message>". Header-only, so each target stays one file plus the
// sources it fuzzes. Pure functions: thread-safe.
#pragma once

#include <cstddef>
#include <string_view>

namespace mocapforge::fuzz {

// Why `m` is not "<source>:<line>:<col>: <message>" with a 1-based line and column and a
// non-empty message ("does not start with 'source:'", ...), or null when it is.
inline const char* LocationProblem(std::string_view m, std::string_view source) {
  if (m.size() <= source.size() + 1 || m.substr(0, source.size()) != source ||
      m[source.size()] != ':') {
    return "does not start with 'source:'";
  }
  std::size_t i = source.size() + 1;
  for (int field = 0; field < 2; ++field) {
    const std::size_t digits = i;
    while (i < m.size() && m[i] >= '0' && m[i] <= '9') ++i;
    if (i == digits || i >= m.size() || m[i] != ':' || m[digits] == '0') {
      return "has no 1-based line:column";
    }
    ++i;
  }
  if (m.size() < i + 2 || m[i] != ' ') return "has an empty message";
  return nullptr;
}

}  // namespace mocapforge::fuzz
