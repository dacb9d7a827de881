#include "tests/support/synthetic_walk.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "terrain/terrain_generate.h"
#include "terrain/terrain_fitter.h"

namespace mocapforge::testing {

SyntheticWalk MakeSyntheticWalk(std::uint64_t seed, const Eigen::Vector2d& start,
                                double duration_s, int stride) {
  terrain::TerrainRng rng(seed);
  const double fps = 60.0;
  const double speed = rng.Uniform(1.0, 1.6);
  const double period = rng.Uniform(0.5, 0.6);  // one step
  const int pad = static_cast<int>(3 * fps);
  const int frames = static_cast<int>(duration_s * fps);
  // The path, sampled from -pad to frames + pad.
  std::vector<Eigen::Vector2d> path;
  std::vector<double> heading;
  Eigen::Vector2d p = start;
  double theta = rng.Uniform(0.0, 2.0 * std::numbers::pi), omega = 0.0;
  for (int f = -pad; f < frames + pad; ++f) {
    if (f % 60 == 0) omega = rng.Uniform(-0.5, 0.5);
    path.push_back(p);
    heading.push_back(theta);
    theta += omega / fps;
    p += speed / fps * Eigen::Vector2d(std::sin(theta), std::cos(theta));
  }
  auto at = [&](double t) {
    const int i = std::clamp(static_cast<int>(std::lround(t * fps)) + pad, 0,
                             static_cast<int>(path.size()) - 1);
    return static_cast<std::size_t>(i);
  };
  // Footstep k of foot `side` starts at (2k + side) * period and lasts 1.25 periods.
  auto plant = [&](int side, int k, Eigen::Vector2d* heel, Eigen::Vector2d* toe) {
    const std::size_t i = at((2 * k + side) * period + 0.6 * period);
    const Eigen::Vector2d forward(std::sin(heading[i]), std::cos(heading[i]));
    const Eigen::Vector2d left(forward.y(), -forward.x());
    *heel = path[i] + (side == 0 ? 0.1 : -0.1) * left;
    *toe = *heel + 0.15 * forward;
  };
  SyntheticWalk w;
  const double stance = 1.25 * period;
  for (int f = 0; f < frames; f += stride) {
    const double t = f / fps;
    for (int side = 0; side < 2; ++side) {
      const double local = t - side * period;
      const int k = static_cast<int>(std::floor(local / (2 * period)));
      const double tau = local - 2 * k * period;
      Eigen::Vector2d heel, toe;
      plant(side, k, &heel, &toe);
      const int step = 2 * k + side;
      if (tau < stance) {
        const bool heel_down = tau < 0.7 * stance;
        const bool toe_down = tau > 0.15 * stance;
        w.xz.push_back(heel);
        w.down.push_back(heel_down);
        w.lift_m.push_back(heel_down ? 0.0 : 0.01 + 0.05 * (tau - 0.7 * stance) / (0.3 * stance));
        w.plant.push_back(step);
        w.xz.push_back(toe);
        w.down.push_back(toe_down);
        w.lift_m.push_back(toe_down ? 0.0 : 0.01 + 0.02 * (1.0 - tau / (0.15 * stance)));
        w.plant.push_back(step + 100000);
      } else {
        Eigen::Vector2d heel1, toe1;
        plant(side, k + 1, &heel1, &toe1);
        const double s = (tau - stance) / (2 * period - stance);
        const double arc = 0.02 + 0.08 * std::sin(std::numbers::pi * s);
        for (int j = 0; j < 2; ++j) {
          const Eigen::Vector2d a = j == 0 ? heel : toe, b = j == 0 ? heel1 : toe1;
          w.xz.push_back(a + s * (b - a));
          w.down.push_back(false);
          w.lift_m.push_back(arc);
          w.plant.push_back(-1);
        }
      }
    }
  }
  return w;
}

terrain::FootSamples WalkOn(const SyntheticWalk& w, std::span<const double> ground,
                             double noise_m, std::uint64_t seed) {
  terrain::TerrainRng rng(seed);
  // Footstep numbers are 2k + side (toes + 100000), so below 200002 for walks under ~8 min.
  std::vector<double> step_noise(200002);
  for (double& n : step_noise) n = rng.Uniform(-noise_m, noise_m);
  terrain::FootSamples feet;
  for (std::size_t i = 0; i < w.xz.size(); ++i) {
    if (w.down[i]) {
      feet.contact_xz.push_back(w.xz[i]);
      feet.contact_y.push_back(ground[i] + step_noise[static_cast<std::size_t>(w.plant[i])]);
    } else {
      feet.free_xz.push_back(w.xz[i]);
      feet.free_y.push_back(ground[i] + w.lift_m[i] + rng.Uniform(-noise_m, noise_m));
    }
  }
  return feet;
}

Eigen::Vector2d WalkOrigin(const SyntheticWalk& w) {
  terrain::FootSamples feet;
  feet.contact_xz = w.xz;
  feet.contact_y.assign(w.xz.size(), 0.0);
  return terrain::SegmentOrigin(feet);
}

std::vector<double> GroundUnder(const terrain::TerrainRaycaster& caster,
                                const terrain::Placement& placement, const SyntheticWalk& w) {
  const Eigen::Vector2d origin = WalkOrigin(w);
  std::vector<Eigen::Vector2d> patch = w.xz;
  for (Eigen::Vector2d& q : patch) q -= origin;
  std::vector<double> ground(patch.size());
  caster.HeightsUnderPlacement(placement, patch, ground, nullptr);
  return ground;
}

terrain::FootSamples BenchSegment(int s, const terrain::TerrainRaycaster& caster,
                                   std::span<const terrain::Placement> placements) {
  const SyntheticWalk walk =
      MakeSyntheticWalk(500 + static_cast<std::uint64_t>(s), Eigen::Vector2d::Zero(), 4.0, 2);
  terrain::TerrainRng rng(900 + static_cast<std::uint64_t>(s));
  std::vector<double> ground(walk.xz.size());
  if (s % 2 == 0) {
    for (;;) {
      const terrain::Placement& truth =
          placements[rng.Below(static_cast<std::uint32_t>(placements.size()))];
      ground = GroundUnder(caster, truth, walk);
      const auto [lo, hi] = std::minmax_element(ground.begin(), ground.end());
      if (*hi - *lo >= 0.1) break;
    }
  } else {
    const double gx = rng.Uniform(-0.05, 0.05), gz = rng.Uniform(0.03, 0.08);
    const double bump = rng.Uniform(0.0, 0.02), phase = rng.Uniform(0.0, 6.0);
    for (std::size_t i = 0; i < walk.xz.size(); ++i) {
      const Eigen::Vector2d& q = walk.xz[i];
      ground[i] =
          gx * q.x() + gz * q.y() + bump * std::sin(1.3 * q.x() + phase) * std::cos(0.9 * q.y());
    }
  }
  return WalkOn(walk, ground, 0.003, 77 + static_cast<std::uint64_t>(s));
}

}  // namespace mocapforge::testing
