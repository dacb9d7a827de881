// The toml++ helpers the TOML readers of formats/ share (config.cc, profile_file.cc): the
// type of a node as written in messages. Internal to formats/: only its .cc files include
// this header, so toml++ stays inside formats/. Pure functions: thread-safe.
#pragma once

#include <string_view>

#include <toml++/toml.h>

namespace mocapforge::formats {

// "a table", "an integer", ...: what a node is, for "expected X, got Y" messages.
inline std::string_view TomlTypeName(const toml::node& node) {
  switch (node.type()) {
    case toml::node_type::table: return "a table";
    case toml::node_type::array: return "an array";
    case toml::node_type::string: return "a string";
    case toml::node_type::integer: return "an integer";
    case toml::node_type::floating_point: return "a float";
    case toml::node_type::boolean: return "a boolean";
    case toml::node_type::date: return "a date";
    case toml::node_type::time: return "a time";
    case toml::node_type::date_time: return "a date-time";
    case toml::node_type::none: break;
  }
  return "nothing";
}

}  // namespace mocapforge::formats
