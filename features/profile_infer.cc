// Profile inference from joint names and the kinematic tree (profile_infer.h). The rules are
// written out in docs/profiles.md; the PFNN choices (thigh and upper-arm joints for the facing
// vector, foot and toe joints for contacts) follow Holden et al. 2017, generate_database.py
// (sdr_l, sdr_r, hip_l, hip_r = 18, 25, 2, 7; fid_l = 4, 5 on the 31-joint CMU skeleton).
#include "features/profile_infer.h"

#include <initializer_list>
#include <map>

namespace mocapforge::features {
namespace infer {

Tree::Tree(const Skeleton& s) : skeleton(s) {
  const int n = s.joint_count();
  info.reserve(static_cast<std::size_t>(n));
  depth.assign(static_cast<std::size_t>(n), 0);
  children.resize(static_cast<std::size_t>(n));
  subtree_size.assign(static_cast<std::size_t>(n), 1);
  for (int j = 0; j < n; ++j) {
    info.push_back(AnalyseJointName(s.names[static_cast<std::size_t>(j)]));
    const int p = parent(j);
    if (p >= 0) {
      depth[static_cast<std::size_t>(j)] = depth[static_cast<std::size_t>(p)] + 1;
      children[static_cast<std::size_t>(p)].push_back(j);
    }
  }
  for (int j = n - 1; j >= 0; --j) {
    const int p = parent(j);
    if (p >= 0) subtree_size[static_cast<std::size_t>(p)] += subtree_size[static_cast<std::size_t>(j)];
  }
}

Role SideRole(Role left_role, Side side) {
  for (const auto& [l, r] : kRolePairs) {
    if (l == left_role) return side == Side::kLeft ? l : r;
  }
  return left_role;
}

void Note(std::vector<std::string>* notes, std::string text) {
  if (notes != nullptr) notes->push_back(std::move(text));
}

std::string Quote(std::string_view s) {
  std::string out = "'";
  out.append(s);
  out += '\'';
  return out;
}

void InferMirror(const Tree& tree, std::vector<int>* mirror_io, std::vector<std::string>* notes) {
  std::vector<int>& mirror = *mirror_io;
  const int n = tree.size();
  auto pair = [&](int a, int b) {
    mirror[static_cast<std::size_t>(a)] = b;
    mirror[static_cast<std::size_t>(b)] = a;
  };
  auto open = [&](int j) { return mirror[static_cast<std::size_t>(j)] < 0; };
  auto opposite = [](Side a, Side b) {
    return (a == Side::kLeft && b == Side::kRight) || (a == Side::kRight && b == Side::kLeft);
  };
  // 1. The name with its side token swapped.
  for (int j = 0; j < n; ++j) {
    const JointNameInfo& a = tree.name_info(j);
    if (!open(j) || a.side == Side::kCentre) continue;
    const int m = tree.skeleton.Find(SwapSideToken(tree.name(j), a));
    if (m >= 0 && m != j && open(m) && opposite(a.side, tree.name_info(m).side)) pair(j, m);
  }
  // 2. The same tokens with the opposite side in another spelling ("LeftFoot", "Foot_R"), when
  //    exactly one joint on each side has them.
  std::map<std::string, std::pair<std::vector<int>, std::vector<int>>> by_norm;
  for (int j = 0; j < n; ++j) {
    const JointNameInfo& a = tree.name_info(j);
    if (!open(j) || a.side == Side::kCentre) continue;
    auto& entry = by_norm[a.norm];
    (a.side == Side::kLeft ? entry.first : entry.second).push_back(j);
  }
  for (const auto& [norm, sides] : by_norm) {
    if (sides.first.size() == 1 && sides.second.size() == 1) {
      pair(sides.first[0], sides.second[0]);
    }
  }
  // 3. Tree symmetry: the undecided children of a mirrored pair pair up in order, and under
  //    a centre joint its undecided left and right children pair up in order, when the
  //    counts and subtree sizes agree.
  for (int p = 0; p < n; ++p) {
    int q = mirror[static_cast<std::size_t>(p)];
    if (q < 0) {
      if (tree.name_info(p).side != Side::kCentre) continue;
      q = p;
    }
    if (q < p) continue;
    std::vector<int> a;
    std::vector<int> b;
    if (q == p) {
      for (int c : tree.kids(p)) {
        if (!open(c)) continue;
        if (tree.name_info(c).side == Side::kLeft) a.push_back(c);
        if (tree.name_info(c).side == Side::kRight) b.push_back(c);
      }
    } else {
      // All undecided children; if the counts differ, only those without a side token (a
      // sided name that found no counterpart is a one-sided joint, e.g. a prop).
      for (bool centre_only : {false, true}) {
        a.clear();
        b.clear();
        for (int c : tree.kids(p)) {
          if (open(c) && (!centre_only || tree.name_info(c).side == Side::kCentre)) a.push_back(c);
        }
        for (int c : tree.kids(q)) {
          if (open(c) && (!centre_only || tree.name_info(c).side == Side::kCentre)) b.push_back(c);
        }
        if (a.size() == b.size()) break;
      }
    }
    if (a.empty() || a.size() != b.size()) continue;
    bool same_shape = true;
    for (std::size_t i = 0; i < a.size(); ++i) {
      same_shape = same_shape && tree.subtree(a[i]) == tree.subtree(b[i]);
    }
    if (!same_shape) continue;
    for (std::size_t i = 0; i < a.size(); ++i) {
      pair(a[i], b[i]);
      if (notes != nullptr) {
        notes->push_back("mirror: paired " + Quote(tree.name(a[i])) + " with " +
                         Quote(tree.name(b[i])) + " by tree symmetry");
      }
    }
  }
  // 4. Everything else mirrors to itself.
  for (int j = 0; j < n; ++j) {
    if (!open(j)) continue;
    mirror[static_cast<std::size_t>(j)] = j;
    if (notes != nullptr && tree.name_info(j).side != Side::kCentre) {
      notes->push_back("mirror: " + Quote(tree.name(j)) +
                       " has no counterpart on the other side; it mirrors to itself");
    }
  }
}

namespace {

// When only one side of a pair was found, its mirror image stands in for the other.
void MirrorFallback(const Tree& tree, const std::vector<int>& mirror, Role left_role,
                    RoleArray* roles, std::vector<std::string>* notes) {
  const Role right_role = SideRole(left_role, Side::kRight);
  int& l = At(*roles, left_role);
  int& r = At(*roles, right_role);
  auto use = [&](int& dst, int src, Role role) {
    const int m = mirror[static_cast<std::size_t>(src)];
    if (m == src) return;
    dst = m;
    Note(notes, std::string(RoleKey(role)) + ": " + Quote(tree.name(m)) + ", the mirror image of " +
                    Quote(tree.name(src)));
  };
  if (l < 0 && r >= 0) use(l, r, left_role);
  if (r < 0 && l >= 0) use(r, l, right_role);
}

bool SideIs(const Tree& tree, int j, Side s) { return tree.name_info(j).side == s; }

// Heels: the shallowest ankle/foot joint of the side, else the parent of its toe.
void InferHeels(const Tree& tree, RoleArray* roles, std::vector<std::string>* notes) {
  for (Side s : kSides) {
    int& heel = At(*roles, SideRole(Role::kLeftHeel, s));
    if (heel >= 0) continue;
    heel = tree.ShallowestAll([&](int j) { return SideIs(tree, j, s) && IsFoot(tree.name_info(j)); });
    if (heel < 0) {
      const int toe =
          tree.ShallowestAll([&](int j) { return SideIs(tree, j, s) && IsToe(tree.name_info(j)); });
      if (toe >= 0 && tree.parent(toe) >= 0) {
        heel = tree.parent(toe);
        Note(notes, std::string(RoleKey(SideRole(Role::kLeftHeel, s))) + ": no foot/ankle joint; " +
                        "using " + Quote(tree.name(heel)) + ", the parent of the toe " +
                        Quote(tree.name(toe)));
      }
    }
  }
}

// Toes: the shallowest toe joint below the heel, else the heel's first child joint.
void InferToes(const Tree& tree, RoleArray* roles, std::vector<std::string>* notes) {
  for (Side s : kSides) {
    const Role role = SideRole(Role::kLeftToe, s);
    int& toe = At(*roles, role);
    if (toe >= 0) continue;
    const int heel = At(*roles, SideRole(Role::kLeftHeel, s));
    if (heel >= 0) {
      toe = tree.ShallowestAll(
          [&](int j) { return j != heel && tree.Contains(heel, j) && IsToe(tree.name_info(j)); });
      if (toe < 0 && !tree.kids(heel).empty()) {
        toe = tree.kids(heel).front();
        Note(notes, std::string(RoleKey(role)) + ": no toe joint below " + Quote(tree.name(heel)) +
                        "; using its first child " + Quote(tree.name(toe)));
      }
    } else {
      toe = tree.ShallowestAll([&](int j) { return SideIs(tree, j, s) && IsToe(tree.name_info(j)); });
    }
  }
}

// Hips: where the two legs meet, or the nearest Hips/Pelvis joint above that point.
void InferHips(const Tree& tree, RoleArray* roles, std::vector<std::string>* notes) {
  int& hips = At(*roles, Role::kHips);
  if (hips >= 0) return;
  const int lh = At(*roles, Role::kLeftHeel);
  const int rh = At(*roles, Role::kRightHeel);
  const int meet = (lh >= 0 && rh >= 0) ? tree.CommonAncestor(lh, rh) : -1;
  if (meet < 0) {
    hips = tree.ShallowestAll([&](int j) { return IsHipsWord(tree.name_info(j)); });
    return;
  }
  hips = meet;
  for (int j = meet; j >= 0; j = tree.parent(j)) {
    if (IsHipsWord(tree.name_info(j))) {
      hips = j;
      break;
    }
  }
  if (hips != meet) {
    Note(notes, "hips: the legs meet at " + Quote(tree.name(meet)) + "; using " +
                    Quote(tree.name(hips)) + " above it");
  }
}

// Thighs: on the chain from the hips to the heel, the first UpLeg/Thigh joint, else the
// first sided "Hip" joint, else the parent of the knee, else the heel's grandparent.
void InferThighs(const Tree& tree, RoleArray* roles, std::vector<std::string>* notes) {
  const int hips = At(*roles, Role::kHips);
  for (Side s : kSides) {
    const Role role = SideRole(Role::kLeftHip, s);
    int& thigh = At(*roles, role);
    if (thigh >= 0) continue;
    const int heel = At(*roles, SideRole(Role::kLeftHeel, s));
    std::vector<int> chain = tree.PathBelow(hips, heel);
    if (!chain.empty()) chain.pop_back();  // the heel itself
    if (hips < 0 || heel < 0) {            // no chain: any joint of the side
      for (int j = 0; j < tree.size(); ++j) {
        if (SideIs(tree, j, s)) chain.push_back(j);
      }
    }
    auto first = [&](auto pred) {
      for (int j : chain) {
        if (pred(tree.name_info(j))) return j;
      }
      return -1;
    };
    thigh = first(IsThigh);
    if (thigh < 0) thigh = first(IsSideHip);
    if (thigh < 0 && hips >= 0 && heel >= 0) {
      const int knee = first(IsKnee);
      if (knee >= 0 && knee != chain.front()) {
        thigh = tree.parent(knee);
      } else if (chain.size() >= 2) {
        thigh = chain[chain.size() - 2];
      } else if (!chain.empty()) {
        thigh = chain.front();
      }
      if (thigh >= 0) {
        Note(notes, std::string(RoleKey(role)) + ": no thigh/hip name on the leg; using " +
                        Quote(tree.name(thigh)) + " by its place in the chain");
      }
    }
  }
}

// Shoulders: the upper-arm joint (PFNN's sdr_l is CMU's LeftArm): the shallowest
// Arm/UpperArm joint of the side, else Shoulder/Shldr, else the parent of the
// forearm/elbow, else the grandparent of the hand.
void InferShoulders(const Tree& tree, RoleArray* roles, std::vector<std::string>* notes) {
  for (Side s : kSides) {
    const Role role = SideRole(Role::kLeftShoulder, s);
    int& shoulder = At(*roles, role);
    if (shoulder >= 0) continue;
    auto of_side = [&](auto pred) {
      return tree.ShallowestAll([&](int j) { return SideIs(tree, j, s) && pred(tree.name_info(j)); });
    };
    shoulder = of_side(IsUpperArm);
    if (shoulder < 0) shoulder = of_side(IsShoulderWord);
    if (shoulder < 0) {
      const int forearm = of_side(IsForearm);
      const int hand = of_side(IsHand);
      if (forearm >= 0) {
        shoulder = tree.parent(forearm);
      } else if (hand >= 0 && tree.parent(hand) >= 0) {
        shoulder = tree.parent(tree.parent(hand));
      }
      if (shoulder >= 0) {
        Note(notes, std::string(RoleKey(role)) + ": no arm/shoulder name; using " +
                        Quote(tree.name(shoulder)) + " by its place above the forearm/hand");
      }
    }
  }
}

// The top of the spine: from the hips down the centre children (the largest subtree first)
// to the last one.
int SpineTop(const Tree& tree, int hips) {
  int top = hips;
  for (;;) {
    int next = -1;
    for (int c : tree.kids(top)) {
      if (tree.name_info(c).side != Side::kCentre) continue;
      if (next < 0 || tree.subtree(c) > tree.subtree(next)) next = c;
    }
    if (next < 0) return top;
    top = next;
  }
}

// Head: the shallowest centre "Head" joint, else a centre "Head..." joint that does not end
// a chain, else Skull, else the top of the spine.
void InferHead(const Tree& tree, RoleArray* roles, std::vector<std::string>* notes) {
  int& head = At(*roles, Role::kHead);
  if (head >= 0) return;
  auto centre = [&](auto pred) {
    return tree.ShallowestAll([&](int j) {
      const JointNameInfo& n = tree.name_info(j);
      return n.side == Side::kCentre && pred(n);
    });
  };
  head = centre([](const JointNameInfo& n) { return n.key == "head"; });
  if (head < 0) {
    head = centre([](const JointNameInfo& n) { return !n.terminal && n.key.starts_with("head"); });
  }
  if (head < 0) {
    head = centre([](const JointNameInfo& n) { return n.key == "skull" || n.key == "cranium"; });
  }
  const int hips = At(*roles, Role::kHips);
  if (head < 0 && hips >= 0) {
    const int top = SpineTop(tree, hips);
    if (top != hips) {
      head = top;
      Note(notes, "head: no head name; using " + Quote(tree.name(head)) + ", the top of the spine");
    }
  }
}

}  // namespace

void InferRoles(const Tree& tree, const std::vector<int>& mirror, RoleArray* roles_io,
                std::vector<std::string>* notes) {
  InferHeels(tree, roles_io, notes);
  MirrorFallback(tree, mirror, Role::kLeftHeel, roles_io, notes);
  InferToes(tree, roles_io, notes);
  MirrorFallback(tree, mirror, Role::kLeftToe, roles_io, notes);
  InferHips(tree, roles_io, notes);
  InferThighs(tree, roles_io, notes);
  MirrorFallback(tree, mirror, Role::kLeftHip, roles_io, notes);
  InferShoulders(tree, roles_io, notes);
  MirrorFallback(tree, mirror, Role::kLeftShoulder, roles_io, notes);
  InferHead(tree, roles_io, notes);
}

// "no joint for role 'x' (set roles.x in the profile)" for every missing role.
Status MissingRoles(const RoleArray& roles) {
  std::string message;
  for (Role r : kAllRoles) {
    if (At(roles, r) >= 0) continue;
    if (!message.empty()) message += "; ";
    message += "no joint for role '";
    message += RoleKey(r);
    message += "' (set roles.";
    message += RoleKey(r);
    message += " in the profile)";
  }
  return message.empty() ? Status::Ok() : Status::Error(ErrorKind::kBadInput, message);
}

// The first role whose joint the mirror does not map as expected (left <-> right, hips and
// head to themselves), as a message; empty if all agree.
std::string MirrorRoleMismatch(const Tree& tree, const std::vector<int>& mirror,
                               const RoleArray& roles, Role* bad_role) {
  auto m = [&](int j) { return mirror[static_cast<std::size_t>(j)]; };
  for (Role r : {Role::kHips, Role::kHead}) {
    const int j = At(roles, r);
    if (m(j) != j) {
      *bad_role = r;
      return "roles." + std::string(RoleKey(r)) + " " + Quote(tree.name(j)) +
             " must be a centre joint, but the mirror pairs it with " + Quote(tree.name(m(j)));
    }
  }
  for (const auto& [lr, rr] : kRolePairs) {
    const int l = At(roles, lr);
    const int r = At(roles, rr);
    if (m(l) != r) {
      *bad_role = lr;
      return "roles." + std::string(RoleKey(lr)) + " " + Quote(tree.name(l)) + " and roles." +
             std::string(RoleKey(rr)) + " " + Quote(tree.name(r)) +
             " are not a mirror pair (the mirror maps " + Quote(tree.name(l)) + " to " +
             Quote(tree.name(m(l))) + ")";
    }
  }
  return {};
}

std::vector<CoarseGroup> InferGroups(const Tree& tree, const RoleArray& roles,
                                     std::vector<std::string>* notes) {
  const int n = tree.size();
  std::vector<int> group_of(static_cast<std::size_t>(n), -1);
  std::vector<std::string> names;
  auto new_group = [&](std::string name) {
    names.push_back(std::move(name));
    return static_cast<int>(names.size()) - 1;
  };
  auto assign = [&](int j, int g) {
    if (group_of[static_cast<std::size_t>(j)] < 0) group_of[static_cast<std::size_t>(j)] = g;
  };
  auto assign_subtree = [&](int root, int g) {
    for (int j = root; j < n; ++j) {
      if (tree.Contains(root, j)) assign(j, g);
    }
  };
  const int hips = At(roles, Role::kHips);
  // The first joint of a limb: the shallowest joint on the path from the hips to `joint`
  // whose subtree holds no role joint other than `own`.
  auto chain_start = [&](int joint, std::initializer_list<int> own) {
    for (int j : tree.PathBelow(hips, joint)) {
      bool clean = true;
      for (Role r : kAllRoles) {
        const int rj = At(roles, r);
        if (std::find(own.begin(), own.end(), rj) != own.end()) continue;
        if (tree.Contains(j, rj)) clean = false;
      }
      if (clean) return j;
    }
    return joint;
  };
  const std::array<Side, 2> sides = {Side::kLeft, Side::kRight};
  for (Side s : sides) {
    const std::string side = s == Side::kLeft ? "left_" : "right_";
    // Leg: [start, knee) is the thigh, the knee's subtree the shin and foot.
    const int thigh = At(roles, SideRole(Role::kLeftHip, s));
    const int heel = At(roles, SideRole(Role::kLeftHeel, s));
    const int toe = At(roles, SideRole(Role::kLeftToe, s));
    const int leg = chain_start(thigh, {thigh, heel, toe});
    const std::vector<int> lower_leg = tree.PathBelow(thigh, heel);
    int knee = -1;
    for (int j : lower_leg) {
      if (IsKnee(tree.name_info(j))) {
        knee = j;
        break;
      }
    }
    if (knee < 0 && !lower_leg.empty()) knee = lower_leg.front();
    if (knee >= 0) {
      assign_subtree(knee, new_group(side + "shin_foot"));
      assign_subtree(leg, new_group(side + "thigh"));
    } else {
      assign_subtree(leg, new_group(side + "leg"));
    }
    // Arm: [start, elbow) is the upper arm (with the clavicle), the elbow's subtree the
    // forearm and hand.
    const int shoulder = At(roles, SideRole(Role::kLeftShoulder, s));
    const int arm = chain_start(shoulder, {shoulder});
    int elbow = tree.ShallowestAll([&](int j) {
      return j != shoulder && tree.Contains(shoulder, j) && IsForearm(tree.name_info(j));
    });
    if (elbow < 0) {
      for (int c : tree.kids(shoulder)) {
        if (elbow < 0 || tree.subtree(c) > tree.subtree(elbow)) elbow = c;
      }
    }
    if (elbow >= 0) {
      assign_subtree(elbow, new_group(side + "forearm_hand"));
      assign_subtree(arm, new_group(side + "upper_arm"));
    } else {
      assign_subtree(arm, new_group(side + "arm"));
    }
  }
  // Centre: the hips, the spine between the hips and the neck in two halves (the lower half
  // takes the odd joint), the neck and head.
  assign(hips, new_group("hips"));
  const int head = At(roles, Role::kHead);
  std::vector<int> spine = tree.PathBelow(hips, head);
  if (!spine.empty()) spine.pop_back();  // the head itself
  int neck = -1;
  for (std::size_t i = 0; i < spine.size(); ++i) {
    if (IsNeck(tree.name_info(spine[i]))) {
      neck = spine[i];
      spine.resize(i);
      break;
    }
  }
  assign_subtree(neck >= 0 ? neck : head, new_group("neck_head"));
  std::vector<int> free_spine;
  for (int j : spine) {
    if (group_of[static_cast<std::size_t>(j)] < 0) free_spine.push_back(j);
  }
  if (free_spine.size() == 1) {
    assign(free_spine.front(), new_group("spine"));
  } else if (free_spine.size() >= 2) {
    const std::size_t lower = (free_spine.size() + 1) / 2;
    const int g_lower = new_group("spine_lower");
    const int g_upper = new_group("spine_upper");
    for (std::size_t i = 0; i < free_spine.size(); ++i) {
      assign(free_spine[i], i < lower ? g_lower : g_upper);
    }
  }
  // Everything else below the hips (tails, eyes, twist bones) joins its parent's group.
  std::string ungrouped;
  for (int j = 0; j < n; ++j) {
    const int p = tree.parent(j);
    if (group_of[static_cast<std::size_t>(j)] < 0 && p >= 0 &&
        group_of[static_cast<std::size_t>(p)] >= 0) {
      group_of[static_cast<std::size_t>(j)] = group_of[static_cast<std::size_t>(p)];
    }
    if (group_of[static_cast<std::size_t>(j)] < 0) {
      ungrouped += ungrouped.empty() ? "" : ", ";
      ungrouped += Quote(tree.name(j));
    }
  }
  if (!ungrouped.empty()) {
    Note(notes, "coarse: joints outside the hips' subtree are in no group: " + ungrouped);
  }
  std::vector<CoarseGroup> groups(names.size());
  for (std::size_t g = 0; g < names.size(); ++g) groups[g].name = names[g];
  for (int j = 0; j < n; ++j) {
    const int g = group_of[static_cast<std::size_t>(j)];
    if (g >= 0) groups[static_cast<std::size_t>(g)].joints.push_back(j);
  }
  std::erase_if(groups, [](const CoarseGroup& g) { return g.joints.empty(); });
  std::stable_sort(groups.begin(), groups.end(), [](const CoarseGroup& a, const CoarseGroup& b) {
    return a.joints.front() < b.joints.front();
  });
  return groups;
}

void FillRoleNames(const Skeleton& skeleton, const RoleArray& roles, Profile* out) {
  for (Role r : kAllRoles) {
    RoleJoint& rj = out->role(r);
    rj.index = At(roles, r);
    rj.name = skeleton.names[static_cast<std::size_t>(rj.index)];
  }
}

}  // namespace infer

Status InferProfile(const Skeleton& skeleton, Profile* out) {
  *out = Profile();
  const infer::Tree tree(skeleton);
  out->mirror.assign(static_cast<std::size_t>(tree.size()), -1);
  infer::InferMirror(tree, &out->mirror, &out->notes);
  infer::RoleArray roles;
  roles.fill(-1);
  infer::InferRoles(tree, out->mirror, &roles, &out->notes);
  if (Status s = infer::MissingRoles(roles); !s.ok()) return s;
  Role bad = Role::kHips;
  if (std::string m = infer::MirrorRoleMismatch(tree, out->mirror, roles, &bad); !m.empty()) {
    return Status::Error(ErrorKind::kBadInput,
                         m + "; set the roles or [mirror] pairs in the profile");
  }
  infer::FillRoleNames(skeleton, roles, out);
  out->groups = infer::InferGroups(tree, roles, &out->notes);
  return Status::Ok();
}

}  // namespace mocapforge::features
