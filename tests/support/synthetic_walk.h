// Synthetic walks for the terrain fitting tests and benchmarks (tests/pipeline/raycaster_test.cc,
// bench/terrain_bench.cc, bench/peers/terrain_peer.cc), so every program fits the same kind of
// segment: a path of random speed and turning, alternating steps with double support, the four
// contact points (left heel, left toe, right heel, right toe) every `stride` frames at 60 fps.
// Heels are down for the first 70% of stance and toes for the last 85%; swing arcs reach 10 cm.
// Heights are filled in from a ground given at every point (WalkOn). Deterministic in the seeds.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <span>
#include <vector>

#include "terrain/terrain_fit.h"
#include "terrain/raycaster.h"

namespace mocapforge::testing {

struct SyntheticWalk {
  std::vector<Eigen::Vector2d> xz;  // world xz of every point, frame-major
  std::vector<bool> down;
  std::vector<double> lift_m;  // above the ground, free points
  std::vector<int> plant;      // contact points: which footstep (for a per-step noise); -1 free
};

SyntheticWalk MakeSyntheticWalk(std::uint64_t seed, const Eigen::Vector2d& start,
                                double duration_s, int stride);

// Foot samples of a walk over `ground` (one height per point): noise per footstep on the
// contacts (a planted foot's error is a bias, not jitter) and per point on free feet.
terrain::FootSamples WalkOn(const SyntheticWalk& walk, std::span<const double> ground,
                             double noise_m, std::uint64_t seed);

// The walk's patch-frame origin as FitSegment computes it (bounding-box centre of every point).
Eigen::Vector2d WalkOrigin(const SyntheticWalk& walk);

// The ground under every point of the walk when the patch frame is placed by `placement`.
std::vector<double> GroundUnder(const terrain::TerrainRaycaster& caster,
                                const terrain::Placement& placement, const SyntheticWalk& walk);

// Segment s of the benchmarks: a 4 s walk from the origin (seed 500 + s), foot points at 30 fps,
// 3 mm noise. Even s walk on one of `placements` under which the ground spans at least 10 cm
// (the fitter must find it); odd s on a tilted, slightly bumpy floor that is on no source.
terrain::FootSamples BenchSegment(int s, const terrain::TerrainRaycaster& caster,
                                   std::span<const terrain::Placement> placements);

}  // namespace mocapforge::testing
