// Tests of the procedural terrain generator (terrain/terrain_generate.h): determinism for a
// seed (golden checksums, so a change of the bytes is noticed), the shape of each kind
// (relief, slopes, vertical steps), the set's kind cycle, and the PRNG against its reference.
#include "terrain/terrain_generate.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <iostream>
#include <vector>

#include "formats/heightmap.h"

namespace mocapforge::terrain {
namespace {

// FNV-1a of the float bits.
std::uint64_t Checksum(const formats::Heightmap& h) {
  std::uint64_t x = 0xCBF29CE484222325ull;
  for (float f : h.heights) {
    std::uint32_t bits = 0;
    std::memcpy(&bits, &f, 4);
    for (int b = 0; b < 4; ++b) {
      x ^= (bits >> (8 * b)) & 0xFF;
      x *= 0x100000001B3ull;
    }
  }
  return x;
}

struct Shape {
  double relief_m = 0;   // max - min
  double slope_p95 = 0;  // 95th percentile of |gradient| over cells
  double big_jumps = 0;  // share of cell edges rising more than 0.1 m
};

Shape Measure(const formats::Heightmap& h) {
  Shape s;
  const auto [lo, hi] = std::minmax_element(h.heights.begin(), h.heights.end());
  s.relief_m = static_cast<double>(*hi) - static_cast<double>(*lo);
  std::vector<double> slopes;
  int jumps = 0, edges = 0;
  for (int iz = 0; iz + 1 < h.depth; ++iz) {
    for (int ix = 0; ix + 1 < h.width; ++ix) {
      const double h00 = h.Sample(ix, iz), h10 = h.Sample(ix + 1, iz), h01 = h.Sample(ix, iz + 1);
      slopes.push_back(std::hypot(h10 - h00, h01 - h00) / h.cell_m);
      jumps += (std::fabs(h10 - h00) > 0.1 ? 1 : 0) + (std::fabs(h01 - h00) > 0.1 ? 1 : 0);
      edges += 2;
    }
  }
  std::sort(slopes.begin(), slopes.end());
  s.slope_p95 = slopes[slopes.size() * 95 / 100];
  s.big_jumps = static_cast<double>(jumps) / edges;
  return s;
}

TEST(TerrainRng, MatchesTheReferenceSequences) {
  // SplitMix64 from 0: the first outputs of the reference implementation.
  std::uint64_t s = 0;
  EXPECT_EQ(SplitMix64(&s), 0xE220A8397B1DCDAFull);
  EXPECT_EQ(SplitMix64(&s), 0x6E789E6AA1B965F4ull);
  TerrainRng a(42), b(42), c(43);
  for (int i = 0; i < 100; ++i) {
    const std::uint64_t x = a.Next();
    EXPECT_EQ(x, b.Next());
    EXPECT_NE(x, c.Next());
  }
  for (int i = 0; i < 1000; ++i) {
    const double u = a.Uniform();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    ASSERT_LT(a.Below(7), 7u);
  }
}

TEST(TerrainGenerate, IsDeterministicForASeed) {
  for (int k = 0; k < kTerrainKindCount; ++k) {
    const auto kind = static_cast<TerrainKind>(k);
    const formats::Heightmap a = GenerateTerrain(kind, 5, 64, 0.1);
    const formats::Heightmap b = GenerateTerrain(kind, 5, 64, 0.1);
    const formats::Heightmap c = GenerateTerrain(kind, 6, 64, 0.1);
    EXPECT_EQ(a.heights, b.heights) << TerrainKindName(kind);
    EXPECT_NE(a.heights, c.heights) << TerrainKindName(kind);
    EXPECT_EQ(a.width, 65);
    EXPECT_EQ(a.depth, 65);
    EXPECT_DOUBLE_EQ(a.cell_m, 0.1);
    for (float h : a.heights) ASSERT_TRUE(std::isfinite(h));
  }
}

// Golden checksums of the bytes: the generator uses only IEEE-exact operations, so these hold
// on every platform. A deliberate change of a generator updates them (and changes datasets).
TEST(TerrainGenerate, GoldenChecksums) {
  const std::uint64_t expected[kTerrainKindCount] = {
      0xf140978817087eb7ull,  // hills
      0x4344d3a9edb250aaull,  // slopes
      0xa1595dbd0a71eec5ull,  // steps
      0xcae6006feb1c7574ull,  // stairs
      0x83b9e081ad9ab405ull,  // rocks
      0x551562218baafd49ull,  // rough
  };
  for (int k = 0; k < kTerrainKindCount; ++k) {
    const auto kind = static_cast<TerrainKind>(k);
    const std::uint64_t sum = Checksum(GenerateTerrain(kind, 1, 128, 0.1));
    EXPECT_EQ(sum, expected[k]) << TerrainKindName(kind);
  }
}

TEST(TerrainGenerate, KindsHaveTheirShapes) {
  for (int k = 0; k < kTerrainKindCount; ++k) {
    const auto kind = static_cast<TerrainKind>(k);
    for (std::uint64_t seed : {1u, 2u, 3u}) {
      const Shape s = Measure(GenerateTerrain(kind, seed, 256, 0.1));
      std::cout << TerrainKindName(kind) << " seed " << seed << ": relief " << s.relief_m
                << " m, p95 slope " << s.slope_p95 << ", edges > 0.1 m " << 100 * s.big_jumps
                << "%\n";
      switch (kind) {
        case TerrainKind::kHills:
          EXPECT_GT(s.relief_m, 1.0);
          EXPECT_LT(s.slope_p95, 0.45);
          EXPECT_EQ(s.big_jumps, 0.0);
          break;
        case TerrainKind::kSlopes:
          EXPECT_GT(s.relief_m, 1.0);
          EXPECT_LT(s.slope_p95, 0.45);
          break;
        case TerrainKind::kSteps:
        case TerrainKind::kStairs:
          EXPECT_GT(s.big_jumps, 0.002);  // vertical risers
          EXPECT_GT(s.relief_m, 0.4);
          break;
        case TerrainKind::kRocks: EXPECT_GT(s.relief_m, 0.2); break;
        case TerrainKind::kRough:
          EXPECT_GT(s.relief_m, 0.1);
          EXPECT_LT(s.relief_m, 1.2);
          break;
      }
    }
  }
}

TEST(TerrainGenerate, SetCyclesKindsAndKeepsEarlierMaps) {
  const std::vector<formats::Heightmap> set = GenerateTerrainSet(9, 8, 32, 0.2);
  const std::vector<formats::Heightmap> longer = GenerateTerrainSet(9, 9, 32, 0.2);
  ASSERT_EQ(set.size(), 8u);
  for (std::size_t i = 0; i < set.size(); ++i) {
    EXPECT_EQ(set[i].heights, longer[i].heights);
    const auto kind = static_cast<TerrainKind>(i % kTerrainKindCount);
    EXPECT_EQ(set[i].heights,
              GenerateTerrain(kind, TerrainSetSeed(9, static_cast<int>(i)), 32, 0.2).heights);
  }
}

TEST(TerrainGenerate, KindNamesRoundTrip) {
  for (int k = 0; k < kTerrainKindCount; ++k) {
    TerrainKind kind{};
    ASSERT_TRUE(ParseTerrainKind(TerrainKindName(static_cast<TerrainKind>(k)), &kind));
    EXPECT_EQ(static_cast<int>(kind), k);
  }
  TerrainKind kind{};
  EXPECT_FALSE(ParseTerrainKind("lava", &kind));
}

TEST(TerrainGenerate, WritesAndReadsBackAsATextGrid) {
  const formats::Heightmap map = GenerateTerrain(TerrainKind::kStairs, 4, 40, 0.1);
  formats::GridOptions options;
  options.cell_m = 0.1;
  formats::Heightmap back;
  ASSERT_TRUE(
      formats::ParseTextGrid(formats::WriteTextGrid(map), "stairs.txt", options, &back).ok());
  EXPECT_EQ(back.heights, map.heights);
  EXPECT_EQ(back.width, map.width);
}

}  // namespace
}  // namespace mocapforge::terrain
