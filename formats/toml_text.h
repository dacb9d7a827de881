// TOML text for the writers of formats/ (the effective config, profile files): numbers that
// read back to the same double, quoted strings and keys, key paths for messages. Pure
// functions: thread-safe. No toml++ here; it parses, these only write.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

namespace mocapforge::formats {

// Shortest text that reads back to the same double ("nan", "inf", "-inf" for those).
std::string FormatNumber(double v);
// A TOML float literal: FormatNumber with ".0" added when it has no '.' or exponent.
std::string TomlFloat(double v);

// How control characters are escaped in a basic string: \b \t \n \f \r where TOML has a short
// form (the config writer), or every control character as \u00XX (the profile writer).
enum class ControlEscapes : std::uint8_t { kShortForms = 0, kUnicode = 1 };
// A TOML basic string: quotes and backslashes escaped, control characters per `escapes`.
std::string TomlString(std::string_view s, ControlEscapes escapes = ControlEscapes::kShortForms);
// Appends control character `c` as \u00XX.
void AppendUnicodeEscape(unsigned char c, std::string* text);
// A bare key when it is one ([A-Za-z0-9_-]+), else a quoted one.
std::string TomlKey(std::string_view key);

// "labels.gait_overrides" + "walk*.bvh" -> labels.gait_overrides."walk*.bvh"
std::string KeyPath(std::string_view prefix, std::string_view key);
// "features.past_frames" + 3 -> "features.past_frames[3]"
std::string IndexPath(std::string_view path, std::size_t i);

}  // namespace mocapforge::formats
