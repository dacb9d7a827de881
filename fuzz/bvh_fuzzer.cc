// libFuzzer target for the BVH reader (formats::ParseBvh) and what consumes its output:
// features::BuildSkeleton, DecodeLocalMotion and ForwardKinematics, plus a WriteBvh -> ParseBvh
// round trip. Built with clang++ -fsanitize=fuzzer,address,undefined when clang is available
// (fuzz/CMakeLists.txt), and always with the normal compiler into bvh_fuzz_replay, which runs
// the seed corpus as a CTest test. Nothing here catches exceptions: none may be thrown.
//
// Oracles, each aborting with its own message (so crashes can be triaged by message):
//  - a failed parse returns kBadInput with a non-empty "source:line:col: ..." message;
//  - a successful parse satisfies the invariants that bvh.h documents (parents before
//    children, channel layout, frame count, finite values, row-major motion size);
//  - a successful parse always builds a skeleton (BuildSkeleton only re-checks what the reader
//    guarantees, so a rejection there is a disagreement between the two layers);
//  - WriteBvh(parsed) parses again, to the same joints and bit-identical numbers, and writing
//    the re-parsed file gives byte-identical text.
#include <bit>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <string_view>

#include "features/kinematics.h"
#include "features/skeleton.h"
#include "formats/bvh.h"
#include "formats/status.h"
#include "fuzz/fuzz_checks.h"

namespace {

using mocapforge::ErrorKind;
using mocapforge::Status;
namespace formats = mocapforge::formats;
namespace features = mocapforge::features;

constexpr std::string_view kSource = "fuzz.bvh";

[[noreturn]] void Fail(const char* what, const std::string& detail = {}) {
  std::fprintf(stderr, "bvh_fuzzer: %s%s%s\n", what, detail.empty() ? "" : ": ", detail.c_str());
  std::fflush(stderr);
  std::abort();
}

bool SameBits(double a, double b) {
  return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b);
}

bool SameTriple(const std::array<double, 3>& a, const std::array<double, 3>& b) {
  return SameBits(a[0], b[0]) && SameBits(a[1], b[1]) && SameBits(a[2], b[2]);
}

void CheckError(const Status& status) {
  if (status.kind() != ErrorKind::kBadInput) Fail("parse error is not kBadInput", status.message());
  const std::string& m = status.message();
  // "fuzz.bvh:<line>:<col>: <message>"
  if (const char* why = mocapforge::fuzz::LocationProblem(m, kSource)) {
    Fail((std::string("parse error ") + why).c_str(), m);
  }
}

void CheckInvariants(const formats::BvhFile& file) {
  if (file.joints.empty()) Fail("parsed file has no joints");
  std::size_t next_channel = 0;
  for (std::size_t j = 0; j < file.joints.size(); ++j) {
    const formats::BvhJoint& joint = file.joints[j];
    if (joint.parent < -1 || joint.parent >= static_cast<std::int32_t>(j)) {
      Fail("joint parent is not before the joint", joint.name);
    }
    if (j == 0 && joint.parent != -1) Fail("first joint is not a root", joint.name);
    if (joint.name.empty()) Fail("empty joint name");
    if (joint.channel_count > formats::kMaxChannelsPerJoint) Fail("too many channels", joint.name);
    if (joint.first_channel != next_channel) {
      Fail("first_channel is not the running channel sum",
           "joint '" + joint.name + "' (line " + std::to_string(joint.line) + ") has first_channel " +
               std::to_string(joint.first_channel) + ", expected " +
               std::to_string(next_channel));
    }
    next_channel += joint.channel_count;
    for (int a = 0; a < 3; ++a) {
      if (!std::isfinite(joint.offset[static_cast<std::size_t>(a)]) ||
          !std::isfinite(joint.end_site[static_cast<std::size_t>(a)])) {
        Fail("non-finite offset", joint.name);
      }
    }
  }
  if (next_channel != file.channel_count) Fail("channel_count is not the sum over joints");
  if (file.channel_count == 0) Fail("parsed file has no channels");
  if (file.frame_count == 0) Fail("parsed file has no frames");
  if (!(file.frame_time_s > 0.0) || !std::isfinite(file.frame_time_s)) Fail("bad frame time");
  if (file.motion.size() != file.frame_count * file.channel_count) Fail("motion size mismatch");
  for (double v : file.motion) {
    if (!std::isfinite(v)) Fail("non-finite motion value");
  }
}

void CheckSame(const formats::BvhFile& a, const formats::BvhFile& b) {
  if (a.joints.size() != b.joints.size()) {
    Fail("round trip changed the joint count",
         std::to_string(a.joints.size()) + " -> " + std::to_string(b.joints.size()));
  }
  for (std::size_t j = 0; j < a.joints.size(); ++j) {
    const formats::BvhJoint& x = a.joints[j];
    const formats::BvhJoint& y = b.joints[j];
    if (x.name != y.name) Fail("round trip changed a name", "'" + x.name + "' -> '" + y.name + "'");
    if (x.parent != y.parent) Fail("round trip changed a parent", x.name);
    if (!SameTriple(x.offset, y.offset)) Fail("round trip changed an OFFSET", x.name);
    if (x.channel_count != y.channel_count) Fail("round trip changed a channel count", x.name);
    for (std::size_t c = 0; c < x.channel_count; ++c) {
      if (x.channels[c] != y.channels[c]) Fail("round trip changed a channel", x.name);
    }
    if (x.first_channel != y.first_channel) Fail("round trip changed first_channel", x.name);
    if (x.has_end_site != y.has_end_site) Fail("round trip changed has_end_site", x.name);
    if (x.has_end_site && !SameTriple(x.end_site, y.end_site)) {
      Fail("round trip changed an End Site", x.name);
    }
  }
  if (a.frame_count != b.frame_count) Fail("round trip changed the frame count");
  if (!SameBits(a.frame_time_s, b.frame_time_s)) Fail("round trip changed the frame time");
  if (a.channel_count != b.channel_count) Fail("round trip changed the channel count");
  if (a.motion.size() != b.motion.size()) Fail("round trip changed the motion size");
  for (std::size_t i = 0; i < a.motion.size(); ++i) {
    if (!SameBits(a.motion[i], b.motion[i])) {
      Fail("round trip changed a motion value", "index " + std::to_string(i));
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  formats::BvhFile file;
  const Status parsed = formats::ParseBvh(text, kSource, &file);
  if (!parsed.ok()) {
    CheckError(parsed);
    return 0;
  }
  CheckInvariants(file);

  features::Skeleton skeleton;
  if (Status s = features::BuildSkeleton(file, kSource, &skeleton); !s.ok()) {
    Fail("ParseBvh accepted a file that BuildSkeleton rejects", s.message());
  }
  features::LocalMotion local;
  features::DecodeLocalMotion(skeleton, file, &local);
  features::GlobalMotion global;
  features::ForwardKinematics(skeleton, local, &global);
  if (global.position.size() != file.frame_count * file.joints.size() ||
      global.rotation.size() != global.position.size()) {
    Fail("forward kinematics output has the wrong size");
  }

  const std::string written = formats::WriteBvh(file);
  formats::BvhFile reparsed;
  if (Status s = formats::ParseBvh(written, kSource, &reparsed); !s.ok()) {
    Fail("WriteBvh output does not parse", s.message());
  }
  CheckSame(file, reparsed);
  if (formats::WriteBvh(reparsed) != written) Fail("WriteBvh is not stable across a round trip");
  return 0;
}
