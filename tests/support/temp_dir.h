// Test support shared by the test binaries: a fresh temporary directory, removed with its
// contents when the object goes (kept when MOCAPFORGE_KEEP_TEST_DIRS is set, to look at what a
// failing test wrote). The name is "<tmp>/mocapforge-<tag>-XXXXXX" (mkdtemp), the tag being
// the running test's "Suite.Name" unless one is given.
#pragma once

#include <gtest/gtest.h>
#include <stdlib.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>
#include <system_error>

namespace mocapforge::testing {

class TempDir {
 public:
  explicit TempDir(std::string tag = "") {
    if (tag.empty()) {
      const ::testing::TestInfo* info = ::testing::UnitTest::GetInstance()->current_test_info();
      tag = info != nullptr ? std::string(info->test_suite_name()) + "." + info->name() : "test";
    }
    for (char& c : tag) {
      if (c == '/' || c == ' ') c = '_';  // parameterised names contain '/'
    }
    std::string pattern =
        (std::filesystem::temp_directory_path() / ("mocapforge-" + tag + "-XXXXXX")).string();
    if (::mkdtemp(pattern.data()) != nullptr) path_ = pattern;
  }
  ~TempDir() {
    if (path_.empty() || std::getenv("MOCAPFORGE_KEEP_TEST_DIRS") != nullptr) return;
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;

  // Whether the directory was created (tests ASSERT_TRUE(dir.ok()) where it matters).
  bool ok() const { return !path_.empty(); }
  const std::string& path() const { return path_; }
  std::string operator/(const std::string& relative) const { return path_ + "/" + relative; }
  // Writes `bytes` to the file `relative` (its directory must exist); returns its path.
  std::string Write(const std::string& relative, std::string_view bytes) const {
    const std::string p = *this / relative;
    std::ofstream(p, std::ios::binary).write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    return p;
  }

 private:
  std::string path_;
};

}  // namespace mocapforge::testing
