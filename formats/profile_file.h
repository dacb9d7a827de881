// Profile files (docs/profiles.md): the TOML text of a skeleton profile read into a plain
// struct close to the file (joint names with their file positions, nothing checked against a
// skeleton), and such a struct written back as TOML. features/profile.h validates it against
// a skeleton. Pure functions on value types: thread-safe. toml++ stays inside profile_file.cc.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "formats/status.h"

namespace mocapforge::formats {

// The keys of the [roles] table, in file-schema order (features::Role follows it).
inline constexpr std::size_t kProfileRoleCount = 10;
inline constexpr std::array<std::string_view, kProfileRoleCount> kProfileRoleKeys = {
    "hips", "left_hip",  "right_hip",  "left_shoulder", "right_shoulder",
    "head", "left_heel", "right_heel", "left_toe",      "right_toe"};

// A joint name as written, with its position so that errors found against a skeleton still
// point into the file.
struct ProfileName {
  std::string name;
  std::uint32_t line = 0;  // 1-based; 0 when not from a file
  std::uint32_t column = 0;
};

// A profile file as written, before it meets a skeleton.
struct ProfileFile {
  std::string source;  // file name for messages
  // By the index of the key in kProfileRoleKeys; unset = inferred.
  std::array<std::optional<ProfileName>, kProfileRoleCount> roles;
  bool has_mirror = false;    // [mirror] present
  ProfileName mirror_table;   // position of [mirror]
  std::vector<std::array<ProfileName, 2>> mirror_pairs;
  bool has_coarse = false;  // [[coarse]] present
  struct Group {
    ProfileName name;
    std::vector<ProfileName> joints;    // members
    std::vector<ProfileName> subtrees;  // members with every descendant not listed elsewhere
  };
  std::vector<Group> coarse;
};

// Parses profile TOML (schema in docs/profiles.md). Syntax and schema errors are kConfig with
// "source:line:column: ...". Needs no skeleton.
Status ParseProfileFile(std::string_view text, std::string_view source, ProfileFile* out);

// The file as TOML: a comment line, [roles] (the set ones, in key order), [mirror] pairs when
// has_mirror, then one [[coarse]] table per group (name, joints, and subtrees when given).
// Positions are not written. ParseProfileFile of the result gives back the same names.
std::string ProfileFileToToml(const ProfileFile& file);

}  // namespace mocapforge::formats
