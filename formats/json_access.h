// JSON access that never throws, for files mocapforge reads back but did not necessarily write
// itself this run (manifests, reports, layouts: possibly of another version, or hand-edited): a
// missing key or a value of the wrong type is "absent", never an exception. Read-only functions
// of a const json: thread-safe.
#pragma once

#include <cstdint>
#include <string>

#include <nlohmann/json.hpp>

namespace mocapforge::formats {

// The value at `key` of an object; null when `object` is not an object or has no such key.
inline const nlohmann::json* Field(const nlohmann::json& object, const char* key) {
  if (!object.is_object()) return nullptr;
  const auto it = object.find(key);
  return it == object.end() ? nullptr : &*it;
}

// Whether `key` holds a string (an integer); then *out is set.
inline bool GetString(const nlohmann::json& object, const char* key, std::string* out) {
  const nlohmann::json* f = Field(object, key);
  if (f == nullptr || !f->is_string()) return false;
  *out = f->get<std::string>();
  return true;
}
inline bool GetInt(const nlohmann::json& object, const char* key, std::int64_t* out) {
  const nlohmann::json* f = Field(object, key);
  if (f == nullptr || !f->is_number_integer()) return false;
  *out = f->get<std::int64_t>();
  return true;
}

}  // namespace mocapforge::formats
