// Terrain fitting, mocapforge's side of the PFNN comparison in bench/peers/run.sh: times
// terrain::FitSegment (1 thread) on the synthetic segments of bench/terrain_bench.cc against
// 20,000 placements of 128 x 128-cell patches, and with --dump writes the same inputs for
// bench/peers/numpy_pfnn_fit.py.
//
//   terrain_peer [--segments N] [--reps R] [--exhaustive-reps E] [--bilinear-reps B]
//                [--dump DIR]
//
// World (as bench/terrain_bench.cc, so the figures compare with docs/terrain.md): six
// generated maps (terrain::GenerateTerrainSet(1, 6, 512, 0.05), 513 x 513 samples of 0.05 m,
// origin 0), placements terrain::SamplePatches(extents, 20000, 6.4 m, seed 7). Segment s is
// BenchSegment(s) of tests/support/synthetic_walk.h, as in terrain_bench: a 4 s walk, foot
// points at 30 fps, even s walked on a patch of the sources, odd s on a tilted, slightly bumpy
// floor, 3 mm noise.
//
// Output, one tab-separated line per segment and mode (run.sh parses them):
//   fit <impl> <segment> <points> <flat 0|1> <reps> <median wall s> <median cpu s>
//       <top-k placement indices, comma-separated>
// impl = mocapforge (FitSegment, coarse to fine, the default), mocapforge_exhaustive
// (FitOptions::exhaustive: every placement on every point, the same work numpy does) or
// cpp_bilinear_exhaustive: not FitSegment but a reference for what the rays cost, every
// placement on every point with formats::Heightmap::At (bilinear, no Embree) and the same
// kernels (terrain::ScorePlacements, TopK); no RBF correction.
//
// --dump DIR writes (row-major .npy, little-endian):
//   maps.npy          float32 [6][513][513], heights in m, [map][iz][ix]
//   placements.npy    float64 [20000][4]: source, x, z, yaw (source_from_patch as in
//                     terrain/terrain_fit.h)
//   segNN_contact.npy float64 [n][3]: world x, z, y of the foot-down points
//   segNN_free.npy    float64 [m][3]: world x, z, y of the free feet
//   segNN_airborne.npy float64 [a][3]: world x, z, limit y (none in these walks)
//   meta.json         cell_m, map origins, patch cells, and per segment: origin_xz (the patch
//                     frame origin, terrain::SegmentOrigin), flat, mocapforge's top 10
//                     (coarse to fine and, when timed, exhaustive)
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

#include "bench/peers/peer_timing.h"
#include "terrain/terrain_fit.h"
#include "terrain/terrain_generate.h"
#include "formats/heightmap.h"
#include "terrain/raycaster.h"
#include "terrain/terrain_fitter.h"
#include "tests/support/synthetic_walk.h"

namespace {


namespace formats = mocapforge::formats;
namespace terrain = mocapforge::terrain;
namespace peers = mocapforge::bench_peers;
using terrain::FootSamples;
using terrain::Placement;

constexpr int kCells = 512;
constexpr double kCellM = 0.05;
constexpr int kPatchCells = 128;
constexpr double kPatchM = kPatchCells * kCellM;
constexpr int kPlacements = 20000;

// ---- .npy output ---------------------------------------------------------------------------

template <typename T>
bool WriteNpy(const std::string& path, const std::vector<std::size_t>& shape, const T* data) {
  static_assert(sizeof(T) == 4 || sizeof(T) == 8);
  std::string dims;
  std::size_t count = 1;
  for (std::size_t i = 0; i < shape.size(); ++i) {
    if (i > 0) dims += ", ";
    dims += std::to_string(shape[i]);
    count *= shape[i];
  }
  if (shape.size() == 1) dims += ",";  // "(n,)"; "(6, 513, 513)"
  std::string header = std::string("{'descr': '<f") + (sizeof(T) == 4 ? "4" : "8") +
                       "', 'fortran_order': False, 'shape': (" + dims + "), }";
  const std::size_t unpadded = 10 + header.size() + 1;
  header.append((64 - unpadded % 64) % 64, ' ');
  header.push_back('\n');
  std::ofstream out(path, std::ios::binary);
  const unsigned char magic[8] = {0x93, 'N', 'U', 'M', 'P', 'Y', 1, 0};
  out.write(reinterpret_cast<const char*>(magic), 8);
  const std::uint16_t len = static_cast<std::uint16_t>(header.size());
  const unsigned char len_le[2] = {static_cast<unsigned char>(len & 0xff),
                                   static_cast<unsigned char>(len >> 8)};
  out.write(reinterpret_cast<const char*>(len_le), 2);
  out.write(header.data(), static_cast<std::streamsize>(header.size()));
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(count * sizeof(T)));
  return static_cast<bool>(out);
}

bool WritePoints(const std::string& path, const std::vector<Eigen::Vector2d>& xz,
                 const std::vector<double>& y) {
  std::vector<double> rows;
  rows.reserve(xz.size() * 3);
  for (std::size_t i = 0; i < xz.size(); ++i) {
    rows.insert(rows.end(), {xz[i].x(), xz[i].y(), y[i]});
  }
  return WriteNpy(path, {xz.size(), 3}, rows.data());
}

std::string Indices(const terrain::FitResult& result) {
  std::string s;
  for (const terrain::TerrainVariant& v : result.variants) {
    if (!s.empty()) s += ",";
    s += std::to_string(v.placement_index);
  }
  return s.empty() ? "-" : s;
}

// Top k of every placement on every point, heights from Heightmap::At (bilinear; the ray
// caster's triangulation differs inside a cell by up to (h10 + h01 - h00 - h11) / 4).
std::vector<int> BilinearExhaustive(const std::vector<formats::Heightmap>& maps,
                                    std::span<const Placement> placements, const FootSamples& feet,
                                    const Eigen::Vector2d& origin,
                                    const terrain::FitOptions& options) {
  std::vector<Eigen::Vector2d> xz;
  feet.AllXz(&xz);
  for (Eigen::Vector2d& q : xz) q -= origin;
  std::vector<Eigen::Vector2d> source(xz.size());
  std::vector<double> heights(xz.size());
  std::vector<double> scores(placements.size());
  for (std::size_t p = 0; p < placements.size(); ++p) {
    terrain::SourceFromPatch(placements[p], xz, source);
    const formats::Heightmap& map = maps[static_cast<std::size_t>(placements[p].source)];
    for (std::size_t i = 0; i < xz.size(); ++i) heights[i] = map.At(source[i].x(), source[i].y());
    terrain::ScorePlacements(feet, heights, options, std::span<double>(&scores[p], 1));
  }
  return terrain::TopK(scores, options.k);
}

[[noreturn]] void Die(const std::string& what) {
  std::fprintf(stderr, "terrain_peer: %s\n", what.c_str());
  std::exit(3);
}

}  // namespace

int main(int argc, char** argv) {
  int segments = 20, reps = 5, exhaustive_reps = 1, bilinear_reps = 1;
  std::string dump;
  for (int i = 1; i < argc; ++i) {
    const bool more = i + 1 < argc;
    if (std::strcmp(argv[i], "--segments") == 0 && more) {
      segments = std::atoi(argv[++i]);
    } else if (std::strcmp(argv[i], "--reps") == 0 && more) {
      reps = std::atoi(argv[++i]);
    } else if (std::strcmp(argv[i], "--exhaustive-reps") == 0 && more) {
      exhaustive_reps = std::atoi(argv[++i]);
    } else if (std::strcmp(argv[i], "--bilinear-reps") == 0 && more) {
      bilinear_reps = std::atoi(argv[++i]);
    } else if (std::strcmp(argv[i], "--dump") == 0 && more) {
      dump = argv[++i];
    } else {
      std::fprintf(stderr,
                   "usage: terrain_peer [--segments N] [--reps R] [--exhaustive-reps E] "
                   "[--bilinear-reps B] [--dump DIR]\n");
      return 2;
    }
  }

  const std::vector<formats::Heightmap> maps = terrain::GenerateTerrainSet(1, 6, kCells, kCellM);
  terrain::TerrainRaycaster caster{terrain::RaycasterOptions()};
  for (const formats::Heightmap& m : maps) {
    if (const auto st = caster.AddHeightmap(m); !st.ok()) Die(st.message());
  }
  if (const auto st = caster.Commit(); !st.ok()) Die(st.message());
  std::vector<Placement> placements;
  if (const auto st = terrain::SamplePatches(caster.Extents(), kPlacements, kPatchM, 7,
                                              &placements);
      !st.ok()) {
    Die(st.message());
  }

  nlohmann::json meta;
  if (!dump.empty()) {
    std::vector<float> all;
    nlohmann::json origins = nlohmann::json::array();
    for (const formats::Heightmap& m : maps) {
      all.insert(all.end(), m.heights.begin(), m.heights.end());
      origins.push_back({m.origin_x, m.origin_z});
    }
    if (!WriteNpy(dump + "/maps.npy",
                  {maps.size(), static_cast<std::size_t>(maps[0].depth),
                   static_cast<std::size_t>(maps[0].width)},
                  all.data())) {
      Die("cannot write " + dump + "/maps.npy");
    }
    std::vector<double> rows;
    for (const Placement& p : placements) {
      rows.insert(rows.end(), {static_cast<double>(p.source), p.x, p.z, p.yaw});
    }
    WriteNpy(dump + "/placements.npy", {placements.size(), 4}, rows.data());
    meta["cell_m"] = kCellM;
    meta["map_origins"] = origins;
    meta["patch_cells"] = kPatchCells;
    meta["segments"] = nlohmann::json::array();
  }

  terrain::FitRunOptions run;
  run.threads = 1;
  for (int s = 0; s < segments; ++s) {
    const FootSamples feet = mocapforge::testing::BenchSegment(s, caster, placements);
    terrain::FitOptions options;
    terrain::FitResult result;
    const auto seconds = peers::TimeRepeated(
        [&] {
          const peers::Clock t0 = peers::Now();
          const auto st = terrain::FitSegment(caster, placements, feet, options, &result, run);
          const peers::Clock t1 = peers::Now();
          if (!st.ok()) Die(st.message());
          return t1 - t0;
        },
        reps, 0.0);
    std::printf("fit\tmocapforge\t%d\t%zu\t%d\t%zu\t%.9f\t%.9f\t%s\n", s, feet.size(),
                result.flat ? 1 : 0, seconds.size(), peers::Median(seconds.wall_s),
                peers::Median(seconds.cpu_s), Indices(result).c_str());
    std::fflush(stdout);
    nlohmann::json seg;
    seg["index"] = s;
    seg["flat"] = result.flat;
    seg["origin_xz"] = {result.origin_xz.x(), result.origin_xz.y()};
    seg["top_mocapforge"] = nlohmann::json::array();
    for (const auto& v : result.variants) seg["top_mocapforge"].push_back(v.placement_index);
    if (exhaustive_reps > 0 && !result.flat) {
      terrain::FitOptions full = options;
      full.exhaustive = true;
      terrain::FitResult exhaustive;
      const auto full_seconds = peers::TimeRepeated(
          [&] {
            const peers::Clock t0 = peers::Now();
            const auto st =
                terrain::FitSegment(caster, placements, feet, full, &exhaustive, run);
            const peers::Clock t1 = peers::Now();
            if (!st.ok()) Die(st.message());
            return t1 - t0;
          },
          exhaustive_reps, 0.0, 0);
      std::printf("fit\tmocapforge_exhaustive\t%d\t%zu\t0\t%zu\t%.9f\t%.9f\t%s\n", s,
                  feet.size(), full_seconds.size(), peers::Median(full_seconds.wall_s),
                  peers::Median(full_seconds.cpu_s), Indices(exhaustive).c_str());
      std::fflush(stdout);
      seg["top_mocapforge_exhaustive"] = nlohmann::json::array();
      for (const auto& v : exhaustive.variants) {
        seg["top_mocapforge_exhaustive"].push_back(v.placement_index);
      }
    }
    if (bilinear_reps > 0 && !result.flat) {
      std::vector<int> top;
      const auto bilinear_seconds = peers::TimeRepeated(
          [&] {
            const peers::Clock t0 = peers::Now();
            top = BilinearExhaustive(maps, placements, feet, result.origin_xz, options);
            return peers::Now() - t0;
          },
          bilinear_reps, 0.0, 0);
      std::string list;
      for (int t : top) {
        if (!list.empty()) list += ",";
        list += std::to_string(t);
      }
      std::printf("fit\tcpp_bilinear_exhaustive\t%d\t%zu\t0\t%zu\t%.9f\t%.9f\t%s\n", s,
                  feet.size(), bilinear_seconds.size(), peers::Median(bilinear_seconds.wall_s),
                  peers::Median(bilinear_seconds.cpu_s), list.c_str());
      std::fflush(stdout);
    }
    if (!dump.empty()) {
      char name[64];
      std::snprintf(name, sizeof(name), "/seg%02d_", s);
      const std::string base = dump + name;
      if (!WritePoints(base + "contact.npy", feet.contact_xz, feet.contact_y) ||
          !WritePoints(base + "free.npy", feet.free_xz, feet.free_y) ||
          !WritePoints(base + "airborne.npy", feet.airborne_xz, feet.airborne_limit_y)) {
        Die("cannot write " + base + "*.npy");
      }
      meta["segments"].push_back(seg);
    }
  }
  if (!dump.empty()) {
    std::ofstream(dump + "/meta.json") << meta.dump(1) << "\n";
  }
  return 0;
}
