// Skeleton profiles: the Profile value, its checks, a profile file applied to a skeleton and a
// profile written back as a file (profile.h). Inference lives in profile_infer.cc, the TOML in
// formats/profile_file.cc.
#include "features/profile.h"

#include <algorithm>
#include <cstddef>
#include <string>
#include <utility>

#include "features/profile_infer.h"
#include "formats/file_io.h"

namespace mocapforge::features {

std::string_view RoleKey(Role role) { return formats::kProfileRoleKeys[infer::RoleIndex(role)]; }

std::optional<Role> RoleFromKey(std::string_view key) {
  for (Role r : kAllRoles) {
    if (RoleKey(r) == key) return r;
  }
  return std::nullopt;
}

namespace {

// The member of each role, by RoleIndex.
constexpr std::array<RoleJoint Profile::*, kRoleCount> kRoleMembers = {
    &Profile::hips,      &Profile::left_hip,   &Profile::right_hip, &Profile::left_shoulder,
    &Profile::right_shoulder, &Profile::head,  &Profile::left_heel, &Profile::right_heel,
    &Profile::left_toe,  &Profile::right_toe};

}  // namespace

const RoleJoint& Profile::role(Role r) const { return this->*kRoleMembers[infer::RoleIndex(r)]; }

RoleJoint& Profile::role(Role r) {
  return const_cast<RoleJoint&>(static_cast<const Profile&>(*this).role(r));
}

bool Profile::operator==(const Profile& other) const {
  for (Role r : kAllRoles) {
    if (role(r) != other.role(r)) return false;
  }
  return mirror == other.mirror && groups == other.groups;
}

Status CheckProfile(const Profile& profile, const Skeleton& skeleton) {
  const int n = skeleton.joint_count();
  auto fail = [](std::string m) { return Status::Error(ErrorKind::kInternal, "profile: " + m); };
  infer::RoleArray roles;
  for (Role r : kAllRoles) {
    const RoleJoint& rj = profile.role(r);
    if (rj.index < 0 || rj.index >= n) {
      return fail("role " + std::string(RoleKey(r)) + " has joint index " +
                  std::to_string(rj.index) + " outside [0, " + std::to_string(n) + ")");
    }
    if (skeleton.names[static_cast<std::size_t>(rj.index)] != rj.name) {
      return fail("role " + std::string(RoleKey(r)) + " names " + infer::Quote(rj.name) + " but joint " +
                  std::to_string(rj.index) + " is " +
                  infer::Quote(skeleton.names[static_cast<std::size_t>(rj.index)]));
    }
    infer::At(roles, r) = rj.index;
  }
  if (profile.mirror.size() != static_cast<std::size_t>(n)) {
    return fail("mirror has " + std::to_string(profile.mirror.size()) + " entries for " +
                std::to_string(n) + " joints");
  }
  for (int j = 0; j < n; ++j) {
    const int m = profile.mirror[static_cast<std::size_t>(j)];
    if (m < 0 || m >= n || profile.mirror[static_cast<std::size_t>(m)] != j) {
      return fail("mirror is not an involution at joint " +
                  infer::Quote(skeleton.names[static_cast<std::size_t>(j)]));
    }
  }
  const infer::Tree tree(skeleton);
  Role bad = Role::kHips;
  if (std::string m = infer::MirrorRoleMismatch(tree, profile.mirror, roles, &bad); !m.empty()) {
    return fail(m);
  }
  std::vector<int> seen(static_cast<std::size_t>(n), -1);
  for (std::size_t g = 0; g < profile.groups.size(); ++g) {
    const CoarseGroup& group = profile.groups[g];
    if (group.name.empty()) return fail("coarse group " + std::to_string(g) + " has no name");
    for (std::size_t h = 0; h < g; ++h) {
      if (profile.groups[h].name == group.name) {
        return fail("two coarse groups are named " + infer::Quote(group.name));
      }
    }
    if (group.joints.empty()) return fail("coarse group " + infer::Quote(group.name) + " is empty");
    for (std::size_t i = 0; i < group.joints.size(); ++i) {
      const int j = group.joints[i];
      if (j < 0 || j >= n) return fail("coarse group " + infer::Quote(group.name) + " has a bad index");
      if (i > 0 && group.joints[i - 1] >= j) {
        return fail("coarse group " + infer::Quote(group.name) + " is not sorted and unique");
      }
      if (seen[static_cast<std::size_t>(j)] >= 0) {
        return fail("joint " + infer::Quote(skeleton.names[static_cast<std::size_t>(j)]) +
                    " is in two coarse groups");
      }
      seen[static_cast<std::size_t>(j)] = static_cast<int>(g);
    }
  }
  return Status::Ok();
}

namespace {

Status NameError(const ProfileSpec& spec, const ProfileName& name, const std::string& message) {
  if (name.line == 0) return Status::Error(ErrorKind::kBadInput, spec.source + ": " + message);
  return Status::At(ErrorKind::kBadInput, spec.source, name.line, name.column, message);
}

// The joint a name refers to, or an error at the name's position.
Status Lookup(const ProfileSpec& spec, const Skeleton& skeleton, const ProfileName& name,
              std::string_view context, int* joint) {
  *joint = skeleton.Find(name.name);
  if (*joint >= 0) return Status::Ok();
  return NameError(spec, name,
                   "unknown joint " + infer::Quote(name.name) + " in " + std::string(context) +
                       " (the skeleton has " + std::to_string(skeleton.joint_count()) +
                       " joints, none of that name)");
}

std::string LineRef(const ProfileName& name) {
  return name.line == 0 ? std::string() : " (line " + std::to_string(name.line) + ")";
}

}  // namespace

Status ParseProfileSpec(std::string_view text, std::string_view source, ProfileSpec* out) {
  return formats::ParseProfileFile(text, source, out);
}

Status ResolveProfile(const ProfileSpec& spec, const Skeleton& skeleton, Profile* out) {
  *out = Profile();
  const infer::Tree tree(skeleton);
  const int n = tree.size();

  // Roles the file gives.
  infer::RoleArray roles;
  roles.fill(-1);
  for (Role r : kAllRoles) {
    const std::optional<ProfileName>& name = spec.roles[infer::RoleIndex(r)];
    if (!name) continue;
    if (Status s = Lookup(spec, skeleton, *name, "roles." + std::string(RoleKey(r)), &infer::At(roles, r));
        !s.ok()) {
      return s;
    }
  }

  // Mirror pairs the file gives; the rest inferred among the joints it does not list.
  out->mirror.assign(static_cast<std::size_t>(n), -1);
  std::vector<const ProfileName*> listed_at(static_cast<std::size_t>(n), nullptr);
  for (const auto& pair : spec.mirror_pairs) {
    std::array<int, 2> j{};
    for (std::size_t i = 0; i < 2; ++i) {
      if (Status s = Lookup(spec, skeleton, pair[i], "mirror.pairs", &j[i]); !s.ok()) return s;
    }
    for (std::size_t i = 0; i < 2; ++i) {
      if (i == 1 && j[1] == j[0]) break;  // ["Spine", "Spine"]: a centre joint
      const ProfileName* first = listed_at[static_cast<std::size_t>(j[i])];
      if (first != nullptr) {
        const int other = out->mirror[static_cast<std::size_t>(j[i])];
        return NameError(
            spec, pair[i],
            "asymmetric mirror pairs: joint " + infer::Quote(pair[i].name) + " is already paired with " +
                infer::Quote(skeleton.names[static_cast<std::size_t>(other)]) + LineRef(*first));
      }
    }
    const Side a = tree.name_info(j[0]).side;
    const Side b = tree.name_info(j[1]).side;
    if (j[0] != j[1] && a != Side::kCentre && a == b) {
      return NameError(spec, pair[0],
                       "mirror pair " + infer::Quote(pair[0].name) + ", " + infer::Quote(pair[1].name) +
                           " joins two " + (a == Side::kLeft ? "left" : "right") + " joints");
    }
    out->mirror[static_cast<std::size_t>(j[0])] = j[1];
    out->mirror[static_cast<std::size_t>(j[1])] = j[0];
    listed_at[static_cast<std::size_t>(j[0])] = &pair[0];
    listed_at[static_cast<std::size_t>(j[1])] = &pair[1];
  }
  infer::InferMirror(tree, &out->mirror, &out->notes);

  // The roles the file leaves out.
  infer::InferRoles(tree, out->mirror, &roles, &out->notes);
  if (Status s = infer::MissingRoles(roles); !s.ok()) {
    return Status::Error(s.kind(), spec.source + ": " + s.message());
  }
  Role bad = Role::kHips;
  if (std::string m = infer::MirrorRoleMismatch(tree, out->mirror, roles, &bad); !m.empty()) {
    // Point at the pair the file lists for either joint, else at either role in the file.
    const Role partner = infer::SideRole(bad, Side::kRight);
    const ProfileName* where = nullptr;
    for (Role r : {bad, partner}) {
      if (where == nullptr) where = listed_at[static_cast<std::size_t>(infer::At(roles, r))];
    }
    for (Role r : {bad, partner}) {
      if (where == nullptr && spec.roles[infer::RoleIndex(r)]) where = &*spec.roles[infer::RoleIndex(r)];
    }
    if (where == nullptr && spec.has_mirror) where = &spec.mirror_table;
    static const ProfileName kNowhere;
    return NameError(spec, where != nullptr ? *where : kNowhere, m);
  }
  infer::FillRoleNames(skeleton, roles, out);

  // Coarse groups.
  if (!spec.has_coarse) {
    out->groups = infer::InferGroups(tree, roles, &out->notes);
    return Status::Ok();
  }
  std::vector<int> group_of(static_cast<std::size_t>(n), -1);
  std::vector<const ProfileName*> grouped_at(static_cast<std::size_t>(n), nullptr);
  std::vector<int> subtree_group(static_cast<std::size_t>(n), -1);
  out->groups.resize(spec.coarse.size());
  for (std::size_t g = 0; g < spec.coarse.size(); ++g) {
    const ProfileSpec::Group& group = spec.coarse[g];
    out->groups[g].name = group.name.name;
    for (int pass = 0; pass < 2; ++pass) {
      for (const ProfileName& name : pass == 0 ? group.joints : group.subtrees) {
        int j = -1;
        if (Status s = Lookup(spec, skeleton, name, "coarse group " + infer::Quote(group.name.name), &j);
            !s.ok()) {
          return s;
        }
        if (grouped_at[static_cast<std::size_t>(j)] != nullptr) {
          const int first = group_of[static_cast<std::size_t>(j)];
          return NameError(spec, name,
                           "joint " + infer::Quote(name.name) + " is in two coarse groups: already in " +
                               infer::Quote(spec.coarse[static_cast<std::size_t>(first)].name.name) +
                               LineRef(*grouped_at[static_cast<std::size_t>(j)]));
        }
        grouped_at[static_cast<std::size_t>(j)] = &name;
        group_of[static_cast<std::size_t>(j)] = static_cast<int>(g);
        if (pass == 1) subtree_group[static_cast<std::size_t>(j)] = static_cast<int>(g);
      }
    }
  }
  // Joints not listed join the group of their nearest ancestor listed under `subtrees`.
  std::vector<int> inherited(static_cast<std::size_t>(n), -1);
  for (int j = 0; j < n; ++j) {
    const int p = tree.parent(j);
    const int from_above = p >= 0 ? inherited[static_cast<std::size_t>(p)] : -1;
    const int own = subtree_group[static_cast<std::size_t>(j)];
    inherited[static_cast<std::size_t>(j)] = own >= 0 ? own : from_above;
    int& g = group_of[static_cast<std::size_t>(j)];
    if (g < 0) g = from_above;
    if (g >= 0) out->groups[static_cast<std::size_t>(g)].joints.push_back(j);
  }
  return Status::Ok();
}

Status LoadProfile(std::string_view text, std::string_view source, const Skeleton& skeleton,
                   Profile* out) {
  ProfileSpec spec;
  if (Status s = ParseProfileSpec(text, source, &spec); !s.ok()) return s;
  return ResolveProfile(spec, skeleton, out);
}

Status LoadProfileFile(const std::string& path, const Skeleton& skeleton, Profile* out) {
  std::string text;
  if (Status s = formats::ReadFileInto(path, &text); !s.ok()) return s;
  return LoadProfile(text, path, skeleton, out);
}

std::string ProfileToToml(const Profile& profile, const Skeleton& skeleton) {
  const infer::Tree tree(skeleton);
  const int n = tree.size();
  auto name = [&](int j) { return ProfileName{skeleton.names[static_cast<std::size_t>(j)]}; };
  ProfileSpec file;
  for (Role r : kAllRoles) file.roles[infer::RoleIndex(r)] = name(profile.joint(r));
  // Every non-trivial pair, and self pairs wherever inference over the unlisted joints would
  // otherwise pair them differently, so that loading this text gives back the same mirror.
  std::vector<int> listed(static_cast<std::size_t>(n), -1);
  std::vector<std::pair<int, int>> pairs;
  for (int j = 0; j < n; ++j) {
    const int m = profile.mirror[static_cast<std::size_t>(j)];
    if (m > j) {
      pairs.emplace_back(tree.name_info(j).side == Side::kRight ? m : j,
                         tree.name_info(j).side == Side::kRight ? j : m);
      listed[static_cast<std::size_t>(j)] = m;
      listed[static_cast<std::size_t>(m)] = j;
    }
  }
  for (bool changed = true; changed;) {
    changed = false;
    std::vector<int> resolved = listed;
    infer::InferMirror(tree, &resolved, nullptr);
    for (int j = 0; j < n; ++j) {
      if (resolved[static_cast<std::size_t>(j)] != profile.mirror[static_cast<std::size_t>(j)]) {
        pairs.emplace_back(j, j);
        listed[static_cast<std::size_t>(j)] = j;
        changed = true;
      }
    }
  }
  std::sort(pairs.begin(), pairs.end(), [](const auto& a, const auto& b) {
    return std::min(a.first, a.second) < std::min(b.first, b.second);
  });
  file.has_mirror = true;
  for (const auto& [a, b] : pairs) file.mirror_pairs.push_back({name(a), name(b)});
  for (const CoarseGroup& group : profile.groups) {
    ProfileSpec::Group& g = file.coarse.emplace_back();
    g.name = ProfileName{group.name};
    for (int j : group.joints) g.joints.push_back(name(j));
  }
  return formats::ProfileFileToToml(file);
}

}  // namespace mocapforge::features
