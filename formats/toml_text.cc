// TOML text writing (toml_text.h).
#include "formats/toml_text.h"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <system_error>

namespace mocapforge::formats {

std::string FormatNumber(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  std::array<char, 64> buf{};
  const auto [end, ec] = std::to_chars(buf.data(), buf.data() + buf.size(), v);
  if (ec != std::errc()) return "?";
  return std::string(buf.data(), end);
}

std::string TomlFloat(double v) {
  std::string text = FormatNumber(v);
  if (text.find_first_of(".en") == std::string::npos) text += ".0";
  return text;
}

namespace {

bool IsBareKey(std::string_view key) {
  if (key.empty()) return false;
  return std::all_of(key.begin(), key.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
           c == '_' || c == '-';
  });
}

// The short escape of `ch` ("\\t"), or null when TOML has none.
const char* ShortEscape(char ch) {
  switch (ch) {
    case '\b': return "\\b";
    case '\t': return "\\t";
    case '\n': return "\\n";
    case '\f': return "\\f";
    case '\r': return "\\r";
    default: return nullptr;
  }
}

}  // namespace

std::string TomlString(std::string_view s, ControlEscapes escapes) {
  std::string text;
  text.reserve(s.size() + 2);
  text += '"';
  for (const char ch : s) {
    const auto c = static_cast<unsigned char>(ch);
    if (ch == '"' || ch == '\\') {
      text += '\\';
      text += ch;
    } else if (const char* e = ShortEscape(ch); e != nullptr && escapes == ControlEscapes::kShortForms) {
      text += e;
    } else if (c < 0x20 || c == 0x7f) {
      AppendUnicodeEscape(c, &text);
    } else {
      text += ch;
    }
  }
  text += '"';
  return text;
}

void AppendUnicodeEscape(unsigned char c, std::string* text) {
  static constexpr char kHex[] = "0123456789ABCDEF";
  *text += "\\u00";
  *text += kHex[c >> 4];
  *text += kHex[c & 15];
}

std::string TomlKey(std::string_view key) {
  return IsBareKey(key) ? std::string(key) : TomlString(key);
}

std::string KeyPath(std::string_view prefix, std::string_view key) {
  std::string path(prefix);
  if (!path.empty()) path += '.';
  path += TomlKey(key);
  return path;
}

std::string IndexPath(std::string_view path, std::size_t i) {
  return std::string(path) + "[" + std::to_string(i) + "]";
}

}  // namespace mocapforge::formats
