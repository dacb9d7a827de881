// formats/h5_file.h: attributes beyond the 64 KiB of an object header, byte-identical files
// from identical writes, and nothing at the path before Commit().
#include "formats/h5_file.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "tests/support/temp_dir.h"

namespace mocapforge::formats {
namespace {

std::string Bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// A list of `count` distinct names, and a JSON-like string of about `bytes` bytes.
std::vector<std::string> Names(int count) {
  std::vector<std::string> names;
  for (int i = 0; i < count; ++i) names.push_back("joint_" + std::to_string(i));
  return names;
}
std::string LongText(std::size_t bytes) {
  std::string text = "[";
  for (int i = 0; text.size() < bytes; ++i) text += "{\"id\": \"clip-" + std::to_string(i) + "\"}, ";
  return text + "]";
}

void WriteExample(const std::string& path, const std::vector<std::string>& names,
                  const std::string& text) {
  std::unique_ptr<H5Writer> w;
  ASSERT_TRUE(H5Writer::Create(path, &w).ok());
  const std::vector<float> data = {1.0f, 2.0f, 3.0f, 4.0f, 5.0f, 6.0f};
  const std::vector<std::uint64_t> dims = {2, 3};
  ASSERT_TRUE(w->WriteFloat32("/group/x", data, dims).ok());
  ASSERT_TRUE(w->SetAttribute("/", "joints", names).ok());
  ASSERT_TRUE(w->SetAttribute("/group/x", "clips", text).ok());
  EXPECT_FALSE(std::filesystem::exists(path));  // only the temporary file so far
  ASSERT_TRUE(w->Commit().ok());
}

TEST(H5File, AttributesLargerThanAnObjectHeaderRoundTrip) {
  testing::TempDir dir("h5");
  const std::vector<std::string> names = Names(20000);  // ~240 KB of names
  const std::string text = LongText(300000);
  WriteExample(dir / "a.h5", names, text);
  std::unique_ptr<H5Reader> r;
  ASSERT_TRUE(H5Reader::Open(dir / "a.h5", &r).ok());
  std::vector<std::string> names_back;
  ASSERT_TRUE(r->GetAttribute("/", "joints", &names_back).ok());
  EXPECT_EQ(names_back, names);
  std::string text_back;
  ASSERT_TRUE(r->GetAttribute("/group/x", "clips", &text_back).ok());
  EXPECT_EQ(text_back, text);
  std::vector<std::uint64_t> dims;
  ASSERT_TRUE(r->Shape("/group/x", &dims).ok());
  EXPECT_EQ(dims, (std::vector<std::uint64_t>{2, 3}));
}

TEST(H5File, IdenticalWritesGiveIdenticalBytes) {
  testing::TempDir dir("h5");
  const std::vector<std::string> names = Names(50);
  WriteExample(dir / "a.h5", names, "small");
  // Over a second apart: HDF5's object timestamps, were any written, would differ.
  std::this_thread::sleep_for(std::chrono::milliseconds(1100));
  WriteExample(dir / "b.h5", names, "small");
  const std::string a = Bytes(dir / "a.h5");
  ASSERT_FALSE(a.empty());
  EXPECT_EQ(a, Bytes(dir / "b.h5"));
}

}  // namespace
}  // namespace mocapforge::formats
