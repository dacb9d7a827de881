// SHA-256 by OpenSSL's EVP digest interface (see sha256.h for why not a C++ loop).
#include "formats/sha256.h"

#include <fcntl.h>
#include <openssl/evp.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <vector>

namespace mocapforge::formats {
namespace {

// EVP failures here mean a broken libcrypto (out of memory, or no default provider): there is
// no result to return, so stop loudly rather than hash nothing.
[[noreturn]] void Fatal(const char* what) {
  std::fprintf(stderr, "mocapforge: OpenSSL SHA-256 failed: %s\n", what);
  std::abort();
}

}  // namespace

struct Sha256::Context {
  EVP_MD_CTX* md = nullptr;
  Context() : md(EVP_MD_CTX_new()) {
    if (md == nullptr) Fatal("EVP_MD_CTX_new");
    Reset();
  }
  ~Context() { EVP_MD_CTX_free(md); }
  void Reset() {
    if (EVP_DigestInit_ex(md, EVP_sha256(), nullptr) != 1) Fatal("EVP_DigestInit_ex");
  }
};

Sha256::Sha256() : ctx_(std::make_unique<Context>()) {}
Sha256::~Sha256() = default;
Sha256::Sha256(Sha256&&) noexcept = default;
Sha256& Sha256::operator=(Sha256&&) noexcept = default;

void Sha256::Update(const void* data, std::size_t size) {
  if (size == 0) return;
  if (EVP_DigestUpdate(ctx_->md, data, size) != 1) Fatal("EVP_DigestUpdate");
}

std::array<std::uint8_t, 32> Sha256::Finish() {
  std::array<std::uint8_t, 32> digest{};
  unsigned int length = 0;
  if (EVP_DigestFinal_ex(ctx_->md, digest.data(), &length) != 1 || length != digest.size()) {
    Fatal("EVP_DigestFinal_ex");
  }
  ctx_->Reset();
  return digest;
}

std::string Sha256::FinishHex() {
  static constexpr char kHex[] = "0123456789abcdef";
  std::string hex;
  hex.reserve(64);
  for (std::uint8_t byte : Finish()) {
    hex.push_back(kHex[byte >> 4]);
    hex.push_back(kHex[byte & 15]);
  }
  return hex;
}

std::string Sha256Hex(std::string_view data) {
  Sha256 h;
  h.Update(data);
  return h.FinishHex();
}

Status Sha256File(const std::string& path, std::string* hex) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    return Status::Error(ErrorKind::kBadInput, path + ": cannot open: " + std::strerror(errno));
  }
  Sha256 h;
  std::vector<char> buf(1 << 20);
  for (;;) {
    const ssize_t n = ::read(fd, buf.data(), buf.size());
    if (n < 0) {
      if (errno == EINTR) continue;
      const Status s =
          Status::Error(ErrorKind::kBadInput, path + ": read failed: " + std::strerror(errno));
      ::close(fd);
      return s;
    }
    if (n == 0) break;
    h.Update(buf.data(), static_cast<std::size_t>(n));
  }
  ::close(fd);
  *hex = h.FinishHex();
  return Status::Ok();
}

}  // namespace mocapforge::formats
