// The ingest stage (DESIGN.md sections 1, 2, 8): every input BVH becomes a canonical clip in
// WORK/clips/<id>.h5 (and its mirror image in <id>~mirror.h5 with input.mirror), in metres,
// Y up, at input.fps. Clips run in parallel (OpenMP); a clip whose input bytes and ingest
// settings are unchanged is not redone. Results do not depend on the thread count.
#pragma once

#include <string>
#include <vector>

#include "formats/config.h"
#include "formats/status.h"
#include "pipeline/clip_loop.h"
#include "pipeline/run_options.h"

namespace mocapforge::pipeline {

struct IngestedClip : ClipOutcome {
  bool mirrored = false;
  int frames = 0;
  double fps = 0.0;
  double source_fps = 0.0;
  int source_frames = 0;
  double metres_per_unit = 0.0;
  std::string unit;
  bool scale_guessed = false;
  double standing_height_m = 0.0;
};

struct IngestResult {
  std::vector<IngestedClip> clips;  // input order, each original followed by its mirror
  int written = 0;
  int up_to_date = 0;
  int skipped = 0;
  double seconds = 0.0;
};

// Frames a canonical clip needs so that at least one row's windows fit: the trajectory spans
// -1 s .. +1 s around frame i (and T_{i+1} one frame further), the past windows reach back
// max(past_frames) frames plus one for the velocity.
int RequiredFrames(const formats::Config& config);

// Runs the stage. A non-ok Status is a failure of the whole run (no inputs, an unreadable
// profile, an unwritable work directory, or a bad clip with options.strict); bad clips are
// otherwise recorded in the result and in WORK/report.json, and the others go on.
Status RunIngest(const formats::Config& config, const RunOptions& options, IngestResult* result);

}  // namespace mocapforge::pipeline
