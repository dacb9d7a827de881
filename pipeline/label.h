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
#include "pipeline/clip_store.h"
#include "pipeline/ingest.h"

namespace mocapforge::pipeline {

// Thresholds given on the command line (`mocapforge contacts`), over the config's.
struct ContactOverrides {
  std::optional<double> velocity_mps;    // heel and toe
  std::optional<double> height_m;        // heel and toe
  std::optional<double> min_duration_s;  // min_contact_s and min_gap_s
};

// The config's [labels] with the overrides applied.
formats::LabelsConfig EffectiveLabels(const formats::LabelsConfig& labels,
                                      const ContactOverrides& overrides);

struct LabelledClip {
  std::string id;
  std::string source;
  bool ok = false;
  bool up_to_date = false;
  std::string reason;
  int frames = 0;
  std::array<double, 4> duty_factor{};        // left heel, left toe, right heel, right toe
  std::array<double, 4> planted_clearance_m{};
  std::array<int, 4> slow_but_lifted_frames{};
  std::array<double, 5> gait_share{};         // share of frames per dominant class
  std::string gait_source;                    // "gait-file", "labels-csv", "override", "config", "auto"
  std::string phase_source;                   // "phase-file", "contacts"
  int contact_frames_changed = -1;            // vs. the labels replaced; -1 when there were none
};

struct LabelResult {
  std::vector<LabelledClip> clips;
  int written = 0;
  int up_to_date = 0;
  int skipped = 0;
  double seconds = 0.0;
};

std::string LabelsPath(const std::string& work_dir, const std::string& id);

// Labels every ok clip of `ingested`.
Status RunLabel(const formats::Config& config, const RunOptions& options,
                const std::vector<IngestedClip>& ingested, const ContactOverrides& overrides,
                LabelResult* result);

// Labels of one clip as stored (for the feature stage, render and tests).
struct ClipLabels {
  int frames = 0;
  std::vector<float> contacts;  // [frames * 4]
  std::vector<float> gait;      // [frames * 5]
  std::vector<double> phase;    // [frames], cycles [0, 1)
  std::vector<double> dphase;   // [frames], cycles per frame
};
Status ReadLabels(const std::string& path, ClipLabels* labels);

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
// computes them: contacts with `labels`' thresholds over the clip's floor (the planted
// clearance absorbs its height), and AutoGait with the default options on that flat floor.
struct AutomaticLabels {
  std::vector<float> contacts;  // [frames * 4], left heel, left toe, right heel, right toe
  features::ContactDiagnostics diagnostics;
  std::vector<float> gait;      // [frames * 5], stand, walk, jog, jump, crouch
};
AutomaticLabels ComputeAutomaticLabels(const CanonicalClip& clip, const formats::LabelsConfig& labels);

}  // namespace mocapforge::pipeline
