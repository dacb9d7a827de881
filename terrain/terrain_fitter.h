// Terrain fitting of one locomotion segment (DESIGN.md section 4), after Holden, Komura, Saito
// 2017, PFNN, section 5: candidate placements are scored with batched Embree queries
// (terrain/raycaster.h) and the kernels of terrain/terrain_fit.h, coarse to fine
// (FitOptions): every placement on 16 foot points against the sources' coarse level of
// detail, the best 15% on 48 points (coarse detail too), the best 192 on all of them at full
// detail; the best k become terrain variants, corrected so the feet touch the ground.
//
// Frames: foot samples in world xz; the patch frame is world xz minus FitResult::origin_xz
// (the centre of the segment's bounding box). Deterministic: the result depends only on the
// inputs, never on the thread count (placements are cut into fixed chunks, scores gathered by
// placement index, ties broken by placement index). FitSegment may be called from several
// threads at once; it runs its own OpenMP loop over chunks of placements.
#pragma once

#include <Eigen/Core>
#include <span>
#include <vector>

#include "terrain/terrain_fit.h"
#include "formats/status.h"
#include "terrain/raycaster.h"

namespace mocapforge::terrain {

struct FitRunOptions {
  int threads = 0;  // OpenMP threads over chunks of placements; 0 = OpenMP's default
  // Rays per batch handed to the ray caster (bounds the scratch memory, about 40 bytes a
  // ray); placements per chunk = max(1, rays_per_chunk / points). Fixed, so results do not
  // depend on the thread count.
  int rays_per_chunk = 1 << 17;
};

struct FitResult {
  bool flat = false;
  Eigen::Vector2d origin_xz = Eigen::Vector2d::Zero();  // world xz of the patch frame origin
  // Best first; for a flat segment one variant on kFlatSource (a plane at offset_y).
  std::vector<terrain::TerrainVariant> variants;
  int candidates = 0;       // placements given
  int prefiltered = 0;      // placements left after the prefilter (all of them if it was skipped)
  int rescored = 0;         // placements scored on every point (all of them when exhaustive)
  bool exhaustive = false;  // no pruning pass ran
  QueryStats rays;
};

// Fits `feet` against `placements` of the raycaster's sources (committed). A segment whose
// foot-down heights span less than options.flat_threshold_m, or that has none, gets the flat
// plane (at the mean foot-down height, or the lowest free foot without contacts); otherwise an
// empty candidate list, or one naming an unknown source, is an error.
Status FitSegment(const TerrainRaycaster& raycaster,
                  std::span<const terrain::Placement> placements,
                  const terrain::FootSamples& feet, const terrain::FitOptions& options,
                  FitResult* result, const FitRunOptions& run = {});

// The flat result of FitSegment for any segment: one variant on kFlatSource, a plane at the
// mean foot-down height (the lowest free foot without contacts), its diagnostics measured.
Status FitFlat(const terrain::FootSamples& feet, FitResult* result);

// Scores of every placement on every point of `feet` (the exhaustive pass, also used by tests
// and benchmarks to check the pruning): scores[p] for placements[p], patch frame origin_xz.
void ScoreAllPlacements(const TerrainRaycaster& raycaster,
                        std::span<const terrain::Placement> placements,
                        const terrain::FootSamples& feet, const Eigen::Vector2d& origin_xz,
                        const terrain::FitOptions& options, std::span<double> scores,
                        QueryStats* stats, const FitRunOptions& run = {});

// Terrain height of a fitted variant at world xz (offset and correction applied).
void VariantHeights(const TerrainRaycaster& raycaster, const terrain::TerrainVariant& variant,
                    std::span<const Eigen::Vector2d> xz_world, std::span<double> out_heights,
                    QueryStats* stats);

// The centre of the bounding box of every foot point: FitSegment's origin_xz.
Eigen::Vector2d SegmentOrigin(const terrain::FootSamples& feet);

}  // namespace mocapforge::terrain
