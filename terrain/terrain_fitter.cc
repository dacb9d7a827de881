// Coarse-to-fine terrain fitting of one segment (terrain/terrain_fitter.h), after Holden,
// Komura, Saito 2017, PFNN, section 5.
//
// Placements are visited in (source, Morton code of the patch centre) order and cut into
// fixed chunks of about rays_per_chunk rays, so each chunk's rays cover one compact part of
// one source (coherent packets, hot BVH nodes); each chunk writes the scores of its own
// placements, so the OpenMP schedule cannot change any result.
#include "terrain/terrain_fitter.h"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "terrain/morton.h"

namespace mocapforge::terrain {
namespace {

using terrain::FitOptions;
using terrain::FootSamples;
using terrain::Placement;

// Positions `candidates` (indices into placements) in visiting order: by source, then by the
// Morton code of the patch centre on a 0.25 m grid; ties by index.
void VisitingOrder(std::span<const Placement> placements, std::vector<int>* candidates) {
  double min_x = std::numeric_limits<double>::infinity(), min_z = min_x;
  for (int i : *candidates) {
    min_x = std::min(min_x, placements[static_cast<std::size_t>(i)].x);
    min_z = std::min(min_z, placements[static_cast<std::size_t>(i)].z);
  }
  std::vector<std::uint64_t> keys(candidates->size());
  for (std::size_t j = 0; j < candidates->size(); ++j) {
    const Placement& p = placements[static_cast<std::size_t>((*candidates)[j])];
    const auto qx = static_cast<std::uint32_t>(std::clamp((p.x - min_x) * 4.0, 0.0, 65535.0));
    const auto qz = static_cast<std::uint32_t>(std::clamp((p.z - min_z) * 4.0, 0.0, 65535.0));
    const std::uint64_t source = static_cast<std::uint32_t>(p.source + 1) & 0x7FFFFFFFu;
    keys[j] = (source << 32) | MortonCode(qx, qz);
  }
  std::vector<std::size_t> order(candidates->size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return keys[a] < keys[b] || (keys[a] == keys[b] && (*candidates)[a] < (*candidates)[b]);
  });
  std::vector<int> sorted(candidates->size());
  for (std::size_t j = 0; j < order.size(); ++j) sorted[j] = (*candidates)[order[j]];
  candidates->swap(sorted);
}

std::vector<Eigen::Vector2d> PatchXz(const FootSamples& feet, const Eigen::Vector2d& origin) {
  std::vector<Eigen::Vector2d> xz;
  feet.AllXz(&xz);
  for (Eigen::Vector2d& p : xz) p -= origin;
  return xz;
}

int Threads(const FitRunOptions& run) {
  return run.threads > 0 ? run.threads : omp_get_max_threads();
}

// Per-thread buffers of ScoreCandidates, reused across calls (OpenMP threads persist), so a
// fit does not page in fresh megabytes each time.
struct ChunkScratch {
  std::vector<Placement> chunk;
  std::vector<double> heights;
  std::vector<double> scores;
};
ChunkScratch& ThreadChunkScratch() {
  thread_local ChunkScratch scratch;
  return scratch;
}

// scores[placement index] for every index in `candidates` (others untouched).
void ScoreCandidates(const TerrainRaycaster& raycaster, std::span<const Placement> placements,
                     std::vector<int> candidates, const FootSamples& feet,
                     const std::vector<Eigen::Vector2d>& xz_patch, const FitOptions& options,
                     std::span<double> scores, QueryStats* stats, const FitRunOptions& run,
                     Detail detail) {
  const std::size_t n = feet.size();
  if (candidates.empty() || n == 0) return;
  VisitingOrder(placements, &candidates);
  const std::size_t per_chunk =
      std::max<std::size_t>(1, static_cast<std::size_t>(std::max(run.rays_per_chunk, 1)) / n);
  const std::size_t chunks = (candidates.size() + per_chunk - 1) / per_chunk;
  std::vector<QueryStats> chunk_stats(chunks);
  const auto chunk_count = static_cast<std::ptrdiff_t>(chunks);
#pragma omp parallel num_threads(Threads(run))
  {
    ChunkScratch& scratch = ThreadChunkScratch();
    std::vector<Placement>& chunk = scratch.chunk;
    std::vector<double>& heights = scratch.heights;
    std::vector<double>& chunk_scores = scratch.scores;
#pragma omp for schedule(dynamic, 1)
    for (std::ptrdiff_t c = 0; c < chunk_count; ++c) {
      const std::size_t begin = static_cast<std::size_t>(c) * per_chunk;
      const std::size_t end = std::min(candidates.size(), begin + per_chunk);
      chunk.clear();
      for (std::size_t j = begin; j < end; ++j) {
        chunk.push_back(placements[static_cast<std::size_t>(candidates[j])]);
      }
      heights.resize(chunk.size() * n);
      chunk_scores.resize(chunk.size());
      raycaster.HeightsUnderPlacements(chunk, xz_patch, heights,
                                       &chunk_stats[static_cast<std::size_t>(c)], detail);
      terrain::ScorePlacements(feet, heights, options, chunk_scores);
      for (std::size_t j = begin; j < end; ++j) {
        scores[static_cast<std::size_t>(candidates[j])] = chunk_scores[j - begin];
      }
    }
  }
  if (stats != nullptr) {
    for (const QueryStats& s : chunk_stats) stats->Add(s);
  }
}

}  // namespace

Status FitFlat(const FootSamples& feet, FitResult* result) {
  result->origin_xz = SegmentOrigin(feet);
  result->flat = true;
  terrain::TerrainVariant v;
  v.placement.source = terrain::kFlatSource;
  v.origin_xz = result->origin_xz;
  if (!feet.contact_y.empty()) {
    double sum = 0.0;
    for (double y : feet.contact_y) sum += y;
    v.offset_y = sum / static_cast<double>(feet.contact_y.size());
  } else {
    double lowest = std::numeric_limits<double>::infinity();
    for (double y : feet.free_y) lowest = std::min(lowest, y);
    for (double y : feet.airborne_limit_y) lowest = std::min(lowest, y);
    v.offset_y = std::isfinite(lowest) ? lowest : 0.0;
  }
  const std::vector<double> zeros(feet.size(), 0.0);
  v.score = terrain::ScorePlacement(feet, zeros, terrain::FitOptions());
  v.score.offset_y = v.offset_y;
  if (Status s = terrain::MeasureVariant(feet, zeros, &v); !s.ok()) return s;
  result->variants.push_back(std::move(v));
  return Status::Ok();
}

Eigen::Vector2d SegmentOrigin(const FootSamples& feet) {
  std::vector<Eigen::Vector2d> xz;
  feet.AllXz(&xz);
  if (xz.empty()) return Eigen::Vector2d::Zero();
  Eigen::Vector2d lo = xz[0], hi = xz[0];
  for (const Eigen::Vector2d& p : xz) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  return 0.5 * (lo + hi);
}

void ScoreAllPlacements(const TerrainRaycaster& raycaster, std::span<const Placement> placements,
                        const FootSamples& feet, const Eigen::Vector2d& origin_xz,
                        const FitOptions& options, std::span<double> scores, QueryStats* stats,
                        const FitRunOptions& run) {
  std::vector<int> all(placements.size());
  std::iota(all.begin(), all.end(), 0);
  ScoreCandidates(raycaster, placements, std::move(all), feet, PatchXz(feet, origin_xz), options,
                  scores, stats, run, Detail::kFull);
}

Status FitSegment(const TerrainRaycaster& raycaster, std::span<const Placement> placements,
                  const FootSamples& feet, const FitOptions& options, FitResult* result,
                  const FitRunOptions& run) {
  *result = FitResult();
  if (Status s = options.Check(); !s.ok()) return s;
  if (Status s = feet.Check(); !s.ok()) return s;
  result->origin_xz = SegmentOrigin(feet);
  if (feet.contact_y.empty()) return FitFlat(feet, result);
  const auto [lo, hi] = std::minmax_element(feet.contact_y.begin(), feet.contact_y.end());
  if (*hi - *lo < options.flat_threshold_m) return FitFlat(feet, result);
  if (placements.empty()) {
    return Status::Error(ErrorKind::kInternal, "terrain fit: no candidate placements");
  }
  for (const Placement& p : placements) {
    if (p.source < 0 || p.source >= raycaster.source_count()) {
      return Status::Error(ErrorKind::kInternal, "terrain fit: a placement names source " +
                                                     std::to_string(p.source) + " of " +
                                                     std::to_string(raycaster.source_count()));
    }
  }
  const std::size_t count = placements.size();
  const std::vector<Eigen::Vector2d> xz_patch = PatchXz(feet, result->origin_xz);
  std::vector<double> scores(count, std::numeric_limits<double>::infinity());
  std::vector<int> candidates(count);
  std::iota(candidates.begin(), candidates.end(), 0);
  result->candidates = static_cast<int>(count);
  // One pruning pass: the candidates on a subset of the points, the best `keep` go on.
  auto prune = [&](int points, std::size_t keep, Detail detail) {
    if (options.exhaustive || points <= 0 || keep >= candidates.size() ||
        feet.size() <= static_cast<std::size_t>(points)) {
      return false;
    }
    const FootSamples subset = feet.Subset(points);
    std::fill(scores.begin(), scores.end(), std::numeric_limits<double>::infinity());
    ScoreCandidates(raycaster, placements, candidates, subset, PatchXz(subset, result->origin_xz),
                    options, scores, &result->rays, run, detail);
    candidates = terrain::TopK(scores, static_cast<int>(keep));  // only candidates are finite
    std::sort(candidates.begin(), candidates.end());  // index order: ties by index later
    return true;
  };
  const auto prefilter_keep =
      std::max<std::size_t>(static_cast<std::size_t>(options.coarse_keep),
                            static_cast<std::size_t>(std::ceil(options.prefilter_keep_fraction *
                                                               static_cast<double>(count))));
  const bool prefiltered = prune(options.prefilter_points, prefilter_keep, Detail::kCoarse);
  result->prefiltered = static_cast<int>(candidates.size());
  const bool coarse =
      prune(options.coarse_points, static_cast<std::size_t>(options.coarse_keep),
            options.coarse_pass_on_coarse_detail ? Detail::kCoarse : Detail::kFull);
  result->exhaustive = !prefiltered && !coarse;
  result->rescored = static_cast<int>(candidates.size());
  std::fill(scores.begin(), scores.end(), std::numeric_limits<double>::infinity());
  ScoreCandidates(raycaster, placements, candidates, feet, xz_patch, options, scores, &result->rays,
                  run, Detail::kFull);
  const std::vector<int> top = terrain::TopK(scores, options.k);
  // The variants: heights of the winners once more, all points, one batch.
  const std::size_t n = feet.size();
  std::vector<Placement> winners;
  for (int i : top) winners.push_back(placements[static_cast<std::size_t>(i)]);
  std::vector<double> heights(winners.size() * n);
  raycaster.HeightsUnderPlacements(winners, xz_patch, heights, &result->rays);
  terrain::RbfInterpolator rbf;  // the same contact points for every variant: factorise once
  if (Status s = rbf.Prepare(feet.contact_xz, options.rbf); !s.ok()) return s;
  for (std::size_t v = 0; v < winners.size(); ++v) {
    terrain::TerrainVariant variant;
    variant.placement = winners[v];
    variant.placement_index = top[v];
    variant.origin_xz = result->origin_xz;
    const std::span<const double> h(heights.data() + v * n, n);
    variant.score = terrain::ScorePlacement(feet, h, options);
    variant.offset_y = variant.score.offset_y;
    if (Status s = terrain::CorrectVariant(feet, h, rbf, &variant); !s.ok()) return s;
    result->variants.push_back(std::move(variant));
  }
  if (result->variants.empty()) {
    return Status::Error(ErrorKind::kBadInput,
                         "terrain fit: every candidate patch misses the terrain under the feet "
                         "(the segment is larger than the terrain sources?)");
  }
  return Status::Ok();
}

void VariantHeights(const TerrainRaycaster& raycaster, const terrain::TerrainVariant& variant,
                    std::span<const Eigen::Vector2d> xz_world, std::span<double> out_heights,
                    QueryStats* stats) {
  if (variant.placement.source == terrain::kFlatSource) {
    std::fill(out_heights.begin(), out_heights.end(), 0.0);
  } else {
    std::vector<Eigen::Vector2d> xz_patch(xz_world.begin(), xz_world.end());
    for (Eigen::Vector2d& p : xz_patch) p -= variant.origin_xz;
    raycaster.HeightsUnderPlacement(variant.placement, xz_patch, out_heights, stats);
  }
  for (double& h : out_heights) h += variant.offset_y;
  variant.correction.AddTo(xz_world, out_heights);
}

}  // namespace mocapforge::terrain
