// Procedural terrain (terrain/terrain_generate.h). Every shape is built from value noise
// (random values on an integer lattice, hashed with SplitMix64, blended with the quintic fade
// of Perlin 2002), piecewise-linear profiles, and domes, using only +, -, *, /, floor and
// sqrt, so the output is bit-identical on every IEEE 754 platform.
#include "terrain/terrain_generate.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>

#include "formats/file_io.h"

namespace mocapforge::terrain {
namespace {

// A value in [-1, 1) for lattice point (ix, iz) of noise layer `seed`.
double LatticeValue(std::uint64_t seed, std::int64_t ix, std::int64_t iz) {
  std::uint64_t s = seed ^ (static_cast<std::uint64_t>(ix) * 0x9E3779B97F4A7C15ull) ^
                    (static_cast<std::uint64_t>(iz) * 0xC2B2AE3D27D4EB4Full);
  SplitMix64(&s);
  return static_cast<double>(SplitMix64(&s) >> 11) * 0x1.0p-52 - 1.0;
}

double Fade(double t) { return t * t * t * (t * (t * 6.0 - 15.0) + 10.0); }

// Value noise in [-1, 1] at (x, z) in lattice units.
double ValueNoise(std::uint64_t seed, double x, double z) {
  const double fx = std::floor(x);
  const double fz = std::floor(z);
  const auto ix = static_cast<std::int64_t>(fx);
  const auto iz = static_cast<std::int64_t>(fz);
  const double tx = Fade(x - fx);
  const double tz = Fade(z - fz);
  const double v00 = LatticeValue(seed, ix, iz);
  const double v10 = LatticeValue(seed, ix + 1, iz);
  const double v01 = LatticeValue(seed, ix, iz + 1);
  const double v11 = LatticeValue(seed, ix + 1, iz + 1);
  const double a = v00 + tx * (v10 - v00);
  const double b = v01 + tx * (v11 - v01);
  return a + tz * (b - a);
}

// Fractal sum of value noise, in [-1, 1]: `octaves` layers, each with half the wavelength and
// `persistence` times the amplitude of the previous one.
struct Fbm {
  std::uint64_t seed = 0;
  double wavelength_m = 10.0;
  int octaves = 1;
  double persistence = 0.5;

  double operator()(double x, double z) const {
    double sum = 0.0, norm = 0.0, amplitude = 1.0, frequency = 1.0 / wavelength_m;
    std::uint64_t layer = seed;
    for (int o = 0; o < octaves; ++o) {
      sum += amplitude * ValueNoise(SplitMix64(&layer), x * frequency, z * frequency);
      norm += amplitude;
      amplitude *= persistence;
      frequency *= 2.0;
    }
    return sum / norm;
  }
};

// A random unit vector in the xz plane (rejection sampling in the unit disc: no trigonometry).
void RandomDirection(TerrainRng* rng, double* dx, double* dz) {
  for (;;) {
    const double x = rng->Uniform(-1.0, 1.0);
    const double z = rng->Uniform(-1.0, 1.0);
    const double r2 = x * x + z * z;
    if (r2 > 0.01 && r2 <= 1.0) {
      const double r = std::sqrt(r2);
      *dx = x / r;
      *dz = z / r;
      return;
    }
  }
}

formats::Heightmap Blank(int cells, double cell_m) {
  formats::Heightmap map;
  map.width = cells + 1;
  map.depth = cells + 1;
  map.cell_m = cell_m;
  map.heights.assign(static_cast<std::size_t>(map.width) * map.depth, 0.0f);
  return map;
}

template <typename F>
void Fill(formats::Heightmap* map, F&& height_at) {
  for (int iz = 0; iz < map->depth; ++iz) {
    for (int ix = 0; ix < map->width; ++ix) {
      map->heights[static_cast<std::size_t>(iz) * map->width + ix] =
          static_cast<float>(height_at(ix * map->cell_m, iz * map->cell_m));
    }
  }
}

void Hills(TerrainRng* rng, formats::Heightmap* map) {
  const Fbm noise{rng->Next(), rng->Uniform(8.0, 12.0), 3, 0.4};
  const double amplitude_m = rng->Uniform(1.0, 1.6);
  Fill(map, [&](double x, double z) { return amplitude_m * noise(x, z); });
}

void Slopes(TerrainRng* rng, formats::Heightmap* map) {
  double dx = 1.0, dz = 0.0;
  RandomDirection(rng, &dx, &dz);
  const double side = map->max_x();
  // Profile along s = d . p over the whole map: knots every 2 to 6 m, gradients up to 0.36
  // (20 deg), continuous.
  const double s_min = std::min(0.0, dx * side) + std::min(0.0, dz * side) - 1.0;
  const double s_max = std::max(0.0, dx * side) + std::max(0.0, dz * side) + 1.0;
  std::vector<double> knot_s = {s_min};
  std::vector<double> knot_h = {0.0};
  while (knot_s.back() < s_max) {
    const double length = rng->Uniform(2.0, 6.0);
    const double gradient = rng->Uniform(-0.36, 0.36);
    knot_h.push_back(knot_h.back() + gradient * length);
    knot_s.push_back(knot_s.back() + length);
  }
  const Fbm cross{rng->Next(), 8.0, 2, 0.5};
  const double cross_m = rng->Uniform(0.03, 0.12);
  Fill(map, [&](double x, double z) {
    const double s = dx * x + dz * z;
    const std::size_t k = static_cast<std::size_t>(
        std::upper_bound(knot_s.begin(), knot_s.end(), s) - knot_s.begin());
    const std::size_t i = std::clamp<std::size_t>(k, 1, knot_s.size() - 1) - 1;
    const double t = (s - knot_s[i]) / (knot_s[i + 1] - knot_s[i]);
    return knot_h[i] + t * (knot_h[i + 1] - knot_h[i]) + cross_m * cross(x, z);
  });
}

void Steps(TerrainRng* rng, formats::Heightmap* map) {
  const Fbm noise{rng->Next(), rng->Uniform(5.0, 9.0), 2, 0.4};
  const double amplitude_m = rng->Uniform(0.8, 1.4);
  const double step_m = rng->Uniform(0.15, 0.4);
  Fill(map, [&](double x, double z) {
    return step_m * std::floor(amplitude_m * noise(x, z) / step_m + 0.5);
  });
}

void Stairs(TerrainRng* rng, formats::Heightmap* map) {
  // Axis-aligned flights (the patch sampler rotates them): direction +x, -x, +z or -z.
  const std::uint32_t axis = rng->Below(4);
  const int n = axis < 2 ? map->width : map->depth;
  std::vector<double> profile(static_cast<std::size_t>(n), 0.0);
  const double riser_m = rng->Uniform(0.12, 0.2);
  const double tread_m = rng->Uniform(0.26, 0.36);
  const double length = (n - 1) * map->cell_m;
  // Breakpoints: (s where a new level starts, level).
  std::vector<double> start_s = {0.0};
  std::vector<double> level = {0.0};
  double s = 0.0, h = 0.0;
  while (s < length) {
    s += rng->Uniform(1.0, 3.0);  // landing
    const int steps = 3 + static_cast<int>(rng->Below(9));
    double direction = rng->Uniform() < 0.5 ? -1.0 : 1.0;
    if (h > 2.0) direction = -1.0;
    if (h < -2.0) direction = 1.0;
    for (int k = 0; k < steps && s < length; ++k) {
      h += direction * riser_m;
      start_s.push_back(s);
      level.push_back(h);
      s += tread_m;
    }
  }
  for (int i = 0; i < n; ++i) {
    const double si = (axis % 2 == 0 ? i : n - 1 - i) * map->cell_m;
    const std::size_t k = static_cast<std::size_t>(
        std::upper_bound(start_s.begin(), start_s.end(), si) - start_s.begin());
    profile[static_cast<std::size_t>(i)] = level[k - 1];
  }
  Fill(map, [&](double x, double z) {
    const int i = static_cast<int>(std::floor((axis < 2 ? x : z) / map->cell_m + 0.5));
    return profile[static_cast<std::size_t>(std::clamp(i, 0, n - 1))];
  });
}

void Rocks(TerrainRng* rng, formats::Heightmap* map) {
  const Fbm ground{rng->Next(), 10.0, 2, 0.5};
  const double ground_m = rng->Uniform(0.05, 0.2);
  Fill(map, [&](double x, double z) { return ground_m * ground(x, z); });
  const double side = map->max_x();
  const double density_per_m2 = rng->Uniform(0.08, 0.2);
  const int count = static_cast<int>(density_per_m2 * side * map->max_z());
  std::vector<float> rocks(map->heights.size(), 0.0f);
  for (int r = 0; r < count; ++r) {
    const double cx = rng->Uniform(0.0, side);
    const double cz = rng->Uniform(0.0, map->max_z());
    const double r1 = rng->Uniform(0.15, 0.7);
    const double r2 = r1 * rng->Uniform(0.6, 1.0);
    const double height_m = std::min(rng->Uniform(0.1, 0.5), 0.9 * r1);
    double ux = 1.0, uz = 0.0;
    RandomDirection(rng, &ux, &uz);
    const int x0 = std::max(0, static_cast<int>(std::floor((cx - r1) / map->cell_m)));
    const int x1 = std::min(map->width - 1, static_cast<int>(std::ceil((cx + r1) / map->cell_m)));
    const int z0 = std::max(0, static_cast<int>(std::floor((cz - r1) / map->cell_m)));
    const int z1 = std::min(map->depth - 1, static_cast<int>(std::ceil((cz + r1) / map->cell_m)));
    for (int iz = z0; iz <= z1; ++iz) {
      for (int ix = x0; ix <= x1; ++ix) {
        const double px = ix * map->cell_m - cx;
        const double pz = iz * map->cell_m - cz;
        const double u = (ux * px + uz * pz) / r1;
        const double v = (-uz * px + ux * pz) / r2;
        const double q = u * u + v * v;
        if (q >= 1.0) continue;
        const double dome = height_m * std::sqrt(1.0 - q);
        float& cell = rocks[static_cast<std::size_t>(iz) * map->width + ix];
        cell = std::max(cell, static_cast<float>(dome));
      }
    }
  }
  for (std::size_t i = 0; i < rocks.size(); ++i) map->heights[i] += rocks[i];
}

void Rough(TerrainRng* rng, formats::Heightmap* map) {
  const Fbm bumps{rng->Next(), rng->Uniform(0.8, 1.6), 4, 0.5};
  const Fbm swell{rng->Next(), 10.0, 2, 0.4};
  const double bumps_m = rng->Uniform(0.025, 0.06);
  const double swell_m = rng->Uniform(0.1, 0.35);
  Fill(map, [&](double x, double z) { return bumps_m * bumps(x, z) + swell_m * swell(x, z); });
}

}  // namespace

std::string_view TerrainKindName(TerrainKind kind) {
  switch (kind) {
    case TerrainKind::kHills: return "hills";
    case TerrainKind::kSlopes: return "slopes";
    case TerrainKind::kSteps: return "steps";
    case TerrainKind::kStairs: return "stairs";
    case TerrainKind::kRocks: return "rocks";
    case TerrainKind::kRough: return "rough";
  }
  return "unknown";
}

bool ParseTerrainKind(std::string_view name, TerrainKind* kind) {
  for (int k = 0; k < kTerrainKindCount; ++k) {
    if (TerrainKindName(static_cast<TerrainKind>(k)) == name) {
      *kind = static_cast<TerrainKind>(k);
      return true;
    }
  }
  return false;
}

formats::Heightmap GenerateTerrain(TerrainKind kind, std::uint64_t seed, int cells, double cell_m) {
  assert(cells >= 1 && cells <= 8192 && cell_m > 0.0);
  formats::Heightmap map = Blank(cells, cell_m);
  // Mix the kind into the seed so kinds with the same seed do not share noise.
  std::uint64_t s = seed ^ (0xA0761D6478BD642Full * (static_cast<std::uint64_t>(kind) + 1));
  TerrainRng rng(SplitMix64(&s));
  switch (kind) {
    case TerrainKind::kHills: Hills(&rng, &map); break;
    case TerrainKind::kSlopes: Slopes(&rng, &map); break;
    case TerrainKind::kSteps: Steps(&rng, &map); break;
    case TerrainKind::kStairs: Stairs(&rng, &map); break;
    case TerrainKind::kRocks: Rocks(&rng, &map); break;
    case TerrainKind::kRough: Rough(&rng, &map); break;
  }
  return map;
}

std::uint64_t TerrainSetSeed(std::uint64_t seed, int index) {
  std::uint64_t s = seed ^ (0xD1B54A32D192ED03ull * (static_cast<std::uint64_t>(index) + 1));
  return SplitMix64(&s);
}

std::vector<formats::Heightmap> GenerateTerrainSet(std::uint64_t seed, int count, int cells,
                                                   double cell_m) {
  std::vector<formats::Heightmap> maps;
  maps.reserve(static_cast<std::size_t>(std::max(count, 0)));
  for (int i = 0; i < count; ++i) {
    maps.push_back(GenerateTerrain(static_cast<TerrainKind>(i % kTerrainKindCount),
                                   TerrainSetSeed(seed, i), cells, cell_m));
  }
  return maps;
}

std::string TerrainSetPath(const std::string& dir, int index) {
  char name[64];
  std::snprintf(name, sizeof name, "map_%03d_%s.txt", index,
                std::string(TerrainKindName(static_cast<TerrainKind>(index % kTerrainKindCount))).c_str());
  return dir + "/" + name;
}

Status WriteTerrainSet(const std::string& dir, std::uint64_t seed, int count, int cells, double cell_m,
                       std::vector<std::string>* paths) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) return Status::Error(ErrorKind::kIo, dir + ": cannot create directory: " + ec.message());
  for (int i = 0; i < count; ++i) {
    const formats::Heightmap map =
        GenerateTerrain(static_cast<TerrainKind>(i % kTerrainKindCount), TerrainSetSeed(seed, i), cells, cell_m);
    const std::string path = TerrainSetPath(dir, i);
    if (Status s = formats::WriteFileAtomic(path, formats::WriteTextGrid(map)); !s.ok()) return s;
    if (paths != nullptr) paths->push_back(path);
  }
  return Status::Ok();
}

}  // namespace mocapforge::terrain
