// Terrain fitting kernels, after Holden, Komura, Saito 2017 (PFNN), section 5: patches of
// terrain sources are scored by how well a locomotion segment's foot-down points fit them
// after aligning mean heights, with penalties for free feet below the terrain and, in jumps,
// terrain rising under airborne feet; the best k are kept and deformed with a linear radial
// basis function so the feet touch the ground exactly.
//
// These kernels are pure: they take terrain heights already queried (terrain/raycaster.h
// casts the rays, terrain/terrain_fitter.h runs the search) and write into caller memory.
// Frames and units: canonical space, Y up, metres, radians. A placement maps the patch frame
// (world xz minus the segment's origin, terrain/terrain_fitter.h) into a source's frame.
// Everything here is thread-safe (no shared state).
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <limits>
#include <memory>
#include <span>
#include <vector>

#include "formats/status.h"

namespace mocapforge::terrain {

// Source index of the flat plane used for flat segments (no source is queried).
inline constexpr int kFlatSource = -1;

// A patch: a square of terrain source `source`, centred at (x, z) in the source's frame and
// turned by `yaw` about +y. source_from_patch(p) = (x, z) + R_y(yaw) p, where R_y(yaw) maps
// (px, pz) to (cos(yaw) px + sin(yaw) pz, -sin(yaw) px + cos(yaw) pz) (right-handed, Y up).
struct Placement {
  int source = 0;
  double x = 0.0;    // m
  double z = 0.0;    // m
  double yaw = 0.0;  // rad
  bool operator==(const Placement&) const = default;
};

// source_from_patch as above, for many points at once (one sin/cos per call).
void SourceFromPatch(const Placement& placement, std::span<const Eigen::Vector2d> xz_patch,
                     std::span<Eigen::Vector2d> xz_source);

// Where patches may lie in a source: its xz bounds in the source's frame, m.
struct SourceExtent {
  double min_x = 0.0, min_z = 0.0, max_x = 0.0, max_z = 0.0;
};

// `count` placements, uniform over the area where a patch of side patch_size_m fits inside
// its source under any rotation (centres at least patch_size_m / sqrt(2) from every edge),
// sources weighted by that area; yaw uniform in [0, 2 pi). Deterministic for a seed (the
// generator of terrain/terrain_generate.h). Sources too small for a patch get none; an
// error when none is large enough or the arguments are invalid.
Status SamplePatches(std::span<const SourceExtent> extents, int count, double patch_size_m,
                     std::uint64_t seed, std::vector<Placement>* out);

// The foot points of one segment, world frame (x, z) and heights y in metres. y is the height
// of the sole (the joint's height minus its planted clearance), so a planted foot has y equal
// to the ground height.
struct FootSamples {
  // Foot-down points: the terrain should pass through them.
  std::vector<Eigen::Vector2d> contact_xz;
  std::vector<double> contact_y;
  // Feet not in contact: the terrain should stay below them.
  std::vector<Eigen::Vector2d> free_xz;
  std::vector<double> free_y;
  // Jump segments, feet during flight: the terrain should stay below limit_y (the line from
  // the take-off height to the landing height), so jumps are not fitted over bumps.
  std::vector<Eigen::Vector2d> airborne_xz;
  std::vector<double> airborne_limit_y;
  // Optional weights per point of each kind (empty = every point weighs 1): the means of the
  // score become weighted means. Subset() sets them so a few points stand for many.
  std::vector<double> contact_w, free_w, airborne_w;

  std::size_t size() const { return contact_xz.size() + free_xz.size() + airborne_xz.size(); }
  // The xz of every point in query order: contacts, then free, then airborne. Heights passed
  // to the kernels below follow this order.
  void AllXz(std::vector<Eigen::Vector2d>* out) const;
  // At most max_points points for a quick estimate of the score: contacts get 2/3 of the
  // budget when there are other points (each non-empty kind at least min(count, 4)), the
  // free and airborne points share the rest in proportion to their counts. In each kind the
  // points are chosen by farthest-point sampling in xz (spread over the footprints, not over
  // the frames), kept in index order, and weighted by the number of points nearest to them
  // (times their own weights), so the subset's weighted means estimate the full means.
  FootSamples Subset(int max_points) const;
  // Matching sizes (weights empty or one per point), finite values, weights > 0.
  Status Check() const;
};

// Foot samples of frames [begin, end) from the four contact joints (left heel, left toe,
// right heel, right toe; features/contacts.h), taking every `stride`-th frame. positions and
// contacts are [frames * 4], frame-major; a joint is down when its contact value >= 0.5.
// sole_clearance_m (per joint) is subtracted from the joint heights. A contact sample's y is
// the lowest sole height of its contact run (the joint's consecutive frames down within
// [begin, end)): a planted foot rests at one height, and the rise of a heel or toe that is
// still labelled down (up to labels.contact_height) is not the ground. airborne_frames, when not
// empty ([frames], 1 = flight phase of a jump), adds airborne samples for the frames of a
// flight with no joint down, limited by the linear interpolation between the mean sole height
// of the last frame down before the flight and of the first frame down after it.
void FootSamplesFromJoints(std::span<const Eigen::Vector3d> positions,
                           std::span<const float> contacts, int frames, int begin, int end,
                           const std::array<double, 4>& sole_clearance_m,
                           std::span<const std::uint8_t> airborne_frames, int stride,
                           FootSamples* out);

struct RbfOptions {
  // Contact points closer than this (m) are merged into one centre (their mean position and
  // residual): a planted foot can give the same point for many frames, which would make the
  // interpolation matrix singular. Merged points can only be matched on average, so this is
  // small: points farther apart are matched exactly.
  double merge_distance_m = 1e-4;
  // Added to the diagonal of the kernel matrix (m); the correction then misses each centre by
  // regularisation * |weight| (weights grow as residual differences over distances: 0.02 m
  // over 1 mm is a weight of 10), far below a millimetre. The system is solvable without it
  // for distinct centres (Micchelli 1986); it only guards the factorisation.
  double regularisation = 1e-9;
  // More centres than this are merged with a doubled distance until they fit (bounds the
  // O(n^3) factorisation).
  int max_centres = 1024;
};

struct FitOptions {
  int k = 10;  // variants kept per segment, >= 1
  // Coarse-to-fine pruning, in up to three passes (terrain/terrain_fitter.h):
  //  1. prefilter: every placement on prefilter_points foot points, on the sources' coarse
  //     level of detail (fast, approximate rays); the best max(coarse_keep,
  //     prefilter_keep_fraction * placements) go on;
  //  2. coarse: those on coarse_points points (coarse or full detail, see below); the best
  //     coarse_keep go on;
  //  3. fine: those on every point; the best k become the variants.
  // A pass is skipped when it has 0 points or would keep every placement it is given.
  // exhaustive = true skips both (every placement on every point).
  bool exhaustive = false;
  // Defaults tuned on 20 synthetic walks and 19 real flat-floor windows against 20,000
  // placements (docs/terrain.md, "Pruning defaults"): keeping 15% after the prefilter, then 48
  // points against the coarse level of detail in pass 2 and keeping 192 is 1.4x faster than
  // the earlier 25%, 32 points at full detail and 128, with the same top 10 on every synthetic
  // walk and pruned top-10 scores closer to the exhaustive ones on the real windows (worst
  // 11.5% over, against 19.6%); one real window fewer has exactly the exhaustive top 10.
  int prefilter_points = 16;
  double prefilter_keep_fraction = 0.15;  // in (0, 1]
  int coarse_points = 48;
  int coarse_keep = 192;         // >= k
  // Pass 2 against the sources' coarse level of detail (true) or their full detail.
  bool coarse_pass_on_coarse_detail = true;
  double free_weight = 1.0;      // weight of the mean squared depth of free feet below ground
  double airborne_weight = 1.0;  // weight of the mean squared rise above the jump limit
  // A segment whose foot-down heights span less than this (m) is flat: one variant, a plane
  // at the mean foot-down height (TerrainConfig::flat_threshold_m).
  double flat_threshold_m = 0.05;
  RbfOptions rbf;

  Status Check() const;
};

// The score of one placement; lower is better. Non-finite heights (rays that missed the
// source) give score = +inf.
struct PlacementScore {
  double score = std::numeric_limits<double>::infinity();
  double offset_y = 0.0;          // added to the terrain: mean(contact y) - mean(terrain y)
  double contact_mse = 0.0;       // mean squared residual at the contacts after the offset, m^2
  double free_penalty = 0.0;      // mean of max(0, terrain - free y)^2, m^2
  double airborne_penalty = 0.0;  // mean of max(0, terrain - limit y)^2, m^2
};

// heights: terrain heights under the feet (before the offset), FootSamples::AllXz order.
// score = contact_mse + free_weight * free_penalty + airborne_weight * airborne_penalty.
// Without contacts the offset is 0 and only the penalties count.
PlacementScore ScorePlacement(const FootSamples& feet, std::span<const double> heights,
                              const FitOptions& options);

// Scores of many placements: heights is [placements][feet.size()], scores [placements].
void ScorePlacements(const FootSamples& feet, std::span<const double> heights,
                     const FitOptions& options, std::span<double> scores);

// Indices of the k smallest finite scores, best first; ties go to the smaller index, so the
// result is unique. Fewer than k when fewer scores are finite.
std::vector<int> TopK(std::span<const double> scores, int k);

// A smooth height correction interpolating residuals at scattered points: linear radial basis
// function c(p) = sum_i w_i |p - p_i| + c0 with sum_i w_i = 0 (phi(r) = r, polyharmonic of
// order 1, conditionally positive definite; the constant term keeps the system solvable and
// the correction bounded away from the centres). Frames: world xz, m.
class RbfCorrection {
 public:
  // Fits the weights so that c(p_i) = residual_i (up to the regularisation) after merging
  // points closer than options.merge_distance_m. Empty input gives c = 0. To fit several
  // residual sets at the same points, use RbfInterpolator (one factorisation).
  Status Fit(std::span<const Eigen::Vector2d> xz, std::span<const double> residual_m,
             const RbfOptions& options);
  double At(const Eigen::Vector2d& xz) const;
  // heights[i] += c(xz[i]).
  void AddTo(std::span<const Eigen::Vector2d> xz, std::span<double> heights) const;

  bool empty() const { return centres_.empty(); }
  const std::vector<Eigen::Vector2d>& centres() const { return centres_; }
  const std::vector<double>& weights() const { return weights_; }
  double constant() const { return constant_; }

 private:
  friend class RbfInterpolator;
  std::vector<Eigen::Vector2d> centres_;
  std::vector<double> weights_;
  double constant_ = 0.0;
};

// The interpolation system of one set of points, merged and factorised once (O(n^3)), then
// solved for any number of residual sets (O(n^2) each): every variant of a segment has the
// same contact points. Immutable after Prepare(); Fit() is const and thread-safe.
class RbfInterpolator {
 public:
  RbfInterpolator();
  ~RbfInterpolator();
  RbfInterpolator(RbfInterpolator&&) noexcept;
  RbfInterpolator& operator=(RbfInterpolator&&) noexcept;

  Status Prepare(std::span<const Eigen::Vector2d> xz, const RbfOptions& options);
  // residual_m: one per point given to Prepare(); merged points get their mean.
  Status Fit(std::span<const double> residual_m, RbfCorrection* out) const;
  std::size_t point_count() const { return cluster_of_.size(); }
  std::size_t centre_count() const { return centres_.size(); }

 private:
  struct Factorisation;
  std::vector<Eigen::Vector2d> centres_;
  std::vector<int> cluster_of_;  // point -> centre
  std::vector<int> cluster_size_;
  std::unique_ptr<Factorisation> lu_;
};

// One fitted terrain variant of a segment: the height at world xz is
//   source height at placement.SourceFromPatch(xz - origin) + offset_y + correction.At(xz),
// or offset_y + correction.At(xz) for the flat plane (placement.source == kFlatSource).
struct TerrainVariant {
  Placement placement;
  int placement_index = -1;  // index in the candidate list, -1 for the flat plane
  Eigen::Vector2d origin_xz = Eigen::Vector2d::Zero();  // world xz of the patch frame origin
  double offset_y = 0.0;
  RbfCorrection correction;
  PlacementScore score;  // of the fine pass, before the correction
  // After the correction:
  double max_contact_error_m = 0.0;  // max |terrain - contact y|
  double max_penetration_m = 0.0;    // deepest free foot below the terrain (0 if none)
  int penetrating_points = 0;        // free feet below the terrain
};

// Fits variant->correction to the contact residuals, then MeasureVariant(). heights are the
// source heights under every foot point (AllXz order, before the offset); variant's offset_y
// must be set (the score's offset). `rbf` is prepared on feet.contact_xz.
Status CorrectVariant(const FootSamples& feet, std::span<const double> heights,
                      const RbfInterpolator& rbf, TerrainVariant* variant);

// Fills the diagnostics (max_contact_error_m, max_penetration_m, penetrating_points) of the
// variant's terrain (heights + offset_y + correction) under the feet.
Status MeasureVariant(const FootSamples& feet, std::span<const double> heights,
                      TerrainVariant* variant);

}  // namespace mocapforge::terrain
