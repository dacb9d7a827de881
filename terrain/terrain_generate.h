// Procedural terrain heightmaps (`mocapforge terrain generate`, DESIGN.md section 4): rolling
// hills, slopes, terraced steps, stairs, scattered rocks and rough ground, so a dataset can be
// fitted with no external maps. Heights in metres, canonical space (Y up); a map of `cells`
// cells per side has cells + 1 samples per side, origin (0, 0).
//
// Deterministic: the output is a function of (kind, seed, cells, cell_m) only. Randomness
// comes from the small generators below (SplitMix64 seeding xoshiro256**), never from the
// standard library's engines or distributions, and the shapes use only +, -, *, / and sqrt
// (correctly rounded in IEEE 754), so the bytes are the same with any compiler and library.
// Pure functions; thread-safe.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "formats/heightmap.h"
#include "formats/status.h"

namespace mocapforge::terrain {

// SplitMix64 (Steele, Lea, Flood 2014): one step of the sequence, also a good 64-bit mixer.
inline std::uint64_t SplitMix64(std::uint64_t* state) {
  std::uint64_t z = (*state += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

// xoshiro256** 1.0 (Blackman, Vigna 2018), seeded by SplitMix64 as its authors recommend.
class TerrainRng {
 public:
  explicit TerrainRng(std::uint64_t seed) {
    std::uint64_t s = seed;
    for (std::uint64_t& word : state_) word = SplitMix64(&s);
  }
  std::uint64_t Next() {
    const std::uint64_t result = Rotl(state_[1] * 5, 7) * 9;
    const std::uint64_t t = state_[1] << 17;
    state_[2] ^= state_[0];
    state_[3] ^= state_[1];
    state_[1] ^= state_[2];
    state_[0] ^= state_[3];
    state_[2] ^= t;
    state_[3] = Rotl(state_[3], 45);
    return result;
  }
  // Uniform in [0, 1) with 53 random bits.
  double Uniform() { return static_cast<double>(Next() >> 11) * 0x1.0p-53; }
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform(); }
  // Uniform integer in [0, n), 0 < n < 2^32 (Lemire's multiply-shift on the top 32 bits;
  // the bias is below n / 2^32).
  std::uint32_t Below(std::uint32_t n) {
    return static_cast<std::uint32_t>(((Next() >> 32) * n) >> 32);
  }

 private:
  static std::uint64_t Rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  std::uint64_t state_[4];
};

enum class TerrainKind : std::uint8_t {
  kHills = 0,  // smooth rolling hills, 1.5 to 2.5 m of relief, slopes mostly < 20 deg
  kSlopes,     // inclines of up to about 20 deg joined by kinks, along a random direction
  kSteps,      // terraces with vertical edges of 0.15 to 0.4 m
  kStairs,     // flights of stairs (risers 0.12-0.2 m, treads 0.26-0.36 m) with landings
  kRocks,      // gentle ground with scattered rocks 0.1 to 0.5 m high
  kRough,      // uneven ground: a few centimetres of bumps over gentle undulation
};
inline constexpr int kTerrainKindCount = 6;

// "hills", "slopes", "steps", "stairs", "rocks", "rough".
std::string_view TerrainKindName(TerrainKind kind);
// false when `name` is none of the above.
bool ParseTerrainKind(std::string_view name, TerrainKind* kind);

// A (cells + 1) x (cells + 1) heightmap, origin (0, 0). cells in [1, 8192], cell_m > 0.
formats::Heightmap GenerateTerrain(TerrainKind kind, std::uint64_t seed, int cells, double cell_m);

// `count` maps cycling through the kinds in the order above; map i has seed
// SplitMix64-mixed from (seed, i), so adding maps never changes the earlier ones.
std::vector<formats::Heightmap> GenerateTerrainSet(std::uint64_t seed, int count, int cells = 256,
                                                   double cell_m = 0.1);

// Seed of map i of a set (exposed for tools that generate one map of a set at a time).
std::uint64_t TerrainSetSeed(std::uint64_t seed, int index);

// The file of map `index` of a set written to `dir`: "<dir>/map_<index, 3 digits>_<kind>.txt".
std::string TerrainSetPath(const std::string& dir, int index);

// Writes the maps of GenerateTerrainSet(seed, count, cells, cell_m), generated one at a time,
// as text grids (metres, formats/heightmap.h) at TerrainSetPath(dir, i), each atomically;
// creates `dir`. `paths`, when given, gets the files in order. Used by `terrain generate` and
// the terrain stage (WORK/terrain/generated/).
Status WriteTerrainSet(const std::string& dir, std::uint64_t seed, int count, int cells, double cell_m,
                       std::vector<std::string>* paths = nullptr);

}  // namespace mocapforge::terrain
