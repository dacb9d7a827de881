// BVH parse throughput of formats::ParseBvh, timed the same way as the peers of
// bench/peers/run.sh (assimp_bvh.cc, numpy_bvh.py): the file is read into memory once, then
// parsed repeatedly; each parse is timed on its own and the median printed.
//
//   mocapforge_bvh [--min-reps N] [--min-time S] FILE.bvh...
//
// Two lines per file: impl "mocapforge" parses into a fresh BvhFile each time (as Assimp
// builds a fresh scene; destroying it is not timed), "mocapforge_reused" reuses one BvhFile
// (the documented way to parse many files, bench/bvh_bench.cc's BM_ParseBvh).
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "bench/peers/peer_timing.h"
#include "formats/bvh.h"

namespace {

namespace formats = mocapforge::formats;
namespace peers = mocapforge::bench_peers;

}  // namespace

int main(int argc, char** argv) {
  peers::ParseArgs args;
  if (!peers::ParseCommandLine(argc, argv, "mocapforge_bvh", &args)) return 2;
  const int min_reps = args.min_reps;
  const double min_time_s = args.min_time_s;
  const std::vector<std::string>& files = args.files;
  for (const std::string& path : files) {
    std::string text;
    if (!peers::ReadWholeFile(path, &text)) {
      std::fprintf(stderr, "mocapforge_bvh: cannot read %s\n", path.c_str());
      return 3;
    }
    std::size_t frames = 0;
    bool failed = false;
    const auto fresh = peers::TimeRepeated(
        [&] {
          auto file = std::make_unique<formats::BvhFile>();
          const peers::Clock t0 = peers::Now();
          const auto status = formats::ParseBvh(text, path, file.get());
          const peers::Clock t1 = peers::Now();
          if (!status.ok()) {
            std::fprintf(stderr, "mocapforge_bvh: %s\n", status.message().c_str());
            failed = true;
          }
          frames = file->frame_count;
          return t1 - t0;  // the BvhFile is destroyed after the clock stops
        },
        min_reps, min_time_s);
    if (failed) return 3;
    peers::PrintParseLine("mocapforge", path, text.size(), frames, fresh);
    formats::BvhFile reused;
    const auto again = peers::TimeRepeated(
        [&] {
          const peers::Clock t0 = peers::Now();
          const auto status = formats::ParseBvh(text, path, &reused);
          const peers::Clock t1 = peers::Now();
          if (!status.ok()) failed = true;
          return t1 - t0;
        },
        min_reps, min_time_s);
    if (failed) return 3;
    peers::PrintParseLine("mocapforge_reused", path, text.size(), reused.frame_count, again);
  }
  return 0;
}
