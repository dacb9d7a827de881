// SHA-256 against the FIPS 180-4 / NIST CAVP example messages, piecewise updates at every
// split point, reuse after Finish, and files (empty, across read sizes, missing).
#include "formats/sha256.h"

#include <gtest/gtest.h>

#include <fstream>
#include <string>

#include "tests/support/temp_dir.h"

namespace mocapforge::formats {
namespace {

TEST(Sha256, FipsExamples) {
  EXPECT_EQ(Sha256Hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(Sha256Hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(Sha256Hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  EXPECT_EQ(Sha256Hex(std::string(1000000, 'a')),
            "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
}

TEST(Sha256, PiecewiseUpdatesEqualOneShot) {
  // 200 bytes: splits before, inside and after the 55/56/64-byte padding boundaries.
  std::string text;
  for (int i = 0; i < 200; ++i) text.push_back(static_cast<char>(i * 37 + 11));
  const std::string whole = Sha256Hex(text);
  for (std::size_t a = 0; a <= text.size(); a += 7) {
    for (std::size_t b = a; b <= text.size(); b += 13) {
      Sha256 h;
      h.Update(text.substr(0, a));
      h.Update(text.substr(a, b - a));
      h.Update(text.substr(b));
      ASSERT_EQ(h.FinishHex(), whole) << a << " " << b;
    }
  }
}

TEST(Sha256, FinishStartsAgain) {
  Sha256 h;
  h.Update("ab");
  h.Update("c");
  EXPECT_EQ(h.FinishHex(), Sha256Hex("abc"));
  EXPECT_EQ(h.FinishHex(), Sha256Hex(""));
  h.Update("abc");
  Sha256 moved = std::move(h);
  EXPECT_EQ(moved.FinishHex(), Sha256Hex("abc"));
}

TEST(Sha256, FilesEqualTheirBytes) {
  testing::TempDir dir("sha256");
  // Sizes around the 1 MiB read buffer.
  for (std::size_t size : {std::size_t{0}, std::size_t{1}, std::size_t{(1 << 20) - 1},
                           std::size_t{1 << 20}, std::size_t{(1 << 20) + 1}, std::size_t{3000001}}) {
    std::string bytes(size, '\0');
    for (std::size_t i = 0; i < size; ++i) bytes[i] = static_cast<char>((i * 2654435761u) >> 13);
    std::string name = "f";
    name += std::to_string(size);  // not "f" + ...: GCC 12's -Wrestrict false positive
    const std::string path = dir / name;
    std::ofstream(path, std::ios::binary).write(bytes.data(), static_cast<std::streamsize>(size));
    std::string hex;
    ASSERT_TRUE(Sha256File(path, &hex).ok()) << size;
    EXPECT_EQ(hex, Sha256Hex(bytes)) << size;
  }
  std::string hex = "unchanged";
  const Status missing = Sha256File(dir / "missing.bin", &hex);
  EXPECT_FALSE(missing.ok());
  EXPECT_NE(missing.message().find("missing.bin: cannot open"), std::string::npos) << missing.message();
  EXPECT_EQ(hex, "unchanged");
}

}  // namespace
}  // namespace mocapforge::formats
