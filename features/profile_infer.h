// The steps of profile inference (docs/profiles.md) that InferProfile, ResolveProfile and
// ProfileToToml share: the skeleton as a tree with analysed joint names, mirror pairs, roles
// and coarse groups, each filling what is still undecided. Internal to features/profile*.cc.
// Pure functions on value types: thread-safe.
#pragma once

#include <algorithm>
#include <array>
#include <cstddef>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "features/joint_names.h"
#include "features/profile.h"
#include "features/skeleton.h"
#include "formats/status.h"

namespace mocapforge::features::infer {

constexpr std::size_t RoleIndex(Role r) { return static_cast<std::size_t>(r); }

// (left, right) role pairs.
inline constexpr std::array<std::pair<Role, Role>, 4> kRolePairs = {{
    {Role::kLeftHip, Role::kRightHip},
    {Role::kLeftShoulder, Role::kRightShoulder},
    {Role::kLeftHeel, Role::kRightHeel},
    {Role::kLeftToe, Role::kRightToe},
}};
inline constexpr std::array<Side, 2> kSides = {Side::kLeft, Side::kRight};

// The role of `side` in the pair whose left role is `left_role`.
Role SideRole(Role left_role, Side side);

// "'name'"
std::string Quote(std::string_view s);
// Appends `text` to `notes` unless it is null.
void Note(std::vector<std::string>* notes, std::string text);

// The skeleton with each joint's name analysed, depths, children and subtree sizes.
struct Tree {
  const Skeleton& skeleton;
  std::vector<JointNameInfo> info;
  std::vector<int> depth;
  std::vector<std::vector<int>> children;
  std::vector<int> subtree_size;

  explicit Tree(const Skeleton& s);
  int size() const { return skeleton.joint_count(); }
  int parent(int j) const { return skeleton.parents[static_cast<std::size_t>(j)]; }
  const JointNameInfo& name_info(int j) const { return info[static_cast<std::size_t>(j)]; }
  const std::string& name(int j) const { return skeleton.names[static_cast<std::size_t>(j)]; }
  int depth_of(int j) const { return depth[static_cast<std::size_t>(j)]; }
  const std::vector<int>& kids(int j) const { return children[static_cast<std::size_t>(j)]; }
  int subtree(int j) const { return subtree_size[static_cast<std::size_t>(j)]; }

  // a == j or a is an ancestor of j.
  bool Contains(int a, int j) const {
    if (a < 0 || j < 0) return false;
    while (j >= 0 && j > a) j = parent(j);  // parents[i] < i: ancestors have smaller indices
    return j == a;
  }
  // Joints strictly below `a` down to `d` inclusive, top first; empty if d is not below a.
  std::vector<int> PathBelow(int a, int d) const {
    std::vector<int> path;
    if (a < 0 || d < 0 || a == d || !Contains(a, d)) return path;
    for (int j = d; j != a; j = parent(j)) path.push_back(j);
    std::reverse(path.begin(), path.end());
    return path;
  }
  int CommonAncestor(int a, int b) const {
    while (a >= 0 && b >= 0 && a != b) {
      if (a > b)
        a = parent(a);
      else
        b = parent(b);
    }
    return (a >= 0 && b >= 0) ? a : -1;
  }
  // The shallowest joint satisfying `pred`, the first in file order among equals.
  template <typename Pred>
  int ShallowestAll(Pred pred) const {
    int best = -1;
    for (int j = 0; j < size(); ++j) {
      if (!pred(j)) continue;
      if (best < 0 || depth_of(j) < depth_of(best)) best = j;
    }
    return best;
  }
};

// Joint index per role (by RoleIndex); -1 = not decided yet.
using RoleArray = std::array<int, kRoleCount>;
inline int& At(RoleArray& roles, Role r) { return roles[RoleIndex(r)]; }
inline int At(const RoleArray& roles, Role r) { return roles[RoleIndex(r)]; }

// Mirror pairs. mirror[j] == -1 means "not decided yet"; fixed entries are kept. `notes` may
// be null.
void InferMirror(const Tree& tree, std::vector<int>* mirror_io, std::vector<std::string>* notes);
// Roles. roles[r] == -1 means "find it"; set entries are kept and used by the others.
void InferRoles(const Tree& tree, const std::vector<int>& mirror, RoleArray* roles_io,
                std::vector<std::string>* notes);
// "no joint for role 'x' (set roles.x in the profile)" for every missing role.
Status MissingRoles(const RoleArray& roles);
// The first role whose joint the mirror does not map as expected (left <-> right, hips and
// head to themselves), as a message; empty if all agree.
std::string MirrorRoleMismatch(const Tree& tree, const std::vector<int>& mirror,
                               const RoleArray& roles, Role* bad_role);
// Coarse groups: limb chains split at the knee and the elbow, the spine in two halves, the
// neck with the head; every other joint below the hips joins its parent's group.
std::vector<CoarseGroup> InferGroups(const Tree& tree, const RoleArray& roles,
                                     std::vector<std::string>* notes);
// Sets out's role joints (index and name) from `roles`, all set.
void FillRoleNames(const Skeleton& skeleton, const RoleArray& roles, Profile* out);

}  // namespace mocapforge::features::infer
