// The feature stage (DESIGN.md section 5): the X/Y (and P) rows of every labelled clip and
// terrain variant, in WORK/clips/<id>.features.h5, recomputed only when the clip, its labels,
// its terrain or a feature setting changed. Clips run in parallel; HDF5 access is serialised.
#pragma once

#include <string>
#include <vector>

#include "features/layout.h"
#include "features/rows.h"
#include "formats/config.h"
#include "formats/status.h"
#include "pipeline/clip_files.h"
#include "pipeline/clip_loop.h"
#include "pipeline/ingest.h"
#include "pipeline/label.h"

namespace mocapforge::pipeline {

struct FeaturedClip : ClipOutcome, RowsSummary {};

struct FeatureResult {
  std::vector<FeaturedClip> clips;
  int written = 0;
  int up_to_date = 0;
  int skipped = 0;
  double seconds = 0.0;
};

Status RunFeatures(const formats::Config& config, const RunOptions& options,
                   const std::vector<LabelledClip>& labelled, FeatureResult* result);

}  // namespace mocapforge::pipeline
