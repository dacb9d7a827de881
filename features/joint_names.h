// Joint names read as words (DESIGN.md section 2, docs/profiles.md): the tokenizer that splits
// a name at separators, camelCase and letter/digit boundaries, its side (Left/Right, L/R, l/r),
// the mirrored name, and the keyword classes role inference matches (toe, foot, thigh, ...).
// Byte-level ASCII rules, no locale. Pure functions on value types: thread-safe.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

namespace mocapforge::features {

// Side of a joint name from its tokens: Left/Right, L/R, l/r as a whole token, split at
// separators (space _ . - :), camelCase and letter/digit boundaries, with any namespace
// prefix ("mixamorig:", "a|b|") removed. "Lower", "Leg", "Root" never read as L or R.
enum class Side : std::uint8_t { kCentre = 0, kLeft, kRight };
Side SideOfName(std::string_view joint_name);
// The name with its side token swapped in place, keeping its case ("LeftArm" ->
// "RightArm", "Hip_L" -> "Hip_R", "l_hip" -> "r_hip", "Bip01 L Thigh" -> "Bip01 R Thigh").
// Empty for a centre name.
std::string MirrorName(std::string_view joint_name);

// A token of a name: a byte range of the full name.
struct TokenSpan {
  std::size_t begin = 0;
  std::size_t size = 0;
};

// What a joint name says, from its tokens.
struct JointNameInfo {
  Side side = Side::kCentre;
  TokenSpan side_token;  // in the full name; size 0 for a centre name
  std::string key;       // meaningful tokens, lower case, concatenated, no digits: "upleg"
  std::string norm;      // all tokens but the side one, lower case, '_'-joined: "up_leg_1"
  bool terminal = false;  // a token such as "end", "nub", "tip": the joint ends a chain
};
JointNameInfo AnalyseJointName(std::string_view name);
// `name` with the side token of `info` (AnalyseJointName(name)) swapped; empty for a centre
// name.
std::string SwapSideToken(std::string_view name, const JointNameInfo& info);

// Keyword classes of a name's key (docs/profiles.md lists the words of each).
bool IsToe(const JointNameInfo& n);
bool IsFoot(const JointNameInfo& n);
bool IsThigh(const JointNameInfo& n);
bool IsSideHip(const JointNameInfo& n);  // a sided "Hip"
bool IsKnee(const JointNameInfo& n);
bool IsUpperArm(const JointNameInfo& n);
bool IsShoulderWord(const JointNameInfo& n);
bool IsForearm(const JointNameInfo& n);
bool IsHand(const JointNameInfo& n);
bool IsHipsWord(const JointNameInfo& n);  // a centre Hips/Pelvis
bool IsNeck(const JointNameInfo& n);      // a centre "Neck..." that does not end a chain

}  // namespace mocapforge::features
