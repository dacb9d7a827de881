// Byte classes and small helpers the text readers of formats/ share (BVH, OBJ, heightmap text
// grids): whitespace and line ends as the formats define them (ASCII, no locale), the UTF-8
// byte-order mark, and tokens quoted for messages. Pure inline functions: thread-safe.
#pragma once

#include <algorithm>
#include <cctype>
#include <cstddef>
#include <cstring>
#include <string>
#include <string_view>

namespace mocapforge::formats {

inline bool IsHorizontalSpace(char c) { return c == ' ' || c == '\t' || c == '\f' || c == '\v'; }
inline bool IsLineEnd(char c) { return c == '\n' || c == '\r'; }
inline bool IsSpace(char c) { return IsHorizontalSpace(c) || IsLineEnd(c); }

// `p` past a UTF-8 byte-order mark at [p, end), else `p`.
inline const char* SkipUtf8Bom(const char* p, const char* end) {
  return end - p >= 3 && std::memcmp(p, "\xEF\xBB\xBF", 3) == 0 ? p + 3 : p;
}

// A token for a message: in single quotes, at most 32 bytes (then "..."), non-printable
// bytes as '?'.
inline std::string QuoteToken(std::string_view token) {
  std::string out = "'";
  const std::size_t n = std::min<std::size_t>(token.size(), 32);
  for (std::size_t i = 0; i < n; ++i) {
    const unsigned char c = static_cast<unsigned char>(token[i]);
    out += std::isprint(c) ? static_cast<char>(c) : '?';
  }
  if (token.size() > n) out += "...";
  out += "'";
  return out;
}

}  // namespace mocapforge::formats
