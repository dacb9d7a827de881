// libFuzzer target for the config loader (formats/config.h): TOML text parsed from memory
// with LoadConfig, once without a base directory (paths kept as written) and once with one
// (relative paths resolved against it).
//
// Checks: an error is kConfig and every one of its lines reads "fuzz.toml:<line>:<col>: ..."
// with a 1-based position; a config that loads passes Config::Check(); ToToml of it loads
// again (same base directory) to an equal Config, and ToToml is stable across that round trip
// (the contract stated in config.h).
// Build and run: scripts/fuzz.sh SECONDS config (fuzz/README.md).
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <string_view>

#include "formats/config.h"
#include "formats/status.h"
#include "fuzz/fuzz_checks.h"

namespace {

using mocapforge::ErrorKind;
using mocapforge::Status;
namespace formats = mocapforge::formats;

constexpr std::string_view kSource = "fuzz.toml";

[[noreturn]] void Fail(const char* what, const std::string& detail = {}) {
  std::fprintf(stderr, "config_fuzzer: %s%s%s\n", what, detail.empty() ? "" : ": ", detail.c_str());
  std::fflush(stderr);
  std::abort();
}

// Every line of a config error: "fuzz.toml:<line>:<col>: <key or 'TOML syntax error'>: ...".
void CheckErrors(const Status& s) {
  if (s.kind() != ErrorKind::kConfig) Fail("config error is not kConfig", s.message());
  const std::string& all = s.message();
  if (all.empty()) Fail("config error without a message");
  std::size_t start = 0;
  while (start <= all.size()) {
    std::size_t stop = all.find('\n', start);
    if (stop == std::string::npos) stop = all.size();
    const std::string_view m(all.data() + start, stop - start);
    if (const char* why = mocapforge::fuzz::LocationProblem(m, kSource)) {
      Fail((std::string("config error line ") + why).c_str(), all);
    }
    start = stop + 1;
  }
}

void RoundTrip(const formats::Config& config, const std::string& base) {
  if (Status s = config.Check(); !s.ok()) {
    Fail("LoadConfig accepted a config that Check() rejects", s.message());
  }
  const std::string text = formats::ToToml(config);
  formats::Config back;
  if (Status s = formats::LoadConfig(text, kSource, &back, base); !s.ok()) {
    Fail("ToToml output does not load", s.message() + "\n--- ToToml:\n" + text);
  }
  if (!(back == config)) Fail("ToToml -> LoadConfig changed the config", text);
  if (formats::ToToml(back) != text) Fail("ToToml is not stable across a round trip", text);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  for (const char* base : {"", "/fuzz/base dir"}) {
    formats::Config config;
    const Status s = formats::LoadConfig(text, kSource, &config, base);
    if (!s.ok()) {
      CheckErrors(s);
      continue;
    }
    if (config.config_dir != base) Fail("config_dir is not the base directory");
    RoundTrip(config, base);
  }
  return 0;
}
