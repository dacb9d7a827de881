// Input discovery (pipeline/inputs.h): glob expansion on a temporary directory tree ('*', '?',
// '[...]', "**", hidden files, literal paths, relative patterns), and the clip ids, duplicates
// and unmatched patterns of ExpandInputs.
#include "pipeline/inputs.h"
#include "tests/support/temp_dir.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace mocapforge::pipeline {
namespace {
namespace fs = std::filesystem;
using Strings = std::vector<std::string>;

using TempDir = ::mocapforge::testing::TempDir;  // tests/support/temp_dir.h

void Touch(const std::string& path) {
  fs::create_directories(fs::path(path).parent_path());
  std::ofstream(path) << "x\n";
}

// The tree most tests glob over.
class InputsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    for (const char* f : {"a.bvh", "b.bvh", "c.txt", "x1.bvh", "x2.bvh", "xa.bvh", ".hidden.bvh",
                          "sub/d.bvh", "sub/deep/e.bvh", "sub/deep/e.txt", "other/f.bvh",
                          "sub-d.bvh", "my clip (1).bvh"}) {
      Touch(tmp_ / f);
    }
    fs::create_directories(tmp_ / "dir.bvh");  // a directory that matches *.bvh
  }
  // Paths relative to the temporary root, for readable expectations.
  Strings Rel(const Strings& paths) const {
    Strings out;
    for (const std::string& p : paths) {
      EXPECT_EQ(p.rfind(tmp_.path() + "/", 0), 0u) << p;
      out.push_back(p.substr(tmp_.path().size() + 1));
    }
    return out;
  }
  Strings Glob(const std::string& relative_pattern) const { return Rel(ExpandGlob(tmp_ / relative_pattern)); }

  TempDir tmp_;
};

TEST_F(InputsTest, StarMatchesWithinOneComponentSortedWithoutHiddenFilesOrDirectories) {
  EXPECT_EQ(Glob("*.bvh"),
            (Strings{"a.bvh", "b.bvh", "my clip (1).bvh", "sub-d.bvh", "x1.bvh", "x2.bvh", "xa.bvh"}));
  EXPECT_EQ(Glob("sub/*"), (Strings{"sub/d.bvh"}));  // sub/deep is a directory
  EXPECT_EQ(Glob("*/d.bvh"), (Strings{"sub/d.bvh"}));
  EXPECT_EQ(Glob("s*/*/e.*"), (Strings{"sub/deep/e.bvh", "sub/deep/e.txt"}));
}

TEST_F(InputsTest, HiddenFilesMatchOnlyAnExplicitDot) {
  EXPECT_EQ(Glob(".*.bvh"), (Strings{".hidden.bvh"}));
  EXPECT_EQ(Glob("?hidden.bvh"), (Strings{}));
}

TEST_F(InputsTest, QuestionMarkAndBrackets) {
  EXPECT_EQ(Glob("x?.bvh"), (Strings{"x1.bvh", "x2.bvh", "xa.bvh"}));
  EXPECT_EQ(Glob("x[0-9].bvh"), (Strings{"x1.bvh", "x2.bvh"}));
  EXPECT_EQ(Glob("x[12].bvh"), (Strings{"x1.bvh", "x2.bvh"}));
  EXPECT_EQ(Glob("x[!0-9].bvh"), (Strings{"xa.bvh"}));
  EXPECT_EQ(Glob("[ab].bvh"), (Strings{"a.bvh", "b.bvh"}));
  EXPECT_EQ(Glob("?.bvh"), (Strings{"a.bvh", "b.bvh"}));
}

TEST_F(InputsTest, DoubleStarMatchesAnyNumberOfDirectoriesIncludingNone) {
  EXPECT_EQ(Glob("**/*.bvh"), (Strings{"a.bvh", "b.bvh", "my clip (1).bvh", "other/f.bvh", "sub-d.bvh",
                                       "sub/d.bvh", "sub/deep/e.bvh", "x1.bvh", "x2.bvh", "xa.bvh"}));
  EXPECT_EQ(Glob("sub/**/*.bvh"), (Strings{"sub/d.bvh", "sub/deep/e.bvh"}));
  EXPECT_EQ(Glob("**/e.txt"), (Strings{"sub/deep/e.txt"}));
  EXPECT_EQ(Glob("sub/**/deep/e.bvh"), (Strings{"sub/deep/e.bvh"}));  // ** = zero directories
  EXPECT_EQ(Glob("**/x?.bvh"), (Strings{"x1.bvh", "x2.bvh", "xa.bvh"}));
}

// BUG (reported, not fixed here): "**" walks with recursive_directory_iterator, which enters
// hidden directories, while '*' and '?' skip hidden names (inputs.cc, Walk). So
// "captures/**/*.bvh" picks up "captures/.trash/x.bvh" but "captures/*/x.bvh" does not.
// Enable once fixed.
TEST_F(InputsTest, DoubleStarDoesNotDescendIntoHiddenDirectories) {
  // As the shell's globstar: ".git" or ".cache" trees are not inputs unless named.
  Touch(tmp_ / ".cache/g.bvh");
  Touch(tmp_ / "sub/.trash/h.bvh");
  EXPECT_EQ(Glob("sub/**/*.bvh"), (Strings{"sub/d.bvh", "sub/deep/e.bvh"}));
  EXPECT_EQ(Glob("**/g.bvh"), (Strings{}));
  EXPECT_EQ(Glob(".cache/**/g.bvh"), (Strings{".cache/g.bvh"}));
}

TEST_F(InputsTest, NoMatchIsEmpty) {
  EXPECT_TRUE(ExpandGlob(tmp_ / "*.xyz").empty());
  EXPECT_TRUE(ExpandGlob(tmp_ / "nodir/*.bvh").empty());
  EXPECT_TRUE(ExpandGlob(tmp_ / "**/*.xyz").empty());
}

TEST_F(InputsTest, ALiteralPathIsReturnedAsIsWhetherOrNotItExists) {
  EXPECT_EQ(ExpandGlob(tmp_ / "a.bvh"), (Strings{tmp_ / "a.bvh"}));
  EXPECT_EQ(ExpandGlob(tmp_ / "missing.bvh"), (Strings{tmp_ / "missing.bvh"}));
  EXPECT_EQ(ExpandGlob("relative/not/there.bvh"), (Strings{"relative/not/there.bvh"}));
}

// Changes the working directory for one test and restores it.
class ScopedChdir {
 public:
  explicit ScopedChdir(const std::string& dir) : old_(fs::current_path()) { fs::current_path(dir); }
  ~ScopedChdir() { fs::current_path(old_); }

 private:
  fs::path old_;
};

TEST_F(InputsTest, RelativePatternsGiveRelativePathsWithoutDotSlash) {
  ScopedChdir cd(tmp_.path());
  EXPECT_EQ(ExpandGlob("sub/*.bvh"), (Strings{"sub/d.bvh"}));
  EXPECT_EQ(ExpandGlob("x?.bvh"), (Strings{"x1.bvh", "x2.bvh", "xa.bvh"}));
  EXPECT_EQ(ExpandGlob("sub/**/*.bvh"), (Strings{"sub/d.bvh", "sub/deep/e.bvh"}));
}

// ------------------------------------------------------------------------------------------
// ExpandInputs.

Strings Ids(const std::vector<InputFile>& inputs) {
  Strings out;
  for (const InputFile& f : inputs) out.push_back(f.id);
  return out;
}

TEST_F(InputsTest, IdsAreRelativeToTheBaseDirectoryWithSlashesAsDashesAndNoExtension) {
  Strings unmatched;
  const std::vector<InputFile> inputs =
      ExpandInputs({tmp_ / "sub/**/*.bvh", tmp_ / "a.bvh", tmp_ / "other/f.bvh"}, tmp_.path(), &unmatched);
  EXPECT_TRUE(unmatched.empty());
  ASSERT_EQ(inputs.size(), 4u);
  EXPECT_EQ(Ids(inputs), (Strings{"sub-d", "sub-deep-e", "a", "other-f"}));
  EXPECT_EQ(inputs[0].path, tmp_ / "sub/d.bvh");
  EXPECT_EQ(inputs[2].path, tmp_ / "a.bvh");
  for (const InputFile& f : inputs) EXPECT_TRUE(f.exists) << f.path;
}

TEST_F(InputsTest, IdsReplaceUnsafeCharacters) {
  Strings unmatched;
  const std::vector<InputFile> inputs = ExpandInputs({tmp_ / "my clip*.bvh"}, tmp_.path(), &unmatched);
  ASSERT_EQ(inputs.size(), 1u);
  EXPECT_EQ(inputs[0].id, "my_clip__1_");
}

TEST_F(InputsTest, OutsideTheBaseDirectoryTheIdIsTheFileName) {
  Strings unmatched;
  const std::vector<InputFile> inputs = ExpandInputs({tmp_ / "sub/deep/e.bvh"}, tmp_ / "other", &unmatched);
  ASSERT_EQ(inputs.size(), 1u);
  EXPECT_EQ(inputs[0].id, "e");
}

TEST_F(InputsTest, CollidingIdsGetNumberSuffixesInListOrder) {
  // "sub-d.bvh" and "sub/d.bvh" both give "sub-d"; "a.bvh" and "a.BVH" both give "a".
  Touch(tmp_ / "a.BVH");
  Strings unmatched;
  const std::vector<InputFile> inputs = ExpandInputs(
      {tmp_ / "sub/d.bvh", tmp_ / "sub-d.bvh", tmp_ / "a.bvh", tmp_ / "a.BVH", tmp_ / "other/../a.BVH"},
      tmp_.path(), &unmatched);
  ASSERT_EQ(inputs.size(), 4u);  // the last one is a.BVH again
  EXPECT_EQ(Ids(inputs), (Strings{"sub-d", "sub-d-2", "a", "a-2"}));
  EXPECT_EQ(inputs[1].path, tmp_ / "sub-d.bvh");
  EXPECT_EQ(inputs[3].path, tmp_ / "a.BVH");
}

// BUG (reported, not fixed here): the "-2" suffix is not checked against the ids already
// given, so a file whose own id is "a-2" collides with the second "a" (inputs.cc,
// ExpandInputs: id_count counts each base id separately). Two inputs then write one clip
// file. Enable once fixed.
TEST_F(InputsTest, SuffixedIdsDoNotCollideWithOtherIds) {
  Touch(tmp_ / "a.BVH");
  Touch(tmp_ / "a-2.bvh");
  Strings unmatched;
  const std::vector<InputFile> inputs =
      ExpandInputs({tmp_ / "a.bvh", tmp_ / "a.BVH", tmp_ / "a-2.bvh"}, tmp_.path(), &unmatched);
  ASSERT_EQ(inputs.size(), 3u);
  Strings ids = Ids(inputs);
  std::sort(ids.begin(), ids.end());
  EXPECT_TRUE(std::adjacent_find(ids.begin(), ids.end()) == ids.end()) << "duplicate id among " << ::testing::PrintToString(Ids(inputs));
}

TEST_F(InputsTest, DuplicatesAreDroppedFirstOccurrenceWins) {
  Strings unmatched;
  const std::vector<InputFile> inputs = ExpandInputs(
      {tmp_ / "x?.bvh", tmp_ / "x1.bvh", tmp_ / "./x2.bvh", tmp_ / "sub/../xa.bvh", tmp_ / "*.bvh"},
      tmp_.path(), &unmatched);
  EXPECT_TRUE(unmatched.empty());
  EXPECT_EQ(Ids(inputs), (Strings{"x1", "x2", "xa", "a", "b", "my_clip__1_", "sub-d"}));
  EXPECT_EQ(inputs[0].path, tmp_ / "x1.bvh");
}

TEST_F(InputsTest, UnmatchedPatternsAreReportedAndMissingLiteralsMarked) {
  Strings unmatched;
  const std::vector<InputFile> inputs =
      ExpandInputs({tmp_ / "*.xyz", tmp_ / "a.bvh", tmp_ / "missing.bvh", tmp_ / "nodir/**/*.bvh"},
                   tmp_.path(), &unmatched);
  EXPECT_EQ(unmatched, (Strings{tmp_ / "*.xyz", tmp_ / "nodir/**/*.bvh"}));
  ASSERT_EQ(inputs.size(), 2u);
  EXPECT_EQ(inputs[0].id, "a");
  EXPECT_TRUE(inputs[0].exists);
  EXPECT_EQ(inputs[1].id, "missing");
  EXPECT_EQ(inputs[1].path, tmp_ / "missing.bvh");
  EXPECT_FALSE(inputs[1].exists);
}

TEST_F(InputsTest, IdsDoNotStartWithADot) {
  Strings unmatched;
  const std::vector<InputFile> inputs = ExpandInputs({tmp_ / ".hidden.bvh"}, tmp_.path(), &unmatched);
  ASSERT_EQ(inputs.size(), 1u);
  EXPECT_EQ(inputs[0].id, "hidden");
}

// BUG (reported, not fixed here): ExpandInputs makes each file's path weakly_canonical (links
// resolved) but takes it relative to base_dir as given (links kept), so the relative path
// starts with ".." and the id falls back to the bare file name ("d"). Ids then depend on how
// the config path was spelled, and files with the same name in different folders collide.
// Enable once fixed.
TEST_F(InputsTest, IdsAreRelativeToABaseDirectoryReachedThroughASymlink) {
  // config_dir is the config file's absolute, lexically normal directory, which may go
  // through a symbolic link (a home directory on another volume, /tmp on macOS). The id must
  // not depend on it: "sub-d", as without the link.
  const std::string link = tmp_ / "link";
  fs::create_directory_symlink(tmp_.path(), link);
  Strings unmatched;
  const std::vector<InputFile> inputs = ExpandInputs({link + "/sub/*.bvh"}, link, &unmatched);
  ASSERT_EQ(inputs.size(), 1u);
  EXPECT_EQ(inputs[0].path, link + "/sub/d.bvh");
  EXPECT_EQ(inputs[0].id, "sub-d");
}

TEST(MirrorIdTest, AppendsTheMirrorSuffix) {
  EXPECT_EQ(MirrorId("cmu-01_01"), "cmu-01_01~mirror");
  EXPECT_NE(MirrorId("a"), "a");
}

}  // namespace
}  // namespace mocapforge::pipeline
