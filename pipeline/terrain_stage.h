// The terrain stage (DESIGN.md section 4): terrain variants under every labelled clip, in
// WORK/clips/<id>.terrain.h5, for the feature stage (heights under the trajectory samples)
// and for render and report (heights under the feet, residuals). docs/terrain.md, "The
// terrain stage".
//
// terrain.mode = "flat": one segment over the whole clip, one variant, a plane at the mean
// foot-down sole height. terrain.mode = "fit": the sources of [terrain] (or procedural maps
// written to WORK/terrain/generated/ when none are given) become Embree scenes once per run;
// the patch database (terrain.patch_count placements, WORK/terrain/patches.h5) is sampled
// once per terrain configuration; the frames that get rows are cut into locomotion segments
// (footstep cycles from the phase, merged to at least kMinSegmentSeconds, split at
// kMaxSegmentSeconds where there are no steps), and each segment is fitted on the foot
// points of its window (its frames plus the +-1 s its trajectories reach) with terrain::FitSegment:
// k variants (fewer for a flat segment), corrected so the feet touch the ground.
//
// Recomputed only when the clip, its labels or a terrain setting changed. Clips run one after
// another (each segment fit uses every thread); writing is atomic.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "formats/config.h"
#include "formats/status.h"
#include "pipeline/ingest.h"
#include "pipeline/label.h"

namespace mocapforge::pipeline {

inline constexpr double kMinSegmentSeconds = 1.0;
inline constexpr double kMaxSegmentSeconds = 3.0;
inline constexpr double kSideOffsetM = 0.25;  // left/right height samples from the root

struct TerrainedClip {
  std::string id;
  std::string source;
  bool ok = false;
  bool up_to_date = false;
  std::string reason;
  int variants = 0;   // the most any segment has
  int segments = 0;
  int flat_segments = 0;
  double contact_residual_before_max_m = 0.0;  // after the mean-height offset, before the RBF
  double contact_residual_max_m = 0.0;         // after the correction
  double penetration_max_m = 0.0;              // deepest free foot below the terrain
  long long ray_retries = 0;
  long long rays = 0;
  double seconds = 0.0;
};

struct TerrainResult {
  std::vector<TerrainedClip> clips;
  int written = 0;
  int up_to_date = 0;
  int skipped = 0;
  int sources = 0;
  int placements = 0;
  double setup_seconds = 0.0;  // sources, scenes, patch database
  double seconds = 0.0;
};

std::string TerrainPath(const std::string& work_dir, const std::string& id);

Status RunTerrain(const formats::Config& config, const RunOptions& options,
                  const std::vector<LabelledClip>& labelled, TerrainResult* result);

// WORK/clips/<id>.terrain.h5 as read back. Heights are world y in metres (canonical space).
// Side samples are kSideOffsetM to the root's +x (the character's left) and -x, facing from
// features/root_frame.h (the feature stage's root frames).
struct ClipTerrain {
  std::string mode;  // "flat" or "fit"
  int frames = 0;
  int variants = 0;  // the most any segment has (V)
  struct Segment {
    int row_begin = 0, row_end = 0;        // frames whose rows use this segment's terrain
    int window_begin = 0, window_end = 0;  // frames whose heights are stored (and fitted)
    int variants = 1;
    bool flat = false;
  };
  std::vector<Segment> segments;  // row ranges in order, disjoint
  // Per segment s, variant v < segments[s].variants, window frame f: centre, left, right
  // under the root, [variants][window frames][3], in segment order.
  std::vector<std::vector<double>> window_heights;
  // Per-frame views for render and report: variant v of the segment whose rows hold frame f
  // (its last variant when it has fewer than v + 1; frames outside every row range take the
  // nearest segment). root [V][frames][3] (centre, left, right), feet [V][frames][4] (left
  // heel, left toe, right heel, right toe: terrain under the joint's xz).
  std::vector<double> root_heights;
  std::vector<double> feet_heights;
  // Top-down height map per variant for render: [V][map_depth][map_width], float, cell (ix,
  // iz) at (map_origin_x + ix * map_cell_m, map_origin_z + iz * map_cell_m); each cell from
  // the segment whose row frames' root path passes nearest to it.
  int map_width = 0, map_depth = 0;
  double map_origin_x = 0.0, map_origin_z = 0.0, map_cell_m = 0.1;
  std::vector<float> map_heights;
  // Per segment, variant: the placement (source index, x, z, yaw; source -1 for a plane),
  // its score, max contact error after the correction, deepest penetration.
  struct VariantInfo {
    int source = -1;
    double x = 0.0, z = 0.0, yaw = 0.0, offset_y = 0.0, score = 0.0;
    double contact_error_m = 0.0, penetration_m = 0.0;
  };
  std::vector<std::vector<VariantInfo>> variant_info;
  std::vector<std::string> source_names;

  const double* WindowHeight(int segment, int variant, int frame) const {
    const Segment& s = segments[static_cast<std::size_t>(segment)];
    const std::size_t n = static_cast<std::size_t>(s.window_end - s.window_begin);
    return window_heights[static_cast<std::size_t>(segment)].data() +
           (static_cast<std::size_t>(variant) * n + static_cast<std::size_t>(frame - s.window_begin)) * 3;
  }
};
Status ReadClipTerrain(const std::string& path, ClipTerrain* terrain);

}  // namespace mocapforge::pipeline
