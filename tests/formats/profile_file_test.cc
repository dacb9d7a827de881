// Profile files as read and written by formats/profile_file.h, without a skeleton (the rules
// that need one are tested in tests/features/profile_test.cc).
#include "formats/profile_file.h"

#include <gtest/gtest.h>

#include <string>

namespace mocapforge::formats {
namespace {

constexpr const char* kText = R"(name = "test"
[roles]
hips = "Hips"
left_toe = "LeftToe"

[mirror]
pairs = [["LeftFoot", "RightFoot"], ["Spine", "Spine"]]

[[coarse]]
name = "legs"
joints = ["LeftFoot", "RightFoot"]

[[coarse]]
name = "top"
subtrees = ["Spine"]
)";

TEST(ProfileFile, ParseKeepsNamesAndPositions) {
  ProfileFile f;
  ASSERT_TRUE(ParseProfileFile(kText, "p.toml", &f).ok());
  EXPECT_EQ(f.source, "p.toml");
  ASSERT_TRUE(f.roles[0].has_value());
  EXPECT_EQ(f.roles[0]->name, "Hips");
  EXPECT_EQ(f.roles[0]->line, 3u);
  EXPECT_EQ(f.roles[0]->column, 8u);
  EXPECT_EQ(f.roles[8]->name, "LeftToe");  // kProfileRoleKeys[8] == "left_toe"
  EXPECT_FALSE(f.roles[1].has_value());
  EXPECT_TRUE(f.has_mirror);
  ASSERT_EQ(f.mirror_pairs.size(), 2u);
  EXPECT_EQ(f.mirror_pairs[1][0].name, "Spine");
  EXPECT_TRUE(f.has_coarse);
  ASSERT_EQ(f.coarse.size(), 2u);
  EXPECT_EQ(f.coarse[1].name.name, "top");
  ASSERT_EQ(f.coarse[1].subtrees.size(), 1u);
  EXPECT_TRUE(f.coarse[1].joints.empty());
}

TEST(ProfileFile, WrittenTextReadsBackToTheSameNames) {
  ProfileFile f;
  ASSERT_TRUE(ParseProfileFile(kText, "p.toml", &f).ok());
  const std::string text = ProfileFileToToml(f);
  EXPECT_EQ(text.rfind("# mocapforge skeleton profile", 0), 0u);
  ProfileFile g;
  ASSERT_TRUE(ParseProfileFile(text, "q.toml", &g).ok()) << text;
  for (std::size_t r = 0; r < kProfileRoleCount; ++r) {
    ASSERT_EQ(f.roles[r].has_value(), g.roles[r].has_value());
    if (f.roles[r]) {
      EXPECT_EQ(f.roles[r]->name, g.roles[r]->name);
    }
  }
  ASSERT_EQ(g.mirror_pairs.size(), f.mirror_pairs.size());
  EXPECT_EQ(g.mirror_pairs[0][1].name, "RightFoot");
  ASSERT_EQ(g.coarse.size(), 2u);
  EXPECT_EQ(g.coarse[0].joints.size(), 2u);
  EXPECT_EQ(g.coarse[1].subtrees[0].name, "Spine");
}

TEST(ProfileFile, WriterEscapesControlCharactersAsUnicode) {
  ProfileFile f;
  f.roles[0] = ProfileName{"a\"b\\c\nd"};
  EXPECT_EQ(ProfileFileToToml(f),
            "# mocapforge skeleton profile (docs/profiles.md): joint names, not indices.\n"
            "[roles]\nhips = \"a\\\"b\\\\c\\u000Ad\"\n");
}

TEST(ProfileFile, SchemaErrorsAreConfigErrorsAtTheKey) {
  ProfileFile f;
  const Status st = ParseProfileFile("[roles]\nneck = \"Neck\"\n", "p.toml", &f);
  ASSERT_FALSE(st.ok());
  EXPECT_EQ(st.kind(), ErrorKind::kConfig);
  EXPECT_EQ(st.message(),
            "p.toml:2:1: unknown role 'neck' in [roles] (expected one of hips, left_hip, "
            "right_hip, left_shoulder, right_shoulder, head, left_heel, right_heel, left_toe, "
            "right_toe)");
}

}  // namespace
}  // namespace mocapforge::formats
