// SHA-256 (FIPS 180-4) of byte strings and files, as lowercase hex: the content hashes of the
// work-directory cache and the dataset manifest. Thread-safe (no shared state).
//
// The compression function is OpenSSL's libcrypto (EVP, Debian libssl-dev): it uses the x86
// SHA extensions or AVX2 where the CPU has them, about 1.3 GB/s on the reference machine
// against 0.2 GB/s for a portable C++ loop. The manifest hashes every shard, tens of GB on a
// large build, so this was a third of the shard stage's CPU time (bench/README.md).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>

#include "formats/status.h"

namespace mocapforge::formats {

class Sha256 {
 public:
  Sha256();
  ~Sha256();
  Sha256(Sha256&&) noexcept;
  Sha256& operator=(Sha256&&) noexcept;
  Sha256(const Sha256&) = delete;
  Sha256& operator=(const Sha256&) = delete;

  void Update(const void* data, std::size_t size);
  void Update(std::string_view text) { Update(text.data(), text.size()); }
  // The digest of everything updated so far; afterwards the hasher starts again, empty.
  std::array<std::uint8_t, 32> Finish();
  std::string FinishHex();

 private:
  struct Context;
  std::unique_ptr<Context> ctx_;
};

std::string Sha256Hex(std::string_view data);

// Hash of a file's bytes, read in pieces (constant memory).
Status Sha256File(const std::string& path, std::string* hex);

}  // namespace mocapforge::formats
