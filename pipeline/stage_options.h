// Stage settings in one place: formats::Config (and the `contacts` command's overrides) turned
// into each stage's complete options value (StageOptionsFor), and each stage's cache key built
// from that whole value plus the stage's algorithm version and its inputs' hashes. Every key
// function names every member of its options (structured bindings: a new member does not
// compile until the key says how it counts), and tests/pipeline/stage_options_test.cc changes
// every member in turn. Units as in formats/config.h. Value types and pure functions.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "features/contacts.h"
#include "features/rows.h"
#include "formats/config.h"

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

struct IngestOptions {
  std::string profile = "auto";  // "auto" or a profile file (its bytes' hash is keyed)
  std::optional<double> scale;   // file units -> metres; nullopt: guessed
  formats::UpAxis up = formats::UpAxis::kY;
  double fps = 60.0;             // canonical rate
  bool mirror = false;           // not keyed: the mirror is its own file, redone when missing
  int required_frames = 0;       // RequiredFrames (pipeline/ingest.h)
};

struct LabelOptions {
  features::ContactOptions contacts;
  std::optional<formats::GaitClass> gait;   // every moving frame gets this label
  std::vector<formats::GaitOverride> gait_overrides;  // keyed per clip: the entry that matches
};

struct TerrainOptions {
  formats::TerrainMode mode = formats::TerrainMode::kFlat;
  std::vector<std::string> sources;  // keyed per run by the files' names and bytes
  // mode = "fit" only (not keyed in flat mode, which does not read them):
  int variants = 10;
  int patch_count = 20000;
  double patch_size_m = 5.0;
  std::uint64_t seed = 1;
  double flat_threshold_m = 0.05;
  double cell_m = 0.1;
  double height_scale = 1.0;
  int generated = 6;
  // The feature rows' frames and root frames, which decide the segments.
  formats::Layout layout = formats::Layout::kMcst;
  std::vector<int> past_frames = {1, 10, 20, 30, 40};
  double facing_sigma_s = features::RowOptions{}.facing_sigma_s;

  // Row options with this stage's members (the others are the defaults; they do not change
  // which frames get rows).
  features::RowOptions Rows() const;
};

struct FeatureOptions {
  features::RowOptions rows;
};

struct StageOptions {
  IngestOptions ingest;
  LabelOptions label;
  TerrainOptions terrain;
  FeatureOptions features;
};

StageOptions StageOptionsFor(const formats::Config& config, const ContactOverrides& overrides = {});

// The feature stage's row options (StageOptionsFor(config).features.rows).
features::RowOptions RowOptionsFor(const formats::Config& config);

// ---- cache keys (SHA-256 hex, or the text hashed for the terrain base key) ---------------------

// The hashes a canonical clip carries into the keys of the stages after ingest.
struct ClipKeyInputs {
  std::string source_sha256;
  std::string settings_hash;
  bool mirrored = false;
};

// The ingest settings_hash stored in every canonical clip. `profile_sha256`: of the profile
// file's bytes (ignored for "auto").
std::string IngestSettingsHash(const IngestOptions& options, const std::string& profile_sha256);

// A clip's labels_hash: the options, the clip, the gait_overrides entry that matches it
// (pattern:label, or empty for none) and the hashes of its annotation files.
std::string LabelsHash(const LabelOptions& options, const ClipKeyInputs& clip, const std::string& override_entry,
                       const std::string& annotation_hashes);

// The part of every clip's terrain key that does not depend on the clip (the sources' hash
// is appended by the stage), as text; TerrainHash hashes it with the clip's inputs.
std::string TerrainBaseKey(const TerrainOptions& options);
std::string TerrainHash(const std::string& base_key, const ClipKeyInputs& clip, const std::string& labels_hash);

// A clip's features_hash.
std::string FeaturesHash(const FeatureOptions& options, const ClipKeyInputs& clip, const std::string& labels_hash,
                         const std::string& terrain_hash);

}  // namespace mocapforge::pipeline
