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
#include "pipeline/clip_files.h"
#include "pipeline/clip_loop.h"
#include "pipeline/ingest.h"
#include "pipeline/label.h"

namespace mocapforge::pipeline {

inline constexpr double kMinSegmentSeconds = 1.0;
inline constexpr double kMaxSegmentSeconds = 3.0;
inline constexpr double kSideOffsetM = 0.25;  // left/right height samples from the root

struct TerrainedClip : ClipOutcome, TerrainSummary {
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

Status RunTerrain(const formats::Config& config, const RunOptions& options,
                  const std::vector<LabelledClip>& labelled, TerrainResult* result);

}  // namespace mocapforge::pipeline
