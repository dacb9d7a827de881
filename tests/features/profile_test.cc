// Skeleton profiles: name tokens, inference on synthetic skeletons in every common naming
// style (exact roles, pairs and groups), missing roles, the profile TOML (round trip, partial
// files, errors with file:line:column) and inference on the corpus in tests/data/corpus.
#include "features/profile.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "features/skeleton.h"
#include "formats/bvh.h"

namespace mocapforge::features {
namespace {

// A skeleton from (name, parent name) in file order; "" for a root. Offsets are zero: nothing
// in a profile may depend on them.
Skeleton MakeSkeleton(const std::vector<std::pair<std::string, std::string>>& joints) {
  Skeleton s;
  for (const auto& [name, parent] : joints) {
    int p = -1;
    if (!parent.empty()) {
      p = s.Find(parent);
      EXPECT_GE(p, 0) << "test skeleton: parent " << parent << " of " << name << " not yet defined";
    }
    s.names.push_back(name);
    s.parents.push_back(p);
    s.offsets.emplace_back(0.0, 0.0, 0.0);
    s.has_end_site.push_back(false);
    s.end_sites.emplace_back(0.0, 0.0, 0.0);
    s.channels.emplace_back();
  }
  return s;
}

// Role joint names in kAllRoles order: hips, left_hip, right_hip, left_shoulder,
// right_shoulder, head, left_heel, right_heel, left_toe, right_toe.
using RoleNames = std::vector<std::string>;

RoleNames RolesOf(const Profile& p) {
  RoleNames out;
  for (Role r : kAllRoles) out.push_back(p.role(r).name);
  return out;
}

using Pairs = std::vector<std::pair<std::string, std::string>>;
Pairs PairsOf(const Profile& p, const Skeleton& s) {
  Pairs out;
  for (int j = 0; j < s.joint_count(); ++j) {
    const int m = p.mirror[static_cast<std::size_t>(j)];
    if (m > j)
      out.emplace_back(s.names[static_cast<std::size_t>(j)], s.names[static_cast<std::size_t>(m)]);
  }
  return out;
}

using Groups = std::vector<std::pair<std::string, std::vector<std::string>>>;
Groups GroupsOf(const Profile& p, const Skeleton& s) {
  Groups out;
  for (const CoarseGroup& g : p.groups) {
    std::vector<std::string> names;
    for (int j : g.joints) names.push_back(s.names[static_cast<std::size_t>(j)]);
    out.emplace_back(g.name, names);
  }
  return out;
}

// Infers, checks the invariants and the TOML round trip, and returns the profile.
Profile InferOk(const Skeleton& s) {
  Profile p;
  const Status st = InferProfile(s, &p);
  EXPECT_TRUE(st.ok()) << st.message();
  if (!st.ok()) return p;
  const Status check = CheckProfile(p, s);
  EXPECT_TRUE(check.ok()) << check.message();
  for (Role r : kAllRoles) {
    EXPECT_EQ(s.names[static_cast<std::size_t>(p.joint(r))], p.role(r).name);
  }
  Profile back;
  const std::string text = ProfileToToml(p, s);
  const Status load = LoadProfile(text, "roundtrip.toml", s, &back);
  EXPECT_TRUE(load.ok()) << load.message() << "\n" << text;
  EXPECT_TRUE(back == p) << text;
  return p;
}

// ------------------------------------------------------------------------------------------
// The skeletons.

std::vector<std::pair<std::string, std::string>> Cmu31Joints(const std::string& finger_l,
                                                             const std::string& finger_r) {
  return {{"Hips", ""},
          {"LHipJoint", "Hips"},
          {"LeftUpLeg", "LHipJoint"},
          {"LeftLeg", "LeftUpLeg"},
          {"LeftFoot", "LeftLeg"},
          {"LeftToeBase", "LeftFoot"},
          {"RHipJoint", "Hips"},
          {"RightUpLeg", "RHipJoint"},
          {"RightLeg", "RightUpLeg"},
          {"RightFoot", "RightLeg"},
          {"RightToeBase", "RightFoot"},
          {"LowerBack", "Hips"},
          {"Spine", "LowerBack"},
          {"Spine1", "Spine"},
          {"Neck", "Spine1"},
          {"Neck1", "Neck"},
          {"Head", "Neck1"},
          {"LeftShoulder", "Spine1"},
          {"LeftArm", "LeftShoulder"},
          {"LeftForeArm", "LeftArm"},
          {"LeftHand", "LeftForeArm"},
          {"LeftFingerBase", "LeftHand"},
          {finger_l, "LeftFingerBase"},
          {"LThumb", "LeftHand"},
          {"RightShoulder", "Spine1"},
          {"RightArm", "RightShoulder"},
          {"RightForeArm", "RightArm"},
          {"RightHand", "RightForeArm"},
          {"RightFingerBase", "RightHand"},
          {finger_r, "RightFingerBase"},
          {"RThumb", "RightHand"}};
}
Skeleton Cmu31() { return MakeSkeleton(Cmu31Joints("LFingers", "RFingers")); }
// PFNN's retargeted CMU files name the finger tips LeftHandIndex1 / RightHandIndex1.
Skeleton Pfnn31() { return MakeSkeleton(Cmu31Joints("LeftHandIndex1", "RightHandIndex1")); }

Skeleton Bandai22() {
  return MakeSkeleton({{"joint_Root", ""},
                       {"Hips", "joint_Root"},
                       {"Spine", "Hips"},
                       {"Chest", "Spine"},
                       {"Neck", "Chest"},
                       {"Head", "Neck"},
                       {"Shoulder_L", "Chest"},
                       {"UpperArm_L", "Shoulder_L"},
                       {"LowerArm_L", "UpperArm_L"},
                       {"Hand_L", "LowerArm_L"},
                       {"Shoulder_R", "Chest"},
                       {"UpperArm_R", "Shoulder_R"},
                       {"LowerArm_R", "UpperArm_R"},
                       {"Hand_R", "LowerArm_R"},
                       {"UpperLeg_L", "Hips"},
                       {"LowerLeg_L", "UpperLeg_L"},
                       {"Foot_L", "LowerLeg_L"},
                       {"Toes_L", "Foot_L"},
                       {"UpperLeg_R", "Hips"},
                       {"LowerLeg_R", "UpperLeg_R"},
                       {"Foot_R", "LowerLeg_R"},
                       {"Toes_R", "Foot_R"}});
}

const Pairs kCmuPairs = {{"LHipJoint", "RHipJoint"},      {"LeftUpLeg", "RightUpLeg"},
                         {"LeftLeg", "RightLeg"},         {"LeftFoot", "RightFoot"},
                         {"LeftToeBase", "RightToeBase"}, {"LeftShoulder", "RightShoulder"},
                         {"LeftArm", "RightArm"},         {"LeftForeArm", "RightForeArm"},
                         {"LeftHand", "RightHand"},       {"LeftFingerBase", "RightFingerBase"},
                         {"LFingers", "RFingers"},        {"LThumb", "RThumb"}};

const Groups kCmuGroups = {
    {"hips", {"Hips"}},
    {"left_thigh", {"LHipJoint", "LeftUpLeg"}},
    {"left_shin_foot", {"LeftLeg", "LeftFoot", "LeftToeBase"}},
    {"right_thigh", {"RHipJoint", "RightUpLeg"}},
    {"right_shin_foot", {"RightLeg", "RightFoot", "RightToeBase"}},
    {"spine_lower", {"LowerBack", "Spine"}},
    {"spine_upper", {"Spine1"}},
    {"neck_head", {"Neck", "Neck1", "Head"}},
    {"left_upper_arm", {"LeftShoulder", "LeftArm"}},
    {"left_forearm_hand", {"LeftForeArm", "LeftHand", "LeftFingerBase", "LFingers", "LThumb"}},
    {"right_upper_arm", {"RightShoulder", "RightArm"}},
    {"right_forearm_hand", {"RightForeArm", "RightHand", "RightFingerBase", "RFingers", "RThumb"}},
};

const RoleNames kCmuRoles = {"Hips", "LeftUpLeg", "RightUpLeg", "LeftArm",     "RightArm",
                             "Head", "LeftFoot",  "RightFoot",  "LeftToeBase", "RightToeBase"};

const RoleNames kBandaiRoles = {"Hips", "UpperLeg_L", "UpperLeg_R", "UpperArm_L", "UpperArm_R",
                                "Head", "Foot_L",     "Foot_R",     "Toes_L",     "Toes_R"};

const Groups kBandaiGroups = {
    {"hips", {"Hips"}},
    {"spine_lower", {"Spine"}},
    {"spine_upper", {"Chest"}},
    {"neck_head", {"Neck", "Head"}},
    {"left_upper_arm", {"Shoulder_L", "UpperArm_L"}},
    {"left_forearm_hand", {"LowerArm_L", "Hand_L"}},
    {"right_upper_arm", {"Shoulder_R", "UpperArm_R"}},
    {"right_forearm_hand", {"LowerArm_R", "Hand_R"}},
    {"left_thigh", {"UpperLeg_L"}},
    {"left_shin_foot", {"LowerLeg_L", "Foot_L", "Toes_L"}},
    {"right_thigh", {"UpperLeg_R"}},
    {"right_shin_foot", {"LowerLeg_R", "Foot_R", "Toes_R"}},
};

// ------------------------------------------------------------------------------------------
// Names.

TEST(ProfileNames, SideTokens) {
  const std::vector<std::pair<std::string, Side>> cases = {
      {"LeftArm", Side::kLeft},
      {"RightUpLeg", Side::kRight},
      {"LHipJoint", Side::kLeft},
      {"RThumb", Side::kRight},
      {"LFingers", Side::kLeft},
      {"Hip_L", Side::kLeft},
      {"UpperLeg_R", Side::kRight},
      {"l_hip", Side::kLeft},
      {"r_knee", Side::kRight},
      {"thigh.L", Side::kLeft},
      {"shin.R", Side::kRight},
      {"Bip01 L Thigh", Side::kLeft},
      {"Bip01 R Foot", Side::kRight},
      {"mixamorig:LeftFoot", Side::kLeft},
      {"rig|mixamorig:RightHand", Side::kRight},
      {"lShldr", Side::kLeft},
      {"rThigh", Side::kRight},
      {"HandLeft", Side::kLeft},
      {"KneeRight", Side::kRight},
      {"leftfoot", Side::kLeft},
      {"RIGHTHAND", Side::kRight},
      {"LEFT_FOOT", Side::kLeft},
      {"L-Ankle", Side::kLeft},
      {"Foot-R", Side::kRight},
      // None of these is a side.
      {"LowerBack", Side::kCentre},
      {"Leg", Side::kCentre},
      {"LowerLeg", Side::kCentre},
      {"Root", Side::kCentre},
      {"joint_Root", Side::kCentre},
      {"Hips", Side::kCentre},
      {"Lumbar", Side::kCentre},
      {"Rshoulder", Side::kCentre},
      {"Spine1", Side::kCentre},
      {"Bip01 Pelvis", Side::kCentre},
      {"mixamorig:Hips", Side::kCentre},
      {"Head_M", Side::kCentre},
  };
  for (const auto& [name, side] : cases) {
    EXPECT_EQ(SideOfName(name), side) << name;
  }
}

TEST(ProfileNames, MirrorNameSwapsTheSideTokenInPlace) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"LeftArm", "RightArm"},
      {"RightUpLeg", "LeftUpLeg"},
      {"LHipJoint", "RHipJoint"},
      {"Hip_L", "Hip_R"},
      {"l_hip", "r_hip"},
      {"thigh.L", "thigh.R"},
      {"Bip01 L Thigh", "Bip01 R Thigh"},
      {"mixamorig:LeftFoot", "mixamorig:RightFoot"},
      {"LEFT_FOOT", "RIGHT_FOOT"},
      {"lShldr", "rShldr"},
      {"HandLeft", "HandRight"},
      {"leftfoot", "rightfoot"},
      {"Spine", ""},
  };
  for (const auto& [name, mirrored] : cases) EXPECT_EQ(MirrorName(name), mirrored) << name;
}

TEST(ProfileNames, RoleKeys) {
  EXPECT_EQ(RoleKey(Role::kLeftToe), "left_toe");
  EXPECT_EQ(RoleFromKey("right_shoulder"), Role::kRightShoulder);
  EXPECT_FALSE(RoleFromKey("neck").has_value());
  for (Role r : kAllRoles) EXPECT_EQ(RoleFromKey(RoleKey(r)), r);
}

// ------------------------------------------------------------------------------------------
// Inference on synthetic skeletons.

TEST(InferProfile, Cmu31MatchesPfnn) {
  const Skeleton s = Cmu31();
  const Profile p = InferOk(s);
  EXPECT_EQ(RolesOf(p), kCmuRoles);
  // PFNN generate_database.py: sdr_l, sdr_r, hip_l, hip_r = 18, 25, 2, 7; feet 4, 5 / 9, 10;
  // head 16.
  EXPECT_EQ(p.left_shoulder.index, 18);
  EXPECT_EQ(p.right_shoulder.index, 25);
  EXPECT_EQ(p.left_hip.index, 2);
  EXPECT_EQ(p.right_hip.index, 7);
  EXPECT_EQ(p.head.index, 16);
  EXPECT_EQ(p.contact_joints(), (std::array<int, 4>{4, 5, 9, 10}));
  EXPECT_EQ(PairsOf(p, s), kCmuPairs);
  EXPECT_EQ(GroupsOf(p, s), kCmuGroups);
}

TEST(InferProfile, Bandai22RootAboveHips) {
  const Skeleton s = Bandai22();
  const Profile p = InferOk(s);
  EXPECT_EQ(RolesOf(p), kBandaiRoles);
  EXPECT_EQ(p.hips.index, 1);  // Hips, not joint_Root
  EXPECT_EQ(PairsOf(p, s), (Pairs{{"Shoulder_L", "Shoulder_R"},
                                  {"UpperArm_L", "UpperArm_R"},
                                  {"LowerArm_L", "LowerArm_R"},
                                  {"Hand_L", "Hand_R"},
                                  {"UpperLeg_L", "UpperLeg_R"},
                                  {"LowerLeg_L", "LowerLeg_R"},
                                  {"Foot_L", "Foot_R"},
                                  {"Toes_L", "Toes_R"}}));
  EXPECT_EQ(GroupsOf(p, s), kBandaiGroups);  // joint_Root is in no group
}

TEST(InferProfile, MixamoWithNamespace) {
  std::vector<std::pair<std::string, std::string>> j = {
      {"mixamorig:Hips", ""},
      {"mixamorig:Spine", "mixamorig:Hips"},
      {"mixamorig:Spine1", "mixamorig:Spine"},
      {"mixamorig:Spine2", "mixamorig:Spine1"},
      {"mixamorig:Neck", "mixamorig:Spine2"},
      {"mixamorig:Head", "mixamorig:Neck"},
      {"mixamorig:HeadTop_End", "mixamorig:Head"}};
  for (std::string side : {"Left", "Right"}) {
    const std::string m = "mixamorig:" + side;
    j.insert(j.end(), {{m + "Shoulder", "mixamorig:Spine2"},
                       {m + "Arm", m + "Shoulder"},
                       {m + "ForeArm", m + "Arm"},
                       {m + "Hand", m + "ForeArm"},
                       {m + "HandIndex1", m + "Hand"},
                       {m + "HandIndex2", m + "HandIndex1"},
                       {m + "HandThumb1", m + "Hand"}});
  }
  for (std::string side : {"Left", "Right"}) {
    const std::string m = "mixamorig:" + side;
    j.insert(j.end(), {{m + "UpLeg", "mixamorig:Hips"},
                       {m + "Leg", m + "UpLeg"},
                       {m + "Foot", m + "Leg"},
                       {m + "ToeBase", m + "Foot"},
                       {m + "Toe_End", m + "ToeBase"}});
  }
  const Skeleton s = MakeSkeleton(j);
  const Profile p = InferOk(s);
  const std::string m = "mixamorig:";
  EXPECT_EQ(RolesOf(p), (RoleNames{m + "Hips", m + "LeftUpLeg", m + "RightUpLeg", m + "LeftArm",
                                   m + "RightArm", m + "Head", m + "LeftFoot", m + "RightFoot",
                                   m + "LeftToeBase", m + "RightToeBase"}));
  EXPECT_EQ(p.mirror[static_cast<std::size_t>(s.Find(m + "LeftHandIndex2"))],
            s.Find(m + "RightHandIndex2"));
  EXPECT_EQ(PairsOf(p, s).size(), 12u);
  EXPECT_EQ(GroupsOf(p, s),
            (Groups{{"hips", {m + "Hips"}},
                    {"spine_lower", {m + "Spine", m + "Spine1"}},
                    {"spine_upper", {m + "Spine2"}},
                    {"neck_head", {m + "Neck", m + "Head", m + "HeadTop_End"}},
                    {"left_upper_arm", {m + "LeftShoulder", m + "LeftArm"}},
                    {"left_forearm_hand",
                     {m + "LeftForeArm", m + "LeftHand", m + "LeftHandIndex1", m + "LeftHandIndex2",
                      m + "LeftHandThumb1"}},
                    {"right_upper_arm", {m + "RightShoulder", m + "RightArm"}},
                    {"right_forearm_hand",
                     {m + "RightForeArm", m + "RightHand", m + "RightHandIndex1",
                      m + "RightHandIndex2", m + "RightHandThumb1"}},
                    {"left_thigh", {m + "LeftUpLeg"}},
                    {"left_shin_foot",
                     {m + "LeftLeg", m + "LeftFoot", m + "LeftToeBase", m + "LeftToe_End"}},
                    {"right_thigh", {m + "RightUpLeg"}},
                    {"right_shin_foot",
                     {m + "RightLeg", m + "RightFoot", m + "RightToeBase", m + "RightToe_End"}}}));
}

TEST(InferProfile, LowerCasePrefixesPelvisAnkle) {
  // SMPL-like: pelvis, l_hip/l_knee/l_ankle/l_foot, l_collar/l_shoulder/l_elbow/l_wrist.
  std::vector<std::pair<std::string, std::string>> j = {{"pelvis", ""}};
  for (std::string s : {"l_", "r_"}) {
    j.insert(j.end(), {{s + "hip", "pelvis"},
                       {s + "knee", s + "hip"},
                       {s + "ankle", s + "knee"},
                       {s + "foot", s + "ankle"}});
  }
  j.insert(j.end(), {{"spine1", "pelvis"},
                     {"spine2", "spine1"},
                     {"spine3", "spine2"},
                     {"neck", "spine3"},
                     {"head", "neck"}});
  for (std::string s : {"l_", "r_"}) {
    j.insert(j.end(), {{s + "collar", "spine3"},
                       {s + "shoulder", s + "collar"},
                       {s + "elbow", s + "shoulder"},
                       {s + "wrist", s + "elbow"},
                       {s + "hand", s + "wrist"}});
  }
  const Skeleton s = MakeSkeleton(j);
  const Profile p = InferOk(s);
  // No toe joint: the toe is the ankle's child, l_foot (the ball of the foot).
  EXPECT_EQ(RolesOf(p), (RoleNames{"pelvis", "l_hip", "r_hip", "l_shoulder", "r_shoulder", "head",
                                   "l_ankle", "r_ankle", "l_foot", "r_foot"}));
  EXPECT_EQ(PairsOf(p, s).size(), 9u);
  EXPECT_EQ(GroupsOf(p, s), (Groups{{"hips", {"pelvis"}},
                                    {"left_thigh", {"l_hip"}},
                                    {"left_shin_foot", {"l_knee", "l_ankle", "l_foot"}},
                                    {"right_thigh", {"r_hip"}},
                                    {"right_shin_foot", {"r_knee", "r_ankle", "r_foot"}},
                                    {"spine_lower", {"spine1", "spine2"}},
                                    {"spine_upper", {"spine3"}},
                                    {"neck_head", {"neck", "head"}},
                                    {"left_upper_arm", {"l_collar", "l_shoulder"}},
                                    {"left_forearm_hand", {"l_elbow", "l_wrist", "l_hand"}},
                                    {"right_upper_arm", {"r_collar", "r_shoulder"}},
                                    {"right_forearm_hand", {"r_elbow", "r_wrist", "r_hand"}}}));
  bool noted = false;
  for (const std::string& n : p.notes) noted = noted || n.find("left_toe: no toe joint") == 0;
  EXPECT_TRUE(noted);
}

TEST(InferProfile, SuffixesHipKneeAnkle) {
  std::vector<std::pair<std::string, std::string>> j = {{"Pelvis", ""}};
  for (std::string s : {"_L", "_R"}) {
    j.insert(j.end(), {{"Hip" + s, "Pelvis"},
                       {"Knee" + s, "Hip" + s},
                       {"Ankle" + s, "Knee" + s},
                       {"Toes" + s, "Ankle" + s}});
  }
  j.insert(j.end(), {{"Spine", "Pelvis"}, {"Chest", "Spine"}, {"Neck", "Chest"}, {"Head", "Neck"}});
  for (std::string s : {"_L", "_R"}) {
    j.insert(j.end(), {{"Clavicle" + s, "Chest"},
                       {"Shoulder" + s, "Clavicle" + s},
                       {"Elbow" + s, "Shoulder" + s},
                       {"Wrist" + s, "Elbow" + s}});
  }
  const Skeleton s = MakeSkeleton(j);
  const Profile p = InferOk(s);
  EXPECT_EQ(RolesOf(p), (RoleNames{"Pelvis", "Hip_L", "Hip_R", "Shoulder_L", "Shoulder_R", "Head",
                                   "Ankle_L", "Ankle_R", "Toes_L", "Toes_R"}));
  EXPECT_EQ(GroupsOf(p, s), (Groups{{"hips", {"Pelvis"}},
                                    {"left_thigh", {"Hip_L"}},
                                    {"left_shin_foot", {"Knee_L", "Ankle_L", "Toes_L"}},
                                    {"right_thigh", {"Hip_R"}},
                                    {"right_shin_foot", {"Knee_R", "Ankle_R", "Toes_R"}},
                                    {"spine_lower", {"Spine"}},
                                    {"spine_upper", {"Chest"}},
                                    {"neck_head", {"Neck", "Head"}},
                                    {"left_upper_arm", {"Clavicle_L", "Shoulder_L"}},
                                    {"left_forearm_hand", {"Elbow_L", "Wrist_L"}},
                                    {"right_upper_arm", {"Clavicle_R", "Shoulder_R"}},
                                    {"right_forearm_hand", {"Elbow_R", "Wrist_R"}}}));
}

TEST(InferProfile, MaxBipedWithSpaces) {
  // 3ds Max biped: the thighs hang from "Bip01 Spine", the clavicles from "Bip01 Neck".
  std::vector<std::pair<std::string, std::string>> j = {
      {"Bip01", ""}, {"Bip01 Pelvis", "Bip01"}, {"Bip01 Spine", "Bip01 Pelvis"}};
  for (std::string s : {"L", "R"}) {
    const std::string b = "Bip01 " + s + " ";
    j.insert(j.end(), {{b + "Thigh", "Bip01 Spine"},
                       {b + "Calf", b + "Thigh"},
                       {b + "Foot", b + "Calf"},
                       {b + "Toe0", b + "Foot"}});
  }
  j.insert(j.end(), {{"Bip01 Spine1", "Bip01 Spine"}, {"Bip01 Neck", "Bip01 Spine1"}});
  for (std::string s : {"L", "R"}) {
    const std::string b = "Bip01 " + s + " ";
    j.insert(j.end(), {{b + "Clavicle", "Bip01 Neck"},
                       {b + "UpperArm", b + "Clavicle"},
                       {b + "Forearm", b + "UpperArm"},
                       {b + "Hand", b + "Forearm"},
                       {b + "Finger0", b + "Hand"}});
  }
  j.push_back({"Bip01 Head", "Bip01 Neck"});
  const Skeleton s = MakeSkeleton(j);
  const Profile p = InferOk(s);
  EXPECT_EQ(RolesOf(p),
            (RoleNames{"Bip01 Pelvis", "Bip01 L Thigh", "Bip01 R Thigh", "Bip01 L UpperArm",
                       "Bip01 R UpperArm", "Bip01 Head", "Bip01 L Foot", "Bip01 R Foot",
                       "Bip01 L Toe0", "Bip01 R Toe0"}));
  EXPECT_EQ(PairsOf(p, s).size(), 9u);
  EXPECT_EQ(
      GroupsOf(p, s),
      (Groups{{"hips", {"Bip01 Pelvis"}},
              {"spine_lower", {"Bip01 Spine"}},
              {"left_thigh", {"Bip01 L Thigh"}},
              {"left_shin_foot", {"Bip01 L Calf", "Bip01 L Foot", "Bip01 L Toe0"}},
              {"right_thigh", {"Bip01 R Thigh"}},
              {"right_shin_foot", {"Bip01 R Calf", "Bip01 R Foot", "Bip01 R Toe0"}},
              {"spine_upper", {"Bip01 Spine1"}},
              {"neck_head", {"Bip01 Neck", "Bip01 Head"}},
              {"left_upper_arm", {"Bip01 L Clavicle", "Bip01 L UpperArm"}},
              {"left_forearm_hand", {"Bip01 L Forearm", "Bip01 L Hand", "Bip01 L Finger0"}},
              {"right_upper_arm", {"Bip01 R Clavicle", "Bip01 R UpperArm"}},
              {"right_forearm_hand", {"Bip01 R Forearm", "Bip01 R Hand", "Bip01 R Finger0"}}}));
}

TEST(InferProfile, ThighCalfCamelCase) {
  std::vector<std::pair<std::string, std::string>> j = {{"Pelvis", ""}};
  for (std::string s : {"Left", "Right"}) {
    j.insert(j.end(), {{s + "Thigh", "Pelvis"},
                       {s + "Calf", s + "Thigh"},
                       {s + "Ankle", s + "Calf"},
                       {s + "Toe", s + "Ankle"}});
  }
  j.insert(j.end(), {{"Waist", "Pelvis"},
                     {"Torso", "Waist"},
                     {"Neck", "Torso"},
                     {"Head", "Neck"},
                     {"HeadEnd", "Head"}});
  for (std::string s : {"Left", "Right"}) {
    j.insert(j.end(), {{s + "Collar", "Torso"},
                       {s + "UpperArm", s + "Collar"},
                       {s + "LowerArm", s + "UpperArm"},
                       {s + "Wrist", s + "LowerArm"}});
  }
  const Skeleton s = MakeSkeleton(j);
  const Profile p = InferOk(s);
  EXPECT_EQ(RolesOf(p),
            (RoleNames{"Pelvis", "LeftThigh", "RightThigh", "LeftUpperArm", "RightUpperArm", "Head",
                       "LeftAnkle", "RightAnkle", "LeftToe", "RightToe"}));
  EXPECT_EQ(GroupsOf(p, s), (Groups{{"hips", {"Pelvis"}},
                                    {"left_thigh", {"LeftThigh"}},
                                    {"left_shin_foot", {"LeftCalf", "LeftAnkle", "LeftToe"}},
                                    {"right_thigh", {"RightThigh"}},
                                    {"right_shin_foot", {"RightCalf", "RightAnkle", "RightToe"}},
                                    {"spine_lower", {"Waist"}},
                                    {"spine_upper", {"Torso"}},
                                    {"neck_head", {"Neck", "Head", "HeadEnd"}},
                                    {"left_upper_arm", {"LeftCollar", "LeftUpperArm"}},
                                    {"left_forearm_hand", {"LeftLowerArm", "LeftWrist"}},
                                    {"right_upper_arm", {"RightCollar", "RightUpperArm"}},
                                    {"right_forearm_hand", {"RightLowerArm", "RightWrist"}}}));
}

TEST(InferProfile, BlenderDotSuffixes) {
  std::vector<std::pair<std::string, std::string>> j = {{"hips", ""}};
  for (std::string s : {".L", ".R"}) {
    j.insert(j.end(), {{"thigh" + s, "hips"},
                       {"shin" + s, "thigh" + s},
                       {"foot" + s, "shin" + s},
                       {"toe" + s, "foot" + s}});
  }
  j.insert(j.end(), {{"spine", "hips"}, {"chest", "spine"}, {"neck", "chest"}, {"head", "neck"}});
  for (std::string s : {".L", ".R"}) {
    j.insert(j.end(), {{"shoulder" + s, "chest"},
                       {"upper_arm" + s, "shoulder" + s},
                       {"forearm" + s, "upper_arm" + s},
                       {"hand" + s, "forearm" + s}});
  }
  const Skeleton s = MakeSkeleton(j);
  const Profile p = InferOk(s);
  EXPECT_EQ(RolesOf(p), (RoleNames{"hips", "thigh.L", "thigh.R", "upper_arm.L", "upper_arm.R",
                                   "head", "foot.L", "foot.R", "toe.L", "toe.R"}));
  EXPECT_EQ(PairsOf(p, s).size(), 8u);
}

TEST(InferProfile, KinectStyleSideLast) {
  // Kinect v2: SpineBase is where the legs meet; no Hips/Pelvis name anywhere.
  std::vector<std::pair<std::string, std::string>> j = {{"SpineBase", ""}};
  for (std::string s : {"Left", "Right"}) {
    j.insert(j.end(), {{"Hip" + s, "SpineBase"},
                       {"Knee" + s, "Hip" + s},
                       {"Ankle" + s, "Knee" + s},
                       {"Foot" + s, "Ankle" + s}});
  }
  j.insert(j.end(), {{"SpineMid", "SpineBase"},
                     {"SpineShoulder", "SpineMid"},
                     {"Neck", "SpineShoulder"},
                     {"Head", "Neck"}});
  for (std::string s : {"Left", "Right"}) {
    j.insert(j.end(), {{"Shoulder" + s, "SpineShoulder"},
                       {"Elbow" + s, "Shoulder" + s},
                       {"Wrist" + s, "Elbow" + s},
                       {"Hand" + s, "Wrist" + s}});
  }
  const Skeleton s = MakeSkeleton(j);
  const Profile p = InferOk(s);
  EXPECT_EQ(RolesOf(p),
            (RoleNames{"SpineBase", "HipLeft", "HipRight", "ShoulderLeft", "ShoulderRight", "Head",
                       "AnkleLeft", "AnkleRight", "FootLeft", "FootRight"}));
  EXPECT_EQ(GroupsOf(p, s).size(), 12u);
}

TEST(InferProfile, TreeSymmetryPairsUnnamedFingers) {
  std::vector<std::pair<std::string, std::string>> j = Cmu31Joints("LFingers", "RFingers");
  j.insert(j.end(), {{"finger_a", "LeftHand"},
                     {"finger_a_tip", "finger_a"},
                     {"finger_b", "RightHand"},
                     {"finger_b_tip", "finger_b"},
                     {"LeftProp", "LeftHand"}});
  const Skeleton s = MakeSkeleton(j);
  const Profile p = InferOk(s);
  EXPECT_EQ(p.mirror[static_cast<std::size_t>(s.Find("finger_a"))], s.Find("finger_b"));
  EXPECT_EQ(p.mirror[static_cast<std::size_t>(s.Find("finger_a_tip"))], s.Find("finger_b_tip"));
  // A sided joint without a counterpart mirrors to itself, with a note.
  EXPECT_EQ(p.mirror[static_cast<std::size_t>(s.Find("LeftProp"))], s.Find("LeftProp"));
  bool noted = false;
  for (const std::string& n : p.notes)
    noted = noted || n.find("'LeftProp' has no counterpart") != std::string::npos;
  EXPECT_TRUE(noted);
}

TEST(InferProfile, MixedSpellingsPairByTokens) {
  std::vector<std::pair<std::string, std::string>> j = Cmu31Joints("LFingers", "RFingers");
  j.insert(j.end(), {{"LeftEye", "Head"}, {"Eye_R", "Head"}});
  const Skeleton s = MakeSkeleton(j);
  const Profile p = InferOk(s);
  EXPECT_EQ(p.mirror[static_cast<std::size_t>(s.Find("LeftEye"))], s.Find("Eye_R"));
}

// Daz-style figure whose feet end in End Sites: no toe joint.
Skeleton DazNoToes() {
  std::vector<std::pair<std::string, std::string>> j = {
      {"hip", ""}, {"abdomen", "hip"}, {"chest", "abdomen"}, {"neck", "chest"}, {"head", "neck"}};
  for (std::string s : {"l", "r"}) {
    j.insert(j.end(), {{s + "Collar", "chest"},
                       {s + "Shldr", s + "Collar"},
                       {s + "ForeArm", s + "Shldr"},
                       {s + "Hand", s + "ForeArm"}});
  }
  for (std::string s : {"l", "r"}) {
    j.insert(j.end(), {{s + "Thigh", "hip"}, {s + "Shin", s + "Thigh"}, {s + "Foot", s + "Shin"}});
  }
  return MakeSkeleton(j);
}

TEST(InferProfile, MissingRolesAreNamedWithTheirKeys) {
  Profile p;
  const Status st = InferProfile(DazNoToes(), &p);
  ASSERT_FALSE(st.ok());
  EXPECT_EQ(st.kind(), ErrorKind::kBadInput);
  EXPECT_EQ(st.message(),
            "no joint for role 'left_toe' (set roles.left_toe in the profile); "
            "no joint for role 'right_toe' (set roles.right_toe in the profile)");
}

TEST(InferProfile, OneMissingRole) {
  Skeleton s = MakeSkeleton(Cmu31Joints("LFingers", "RFingers"));
  // Without any head name the top of the centre chain stands in.
  s.names[16] = "Top";
  Profile p;
  ASSERT_TRUE(InferProfile(s, &p).ok());
  EXPECT_EQ(p.head.name, "Top");
  // A skeleton with no left toe: the left foot is a leaf.
  std::vector<std::pair<std::string, std::string>> k = Cmu31Joints("LFingers", "RFingers");
  k.erase(k.begin() + 5);  // LeftToeBase
  const Status st = InferProfile(MakeSkeleton(k), &p);
  ASSERT_FALSE(st.ok());
  EXPECT_EQ(st.message(), "no joint for role 'left_toe' (set roles.left_toe in the profile)");
}

TEST(InferProfile, NoLegsNoHipsNoHeels) {
  const Skeleton s = MakeSkeleton({{"Root", ""}, {"Spine", "Root"}, {"Neck", "Spine"}});
  Profile p;
  const Status st = InferProfile(s, &p);
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.message().find("no joint for role 'hips' (set roles.hips in the profile)"),
            std::string::npos);
  EXPECT_NE(
      st.message().find("no joint for role 'right_heel' (set roles.right_heel in the profile)"),
      std::string::npos);
}

// ------------------------------------------------------------------------------------------
// The profile TOML.

TEST(ProfileToml, PartialProfileSetsOnlyTheMissingRoles) {
  const Skeleton s = DazNoToes();
  Profile p;
  const Status st =
      LoadProfile("[roles]\nleft_toe = \"lFoot\"\nright_toe = \"rFoot\"\n", "daz.toml", s, &p);
  ASSERT_TRUE(st.ok()) << st.message();
  EXPECT_EQ(RolesOf(p), (RoleNames{"hip", "lThigh", "rThigh", "lShldr", "rShldr", "head", "lFoot",
                                   "rFoot", "lFoot", "rFoot"}));
  EXPECT_EQ(PairsOf(p, s).size(), 7u);
  EXPECT_EQ(GroupsOf(p, s), (Groups{{"hips", {"hip"}},
                                    {"spine_lower", {"abdomen"}},
                                    {"spine_upper", {"chest"}},
                                    {"neck_head", {"neck", "head"}},
                                    {"left_upper_arm", {"lCollar", "lShldr"}},
                                    {"left_forearm_hand", {"lForeArm", "lHand"}},
                                    {"right_upper_arm", {"rCollar", "rShldr"}},
                                    {"right_forearm_hand", {"rForeArm", "rHand"}},
                                    {"left_thigh", {"lThigh"}},
                                    {"left_shin_foot", {"lShin", "lFoot"}},
                                    {"right_thigh", {"rThigh"}},
                                    {"right_shin_foot", {"rShin", "rFoot"}}}));
  EXPECT_TRUE(CheckProfile(p, s).ok());
}

TEST(ProfileToml, RoundTripIsExact) {
  const Skeleton s = Cmu31();
  Profile p = InferOk(s);
  // Hand-made changes survive: a joint made centre although inference would pair it, and
  // groups in a different order.
  p.mirror[static_cast<std::size_t>(s.Find("LThumb"))] = s.Find("LThumb");
  p.mirror[static_cast<std::size_t>(s.Find("RThumb"))] = s.Find("RThumb");
  std::reverse(p.groups.begin(), p.groups.end());
  const std::string text = ProfileToToml(p, s);
  Profile back;
  const Status st = LoadProfile(text, "x.toml", s, &back);
  ASSERT_TRUE(st.ok()) << st.message();
  EXPECT_TRUE(back == p) << text;
  EXPECT_NE(text.find("[\"LThumb\", \"LThumb\"]"), std::string::npos) << text;
  EXPECT_NE(text.find("left_shoulder = \"LeftArm\""), std::string::npos) << text;
}

TEST(ProfileToml, NamesNeedingEscapes) {
  const Skeleton s = MakeSkeleton({{"Bip01 \"Pelvis\"", ""},
                                   {"L Thigh\\x", "Bip01 \"Pelvis\""},
                                   {"L Calf", "L Thigh\\x"},
                                   {"L Foot", "L Calf"},
                                   {"L Toe", "L Foot"},
                                   {"R Thigh\\x", "Bip01 \"Pelvis\""},
                                   {"R Calf", "R Thigh\\x"},
                                   {"R Foot", "R Calf"},
                                   {"R Toe", "R Foot"},
                                   {"Spine", "Bip01 \"Pelvis\""},
                                   {"Head", "Spine"},
                                   {"L UpperArm", "Spine"},
                                   {"L Forearm", "L UpperArm"},
                                   {"R UpperArm", "Spine"},
                                   {"R Forearm", "R UpperArm"}});
  const Profile p = InferOk(s);  // includes the round trip
  EXPECT_EQ(p.left_hip.name, "L Thigh\\x");
}

TEST(ProfileToml, SubtreesTakeUnlistedDescendants) {
  const Skeleton s = Pfnn31();
  const std::string text = R"([[coarse]]
name = "body"
joints = ["Hips", "LowerBack"]
subtrees = ["LeftUpLeg", "LeftArm"]

[[coarse]]
name = "hand"
subtrees = ["LeftHand"]
joints = ["LeftFoot"]
)";
  Profile p;
  const Status st = LoadProfile(text, "sub.toml", s, &p);
  ASSERT_TRUE(st.ok()) << st.message();
  EXPECT_EQ(
      GroupsOf(p, s),
      (Groups{
          {"body",
           {"Hips", "LeftUpLeg", "LeftLeg", "LeftToeBase", "LowerBack", "LeftArm", "LeftForeArm"}},
          {"hand", {"LeftFoot", "LeftHand", "LeftFingerBase", "LeftHandIndex1", "LThumb"}}}));
}

struct BadProfile {
  const char* text;
  const char* message;  // expected exactly
};

TEST(ProfileToml, ErrorsCarryFileLineColumn) {
  const Skeleton s = Cmu31();
  const std::vector<BadProfile> cases = {
      {"[roles]\nhips = \"Hipz\"\n",
       "p.toml:2:8: unknown joint 'Hipz' in roles.hips (the skeleton has 31 joints, none of that "
       "name)"},
      {"[roles]\nneck = \"Neck\"\n",
       "p.toml:2:1: unknown role 'neck' in [roles] (expected one of hips, left_hip, right_hip, "
       "left_shoulder, right_shoulder, head, left_heel, right_heel, left_toe, right_toe)"},
      {"[roles]\nhips = 3\n",
       "p.toml:2:8: expected a joint name (a string) for roles.hips, found an integer"},
      {"[[coarse]]\nname = \"a\"\njoints = [\"Hips\", \"Spine\"]\n\n[[coarse]]\nname = \"b\"\n"
       "joints = [\"LowerBack\", \"Spine\"]\n",
       "p.toml:7:24: joint 'Spine' is in two coarse groups: already in 'a' (line 3)"},
      {"[[coarse]]\nname = \"a\"\njoints = [\"Hips\", \"Hips\"]\n",
       "p.toml:3:19: joint 'Hips' is in two coarse groups: already in 'a' (line 3)"},
      {"[[coarse]]\nname = \"a\"\njoints = [\"Hips\"]\n[[coarse]]\nname = \"a\"\njoints = "
       "[\"Spine\"]\n",
       "p.toml:5:8: coarse group 'a' is defined twice (first at line 2)"},
      {"[[coarse]]\nname = \"a\"\njoints = [\"Nope\"]\n",
       "p.toml:3:11: unknown joint 'Nope' in coarse group 'a' (the skeleton has 31 joints, none of "
       "that name)"},
      {"[[coarse]]\njoints = [\"Hips\"]\n", "p.toml:1:1: [[coarse]] group without a name"},
      {"[[coarse]]\nname = \"a\"\n",
       "p.toml:1:1: coarse group 'a' lists no joints (give joints or subtrees)"},
      {"[mirror]\npairs = [[\"LeftArm\", \"RightArm\"],\n  [\"LeftArm\", \"RightForeArm\"]]\n",
       "p.toml:3:4: asymmetric mirror pairs: joint 'LeftArm' is already paired with 'RightArm' "
       "(line 2)"},
      {"[mirror]\npairs = [[\"LeftArm\", \"RightArm\"], [\"RightForeArm\", \"RightArm\"]]\n",
       "p.toml:2:52: asymmetric mirror pairs: joint 'RightArm' is already paired with 'LeftArm' "
       "(line 2)"},
      {"[mirror]\npairs = [[\"LeftArm\", \"LeftForeArm\"]]\n",
       "p.toml:2:11: mirror pair 'LeftArm', 'LeftForeArm' joins two left joints"},
      {"[mirror]\npairs = [[\"LeftArm\"]]\n",
       "p.toml:2:10: expected a pair [\"LeftJoint\", \"RightJoint\"] in mirror.pairs"},
      {"[mirror]\npair = []\n", "p.toml:2:1: unknown key 'pair' in [mirror] (expected pairs)"},
      {"[mirror]\npairs = [[\"LeftArm\", \"RightForeArm\"], [\"LeftForeArm\", \"RightArm\"]]\n",
       "p.toml:2:11: roles.left_shoulder 'LeftArm' and roles.right_shoulder 'RightArm' are not a "
       "mirror pair (the mirror maps 'LeftArm' to 'RightForeArm')"},
      {"[roles]\nleft_toe = \"LeftToeBase\"\nright_toe = \"RightFoot\"\n",
       "p.toml:2:12: roles.left_toe 'LeftToeBase' and roles.right_toe 'RightFoot' are not a "
       "mirror pair (the mirror maps 'LeftToeBase' to 'RightToeBase')"},
      {"[roles]\nright_heel = \"RightLeg\"\n",
       "p.toml:2:14: roles.left_heel 'LeftFoot' and roles.right_heel 'RightLeg' are not a "
       "mirror pair (the mirror maps 'LeftFoot' to 'RightFoot')"},
      {"[roles]\nhead = \"LeftHand\"\n",
       "p.toml:2:8: roles.head 'LeftHand' must be a centre joint, but the mirror pairs it with "
       "'RightHand'"},
      {"profile = \"auto\"\n",
       "p.toml:1:1: unknown key 'profile' (expected roles, mirror, coarse, name, description)"},
      {"roles = 1\n", "p.toml:1:9: expected a table for [roles], found an integer"},
      {"[[coarse]]\nname = \"a\"\njoint = [\"Hips\"]\n",
       "p.toml:3:1: unknown key 'joint' in [[coarse]] (expected name, joints, subtrees)"},
  };
  for (const BadProfile& c : cases) {
    Profile p;
    const Status st = LoadProfile(c.text, "p.toml", s, &p);
    ASSERT_FALSE(st.ok()) << c.text;
    EXPECT_EQ(st.message(), c.message) << c.text;
  }
}

TEST(ProfileToml, SyntaxErrorsAreConfigErrorsWithPositions) {
  ProfileSpec spec;
  Status st = ParseProfileSpec("[roles]\nhips = \"Hips\n", "bad.toml", &spec);
  ASSERT_FALSE(st.ok());
  EXPECT_EQ(st.kind(), ErrorKind::kConfig);
  EXPECT_EQ(st.message().rfind("bad.toml:2:", 0), 0u) << st.message();
  st = ParseProfileSpec("[roles\n", "bad.toml", &spec);
  ASSERT_FALSE(st.ok());
  EXPECT_EQ(st.message().rfind("bad.toml:1:", 0), 0u) << st.message();
  // Errors against a skeleton are bad input (the clip is skipped), not config errors.
  Profile p;
  st = LoadProfile("[roles]\nhips = \"Nope\"\n", "p.toml", Cmu31(), &p);
  EXPECT_EQ(st.kind(), ErrorKind::kBadInput);
}

TEST(ProfileToml, MissingRoleAfterPartialFile) {
  Profile p;
  const Status st = LoadProfile("[roles]\nhead = \"head\"\n", "daz.toml", DazNoToes(), &p);
  ASSERT_FALSE(st.ok());
  EXPECT_EQ(st.kind(), ErrorKind::kBadInput);
  EXPECT_EQ(st.message(),
            "daz.toml: no joint for role 'left_toe' (set roles.left_toe in the profile); "
            "no joint for role 'right_toe' (set roles.right_toe in the profile)");
}

TEST(ProfileToml, OneSideGivenTheOtherIsItsMirrorImage) {
  const Skeleton s = DazNoToes();
  Profile p;
  const Status st = LoadProfile("[roles]\nleft_toe = \"lFoot\"\n", "daz.toml", s, &p);
  ASSERT_TRUE(st.ok()) << st.message();
  EXPECT_EQ(p.right_toe.name, "rFoot");
  bool noted = false;
  for (const std::string& n : p.notes)
    noted = noted || n == "right_toe: 'rFoot', the mirror image of 'lFoot'";
  EXPECT_TRUE(noted);
}

TEST(ProfileToml, MissingFile) {
  Profile p;
  const Status st = LoadProfileFile("/nonexistent/profile.toml", Cmu31(), &p);
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.message().find("/nonexistent/profile.toml"), std::string::npos);
}

TEST(ProfileToml, SampleCmu31EqualsInference) {
  for (const Skeleton& s : {Cmu31(), Pfnn31()}) {
    Profile loaded;
    const Status st = LoadProfileFile(MOCAPFORGE_SAMPLES_DIR "/profiles/cmu31.toml", s, &loaded);
    ASSERT_TRUE(st.ok()) << st.message();
    Profile inferred;
    ASSERT_TRUE(InferProfile(s, &inferred).ok());
    EXPECT_TRUE(loaded == inferred) << ProfileToToml(loaded, s);
    EXPECT_EQ(RolesOf(loaded), kCmuRoles);
  }
}

// ------------------------------------------------------------------------------------------
// The corpus in tests/data/corpus.

Skeleton ReadSkeleton(const std::string& path) {
  formats::BvhReader reader;
  formats::BvhFile file;
  Skeleton s;
  Status st = reader.Read(path, &file);
  EXPECT_TRUE(st.ok()) << st.message();
  if (!st.ok()) return s;
  st = BuildSkeleton(file, path, &s);
  EXPECT_TRUE(st.ok()) << st.message();
  return s;
}

TEST(ProfileCorpus, Cmu0101) {
  const Skeleton s = ReadSkeleton(MOCAPFORGE_CORPUS_DIR "/cmu/01_01.bvh");
  ASSERT_EQ(s.joint_count(), 31);
  const Profile p = InferOk(s);
  EXPECT_EQ(RolesOf(p), kCmuRoles);
  EXPECT_EQ((std::array<int, 4>{p.left_shoulder.index, p.right_shoulder.index, p.left_hip.index,
                                p.right_hip.index}),
            (std::array<int, 4>{18, 25, 2, 7}));
  EXPECT_EQ(PairsOf(p, s), kCmuPairs);
  EXPECT_EQ(GroupsOf(p, s), kCmuGroups);
  Profile loaded;
  const Status st = LoadProfileFile(MOCAPFORGE_SAMPLES_DIR "/profiles/cmu31.toml", s, &loaded);
  ASSERT_TRUE(st.ok()) << st.message();
  EXPECT_TRUE(loaded == p);
}

TEST(ProfileCorpus, BandaiAllFiles) {
  for (const char* name :
       {"dataset-2_run_normal_001.bvh", "dataset-2_walk-turn-left_normal_001.bvh",
        "dataset-2_walk_normal_001.bvh", "dataset-2_wave-both-hands_normal_001.bvh"}) {
    SCOPED_TRACE(name);
    const Skeleton s = ReadSkeleton(std::string(MOCAPFORGE_CORPUS_DIR "/bandai/") + name);
    ASSERT_EQ(s.joint_count(), 22);
    const Profile p = InferOk(s);
    EXPECT_EQ(RolesOf(p), kBandaiRoles);
    EXPECT_EQ(GroupsOf(p, s), kBandaiGroups);
    EXPECT_EQ(PairsOf(p, s).size(), 8u);
  }
}

}  // namespace
}  // namespace mocapforge::features
