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
#include "pipeline/ingest.h"
#include "pipeline/label.h"

namespace mocapforge::pipeline {

struct FeaturedClip {
  std::string id;
  std::string source;
  bool ok = false;
  bool up_to_date = false;
  std::string reason;
  int rows = 0;            // over all variants
  int variants = 0;
  int x_dim = 0;
  int y_dim = 0;
  std::string layout_json;
};

struct FeatureResult {
  std::vector<FeaturedClip> clips;
  int written = 0;
  int up_to_date = 0;
  int skipped = 0;
  double seconds = 0.0;
};

std::string FeaturesPath(const std::string& work_dir, const std::string& id);

// Row options from the config's [features].
features::RowOptions RowOptionsFor(const formats::Config& config);

Status RunFeatures(const formats::Config& config, const RunOptions& options,
                   const std::vector<LabelledClip>& labelled, FeatureResult* result);

// The rows of one clip as stored: X, Y, P, and per row frame, terrain variant and gait.
struct ClipRows {
  int count = 0;
  int x_dim = 0;
  int y_dim = 0;
  std::vector<float> x, y, p;
  std::vector<std::uint32_t> frame;
  std::vector<std::uint16_t> terrain;
  std::vector<std::uint8_t> gait;
  std::string layout_json;
  // No rows; the columns keep their memory for the next clip.
  void Clear() {
    count = 0;
    for (auto* v : {&x, &y, &p}) v->clear();
    frame.clear();
    terrain.clear();
    gait.clear();
  }
};
Status ReadClipRows(const std::string& path, ClipRows* rows);

}  // namespace mocapforge::pipeline
