// The label stage (DESIGN.md section 3): foot contacts, gait and phase for every canonical
// clip, in WORK/clips/<id>.labels.h5, recomputed only when the clip or a label setting (or an
// annotation file beside the BVH) changed; and `label --eval`, the automatic labels against
// annotation files. Clips run in parallel; HDF5 access is serialised. docs/labels.md.
#pragma once

#include <array>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "features/contacts.h"
#include "features/gait.h"
#include "formats/config.h"
#include "formats/status.h"
#include "pipeline/clip_files.h"
#include "pipeline/clip_loop.h"
#include "pipeline/ingest.h"
#include "pipeline/stage_options.h"

namespace mocapforge::pipeline {

// A clip's outcome and, when ok, its figures (gait_source: "gait-file", "labels-csv",
// "override", "config", "auto"; phase_source: "phase-file", "contacts").
struct LabelledClip : ClipOutcome, LabelsSummary {
  int contact_frames_changed = -1;            // vs. the labels replaced; -1 when there were none
};

struct LabelResult {
  std::vector<LabelledClip> clips;
  int written = 0;
  int up_to_date = 0;
  int skipped = 0;
  double seconds = 0.0;
};

// Labels every ok clip of `ingested`.
Status RunLabel(const formats::Config& config, const RunOptions& options,
                const std::vector<IngestedClip>& ingested, const ContactOverrides& overrides,
                LabelResult* result);

// `label --eval`: the automatic labels (contacts with the config's thresholds, AutoGait, phase
// from the contacts) of every ok clip against the annotation files beside its BVH, whatever
// labels.gait and gait_overrides say. Gait: per-class precision and recall of the dominant
// classes (features::EvaluateGait) against <clip>.gait (every frame) or, without it,
// <clip>.labels.csv (the frames its intervals cover). Phase: the mean absolute difference
// against <clip>.phase in cycles, wrapped (each frame's difference is in [0, 0.5]). A mirrored
// clip is compared with the same files (its phase reference shifted half a cycle, as the label
// stage does). Reads the clips; writes nothing.
struct ClipEvaluation {
  std::string id;
  std::string source;
  bool ok = false;      // false: the clip or an annotation file could not be read (reason)
  std::string reason;
  int frames = 0;
  std::string gait_reference;  // "gait-file", "labels-csv", or empty: none
  int gait_frames = 0;         // frames compared
  features::GaitEval gait;
  bool phase_reference = false;
  int phase_frames = 0;
  double phase_mean_abs_diff_cycles = 0.0;
  bool annotated() const { return !gait_reference.empty() || phase_reference; }
};

struct LabelEvaluation {
  std::vector<ClipEvaluation> clips;  // in the order of `ingested`
  // Over every compared frame of every clip.
  features::GaitEval gait;
  int gait_frames = 0;
  int gait_clips = 0;
  double phase_mean_abs_diff_cycles = 0.0;
  int phase_frames = 0;
  int phase_clips = 0;
};

Status EvaluateLabels(const formats::Config& config, const RunOptions& options,
                      const std::vector<IngestedClip>& ingested, LabelEvaluation* result);

// Mean over frames of the wrapped absolute difference of two phase tracks in cycles: each
// frame's |a - b| taken modulo 1 and folded to [0, 0.5]. 0 for no frames.
double MeanPhaseDifference(std::span<const double> a, std::span<const double> b);

// ---- Exposed for `mocapforge eval` (inspect/eval.cc) --------------------------------------
// The labels the rules give a clip without annotation files, exactly as the label stage
// computes them: contacts with the label options' thresholds (StageOptionsFor(config).label) over the clip's floor (the planted
// clearance absorbs its height), and AutoGait with the default options on that flat floor.
struct AutomaticLabels {
  std::vector<float> contacts;  // [frames * 4], left heel, left toe, right heel, right toe
  features::ContactDiagnostics diagnostics;
  std::vector<float> gait;      // [frames * 5], stand, walk, jog, jump, crouch
};
AutomaticLabels ComputeAutomaticLabels(const CanonicalClip& clip, const LabelOptions& labels);

}  // namespace mocapforge::pipeline
