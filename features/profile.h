// Skeleton profiles (DESIGN.md section 2): which joints play the roles that features need
// (root position, facing, contacts, head height), the left/right mirror map and the coarse
// groups, inferred from joint names and the kinematic tree (profile_infer.cc) or read from a
// profile file (formats/profile_file.h parses the TOML; ResolveProfile applies it here).
// Nothing here looks at OFFSET directions. Pure functions on value types: thread-safe.
// The inference rules and the coarse-group defaults are documented in docs/profiles.md.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "features/joint_names.h"
#include "features/skeleton.h"
#include "formats/profile_file.h"
#include "formats/status.h"

namespace mocapforge::features {

// The roles, in the order of the [roles] table (formats::kProfileRoleKeys). RoleKey() gives
// the profile key.
enum class Role : std::uint8_t {
  kHips = 0,
  kLeftHip,
  kRightHip,
  kLeftShoulder,
  kRightShoulder,
  kHead,
  kLeftHeel,
  kRightHeel,
  kLeftToe,
  kRightToe,
};
inline constexpr int kRoleCount = 10;
static_assert(kRoleCount == static_cast<int>(formats::kProfileRoleCount));
inline constexpr std::array<Role, kRoleCount> kAllRoles = {
    Role::kHips, Role::kLeftHip,  Role::kRightHip,  Role::kLeftShoulder, Role::kRightShoulder,
    Role::kHead, Role::kLeftHeel, Role::kRightHeel, Role::kLeftToe,      Role::kRightToe};

// "hips", "left_hip", ..., "right_toe": the key under [roles].
std::string_view RoleKey(Role role);
// The role whose key is `key`, or nullopt.
std::optional<Role> RoleFromKey(std::string_view key);

struct RoleJoint {
  int index = -1;    // joint index in the skeleton
  std::string name;  // == skeleton.names[index]
  bool operator==(const RoleJoint&) const = default;
};

// One coarse vertex: the mean of its member joints (DESIGN.md section 5, coarse past B_i).
struct CoarseGroup {
  std::string name;
  std::vector<int> joints;  // ascending joint indices, at least one
  bool operator==(const CoarseGroup&) const = default;
};

struct Profile {
  RoleJoint hips;      // where the legs and the spine branch (root position)
  RoleJoint left_hip;  // thigh joints (PFNN's hip_l/hip_r: CMU LeftUpLeg/RightUpLeg)
  RoleJoint right_hip;
  RoleJoint left_shoulder;  // upper-arm joints (PFNN's sdr_l/sdr_r: CMU LeftArm/RightArm)
  RoleJoint right_shoulder;
  RoleJoint head;
  RoleJoint left_heel;  // ankle / foot joints (contacts)
  RoleJoint right_heel;
  RoleJoint left_toe;  // toe joints (contacts)
  RoleJoint right_toe;
  std::vector<int> mirror;  // mirror[j]: j's left/right counterpart, j for centre joints
  // Disjoint. Inferred groups are ordered by their first joint; loaded ones keep file order.
  std::vector<CoarseGroup> groups;
  // What inference assumed or could not decide (for `inspect --profile`). Not compared.
  std::vector<std::string> notes;

  const RoleJoint& role(Role r) const;
  RoleJoint& role(Role r);
  int joint(Role r) const { return role(r).index; }
  // Contact joints in the order of DESIGN.md section 3: left heel, left toe, right heel,
  // right toe.
  std::array<int, 4> contact_joints() const {
    return {left_heel.index, left_toe.index, right_heel.index, right_toe.index};
  }
  // Roles, mirror and groups equal (notes ignored).
  bool operator==(const Profile& other) const;
};

// Side, SideOfName and MirrorName: features/joint_names.h.

// Infers roles, mirror pairs and coarse groups from joint names and the kinematic tree only.
// A role that cannot be found is a kBadInput error naming every missing role and its key:
// "no joint for role 'left_toe' (set roles.left_toe in the profile)".
Status InferProfile(const Skeleton& skeleton, Profile* out);

// Checks a profile against a skeleton: indices in range and names matching, mirror an
// involution that maps every left role to its right role, groups non-empty, disjoint,
// sorted and uniquely named. kInternal on failure (a profile built by this file always
// passes; use it on hand-built ones).
Status CheckProfile(const Profile& profile, const Skeleton& skeleton);

// A profile file as written, before it meets a skeleton (formats/profile_file.h): names keep
// their file positions so that errors found against a skeleton still point into the file.
// spec.roles is indexed by Role.
using ProfileName = formats::ProfileName;
using ProfileSpec = formats::ProfileFile;

// Parses profile TOML (formats::ParseProfileFile; schema in docs/profiles.md). Syntax and
// schema errors are kConfig with "source:line:column: ...". Needs no skeleton: parse once per
// run, resolve per clip.
Status ParseProfileSpec(std::string_view text, std::string_view source, ProfileSpec* out);

// Applies a parsed profile to a skeleton. Roles, pairs and groups the file gives are used as
// written; missing ones are inferred (InferProfile's rules, using the file's roles). Unknown
// joint names, a joint in two pairs or two groups, a pair of two same-side joints, or a role
// pair the mirror does not swap are kBadInput errors at the file position of the name.
Status ResolveProfile(const ProfileSpec& spec, const Skeleton& skeleton, Profile* out);

// ParseProfileSpec then ResolveProfile.
Status LoadProfile(std::string_view text, std::string_view source, const Skeleton& skeleton,
                   Profile* out);
// Reads `path` and loads it; `path` names the file in messages.
Status LoadProfileFile(const std::string& path, const Skeleton& skeleton, Profile* out);

// The profile as TOML with joint names: [roles], [mirror] pairs (left joint first, in joint
// order), [[coarse]] groups. LoadProfile of the result gives back an equal profile.
std::string ProfileToToml(const Profile& profile, const Skeleton& skeleton);

}  // namespace mocapforge::features
