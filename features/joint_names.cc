// Joint-name tokens, side and keyword key (joint_names.h); the rules are listed in
// docs/profiles.md.
#include "features/joint_names.h"

#include <algorithm>
#include <initializer_list>
#include <vector>

namespace mocapforge::features {

namespace {

bool IsUpper(char c) { return c >= 'A' && c <= 'Z'; }
bool IsLower(char c) { return c >= 'a' && c <= 'z'; }
bool IsDigit(char c) { return c >= '0' && c <= '9'; }
// Bytes that belong to a word; UTF-8 bytes count as letters without case.
bool IsWordByte(char c) {
  return IsUpper(c) || IsLower(c) || IsDigit(c) || static_cast<unsigned char>(c) >= 0x80;
}
bool IsLetterLike(char c) { return IsWordByte(c) && !IsDigit(c); }
char ToLower(char c) { return IsUpper(c) ? static_cast<char>(c - 'A' + 'a') : c; }
std::string Lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = ToLower(c);
  return out;
}
bool AllDigits(std::string_view s) {
  return !s.empty() && std::all_of(s.begin(), s.end(), IsDigit);
}

// Tokens of a joint name, as byte ranges of the full name (so that a side token can be
// swapped in place). The namespace prefix up to the last ':' or '|' is skipped.
std::vector<TokenSpan> Tokenize(std::string_view name) {
  std::size_t start = 0;
  for (std::size_t i = 0; i < name.size(); ++i) {
    if (name[i] == ':' || name[i] == '|') start = i + 1;
  }
  std::vector<TokenSpan> raw;
  std::size_t i = start;
  while (i < name.size()) {
    if (!IsWordByte(name[i])) {
      ++i;
      continue;
    }
    std::size_t b = i++;
    for (; i < name.size() && IsWordByte(name[i]); ++i) {
      const char a = name[i - 1];
      const char c = name[i];
      const bool boundary =
          (IsLower(a) && IsUpper(c)) ||  // camelCase
          (IsLetterLike(a) && IsDigit(c)) || (IsDigit(a) && IsLetterLike(c)) ||
          (IsUpper(a) && IsUpper(c) && i + 1 < name.size() && IsLower(name[i + 1]));  // LHip
      if (boundary) {
        raw.push_back({b, i - b});
        b = i;
      }
    }
    raw.push_back({b, i - b});
  }
  // "leftfoot", "RIGHTHAND": a caseless run that starts with a full side word.
  std::vector<TokenSpan> out;
  out.reserve(raw.size());
  for (const TokenSpan t : raw) {
    const std::string lower = Lower(name.substr(t.begin, t.size));
    std::size_t split = 0;
    for (std::string_view word : {std::string_view("left"), std::string_view("right")}) {
      if (lower.size() >= word.size() + 2 && lower.starts_with(word) &&
          IsLetterLike(lower[word.size()])) {
        split = word.size();
      }
    }
    if (split != 0) {
      out.push_back({t.begin, split});
      out.push_back({t.begin + split, t.size - split});
    } else {
      out.push_back(t);
    }
  }
  return out;
}

Side SideOfToken(std::string_view lower) {
  if (lower == "left" || lower == "l") return Side::kLeft;
  if (lower == "right" || lower == "r") return Side::kRight;
  return Side::kCentre;
}

// Tokens that carry no meaning for roles (rig prefixes, centre markers, "joint").
bool IsNoiseToken(std::string_view lower) {
  static constexpr std::string_view kNoise[] = {
      "joint",     "jnt", "jt", "j",   "bip",    "biped",  "bone", "bn",  "b",  "def",
      "mixamorig", "m",   "c",  "mid", "center", "centre", "ctrl", "rig", "sk", "bind"};
  return std::find(std::begin(kNoise), std::end(kNoise), lower) != std::end(kNoise);
}
// Tokens of joints that end a chain (often exported as joints): never a role joint.
bool IsTerminalToken(std::string_view lower) {
  static constexpr std::string_view kTerminal[] = {"end",  "nub",     "tip",      "top",
                                                   "site", "endsite", "effector", "ee"};
  return std::find(std::begin(kTerminal), std::end(kTerminal), lower) != std::end(kTerminal);
}

// Keyword classes of a name's key (docs/profiles.md lists them).
bool KeyIn(std::string_view key, std::initializer_list<std::string_view> set) {
  return std::find(set.begin(), set.end(), key) != set.end();
}
bool Contains(std::string_view key, std::string_view part) {
  return key.find(part) != std::string_view::npos;
}

}  // namespace

JointNameInfo AnalyseJointName(std::string_view name) {
  JointNameInfo info;
  for (const TokenSpan t : Tokenize(name)) {
    const std::string lower = Lower(name.substr(t.begin, t.size));
    const Side side = SideOfToken(lower);
    if (side != Side::kCentre && info.side == Side::kCentre) {
      info.side = side;
      info.side_token = t;
      continue;
    }
    if (!info.norm.empty()) info.norm += '_';
    info.norm += lower;
    if (IsTerminalToken(lower)) info.terminal = true;
    if (AllDigits(lower) || IsNoiseToken(lower)) continue;
    info.key += lower;
  }
  return info;
}

std::string SwapSideToken(std::string_view name, const JointNameInfo& info) {
  if (info.side == Side::kCentre) return {};
  const std::string_view token = name.substr(info.side_token.begin, info.side_token.size);
  std::string replacement;
  if (token.size() == 1) {
    replacement = info.side == Side::kLeft ? "r" : "l";
    if (IsUpper(token[0])) replacement[0] = static_cast<char>(replacement[0] - 'a' + 'A');
  } else {
    replacement = info.side == Side::kLeft ? "right" : "left";
    const bool all_upper = std::all_of(token.begin(), token.end(), IsUpper);
    if (all_upper) {
      for (char& c : replacement) c = static_cast<char>(c - 'a' + 'A');
    } else if (IsUpper(token[0])) {
      replacement[0] = static_cast<char>(replacement[0] - 'a' + 'A');
    }
  }
  std::string out(name.substr(0, info.side_token.begin));
  out += replacement;
  out.append(name.substr(info.side_token.begin + info.side_token.size));
  return out;
}

bool IsToe(const JointNameInfo& n) {
  return !n.terminal && (Contains(n.key, "toe") || KeyIn(n.key, {"ball", "football", "ballfoot"}));
}
bool IsFoot(const JointNameInfo& n) {
  return !n.terminal && !IsToe(n) && (Contains(n.key, "foot") || Contains(n.key, "ankle"));
}
bool IsThigh(const JointNameInfo& n) {
  return KeyIn(n.key, {"upleg", "upperleg", "uleg", "thigh", "upperthigh", "femur"});
}
bool IsSideHip(const JointNameInfo& n) { return n.side != Side::kCentre && n.key == "hip"; }
bool IsKnee(const JointNameInfo& n) {
  return KeyIn(n.key,
               {"leg", "lowerleg", "loleg", "knee", "calf", "shin", "tibia", "crus", "shank"});
}
bool IsUpperArm(const JointNameInfo& n) { return KeyIn(n.key, {"arm", "uparm", "upperarm", "humerus"}); }
bool IsShoulderWord(const JointNameInfo& n) { return KeyIn(n.key, {"shoulder", "shldr"}); }
bool IsForearm(const JointNameInfo& n) {
  return KeyIn(n.key, {"forearm", "lowerarm", "loarm", "elbow", "radius", "ulna"});
}
bool IsHand(const JointNameInfo& n) { return KeyIn(n.key, {"hand", "wrist"}); }
bool IsHipsWord(const JointNameInfo& n) {
  return n.side == Side::kCentre && KeyIn(n.key, {"hips", "hip", "pelvis", "pelvic"});
}
bool IsNeck(const JointNameInfo& n) {
  return n.side == Side::kCentre && !n.terminal && n.key.starts_with("neck");
}

Side SideOfName(std::string_view joint_name) { return AnalyseJointName(joint_name).side; }

std::string MirrorName(std::string_view joint_name) {
  return SwapSideToken(joint_name, AnalyseJointName(joint_name));
}

}  // namespace mocapforge::features
