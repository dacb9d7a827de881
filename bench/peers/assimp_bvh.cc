// BVH parse throughput of Assimp's importer (Debian libassimp-dev), the peer of
// mocapforge_bvh.cc in bench/peers/run.sh. The file is read into memory once; each import is
// aiImportFileFromMemory(..., flags = 0 (no post-processing), hint "bvh") timed on its own,
// and aiReleaseImport afterwards, outside the clock. Links only libassimp and the standard
// library.
//
//   assimp_bvh [--min-reps N] [--min-time S] FILE.bvh...
//
// Frames reported are the position keys of the first animation channel (Assimp's BVH loader
// makes one key per frame), so a failed or partial import shows up in the output.
#include <assimp/cimport.h>
#include <assimp/scene.h>

#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "bench/peers/peer_timing.h"

namespace peers = mocapforge::bench_peers;

int main(int argc, char** argv) {
  peers::ParseArgs args;
  if (!peers::ParseCommandLine(argc, argv, "assimp_bvh", &args)) return 2;
  const int min_reps = args.min_reps;
  const double min_time_s = args.min_time_s;
  const std::vector<std::string>& files = args.files;
  for (const std::string& path : files) {
    std::string text;
    if (!peers::ReadWholeFile(path, &text)) {
      std::fprintf(stderr, "assimp_bvh: cannot read %s\n", path.c_str());
      return 3;
    }
    std::size_t frames = 0;
    bool failed = false;
    const auto seconds = peers::TimeRepeated(
        [&] {
          const peers::Clock t0 = peers::Now();
          const aiScene* scene = aiImportFileFromMemory(
              text.data(), static_cast<unsigned int>(text.size()), 0u, "bvh");
          const peers::Clock t1 = peers::Now();
          if (scene == nullptr || scene->mNumAnimations == 0 ||
              scene->mAnimations[0]->mNumChannels == 0) {
            std::fprintf(stderr, "assimp_bvh: %s: %s\n", path.c_str(), aiGetErrorString());
            failed = true;
          } else {
            frames = scene->mAnimations[0]->mChannels[0]->mNumPositionKeys;
          }
          aiReleaseImport(scene);  // outside the clock
          return t1 - t0;
        },
        min_reps, min_time_s);
    if (failed) return 3;
    peers::PrintParseLine("assimp", path, text.size(), frames, seconds);
  }
  return 0;
}
