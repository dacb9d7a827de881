#include "pipeline/stage_options.h"

#include <cstdio>

#include "formats/sha256.h"
#include "pipeline/ingest.h"

namespace mocapforge::pipeline {
namespace {

// Bumped whenever a stage's output computed from the same inputs changes.
constexpr const char* kIngestAlgorithm = "ingest-6";
// labels-3: contact defaults measured on the corpus (heel 0.8, toe 0.6 m/s), running flights
// longer than jump_min_airborne_s are jog flights (features/gait.h).
constexpr const char* kLabelAlgorithm = "labels-3";
constexpr const char* kTerrainAlgorithm = "terrain-1";
constexpr const char* kFeatureAlgorithm = "features-3";

std::string Number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

std::string Hex(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%a", v);
  return buf;
}

std::string List(const std::vector<int>& values) {
  std::string text;
  for (int k : values) text += std::to_string(k) + ",";
  return text;
}

std::string ClipKey(const ClipKeyInputs& clip) {
  return "\nclip=" + clip.source_sha256 + "/" + clip.settings_hash + (clip.mirrored ? "/m" : "");
}

}  // namespace

formats::LabelsConfig EffectiveLabels(const formats::LabelsConfig& labels,
                                      const ContactOverrides& overrides) {
  formats::LabelsConfig out = labels;
  if (overrides.velocity_mps) {
    out.contact_velocity_mps = *overrides.velocity_mps;
    out.contact_velocity_toe_mps = std::nullopt;
  }
  if (overrides.height_m) {
    out.contact_height_m = *overrides.height_m;
    out.contact_height_toe_m = std::nullopt;
  }
  if (overrides.min_duration_s) {
    out.min_contact_s = *overrides.min_duration_s;
    out.min_gap_s = *overrides.min_duration_s;
  }
  return out;
}

features::RowOptions TerrainOptions::Rows() const {
  features::RowOptions o;
  o.layout = layout;
  o.past_frames = past_frames;
  o.facing_sigma_s = facing_sigma_s;
  return o;
}

StageOptions StageOptionsFor(const formats::Config& config, const ContactOverrides& overrides) {
  StageOptions o;
  const formats::InputConfig& in = config.input;
  o.ingest = {in.profile, in.scale, in.up, in.fps, in.mirror, RequiredFrames(config)};

  const formats::LabelsConfig labels = EffectiveLabels(config.labels, overrides);
  features::ContactOptions& c = o.label.contacts;
  c.heel = {labels.contact_velocity_mps, labels.contact_height_m};
  c.toe = {labels.toe_velocity_mps(), labels.toe_height_m()};
  c.hysteresis = labels.hysteresis;
  c.min_contact_s = labels.min_contact_s;
  c.min_gap_s = labels.min_gap_s;
  o.label.gait = labels.gait;
  o.label.gait_overrides = labels.gait_overrides;

  const formats::TerrainConfig& t = config.terrain;
  features::RowOptions& rows = o.features.rows;
  rows.layout = config.features.layout;
  rows.rotation = config.features.rotation;
  rows.past_relative_to = config.features.past_relative_to;
  rows.past_frames = config.features.past_frames;
  o.terrain = {t.mode,         t.sources, t.variants, t.patch_count,  t.patch_size_m,    t.seed,
               t.flat_threshold_m, t.cell_m, t.height_scale, t.generated, rows.layout, rows.past_frames,
               rows.facing_sigma_s};
  return o;
}

features::RowOptions RowOptionsFor(const formats::Config& config) { return StageOptionsFor(config).features.rows; }

// Each key function binds every member of its options by name: a member added to the struct
// does not compile here until it is put in the key or said why not.

std::string IngestSettingsHash(const IngestOptions& options, const std::string& profile_sha256) {
  const auto& [profile, scale, up, fps, mirror, required_frames] = options;
  (void)mirror;  // the mirror is its own file: redone when it is missing, removed when off
  char buf[256];
  std::snprintf(buf, sizeof buf, "%s\nscale=%.17g\nup=%s\nfps=%.17g\nrequired_frames=%d\n", kIngestAlgorithm,
                scale.value_or(0.0), std::string(formats::ToString(up)).c_str(), fps, required_frames);
  return formats::Sha256Hex(std::string(buf) + "profile=" + (profile == "auto" ? std::string("auto") : profile_sha256));
}

std::string LabelsHash(const LabelOptions& options, const ClipKeyInputs& clip, const std::string& override_entry,
                       const std::string& annotation_hashes) {
  const auto& [contacts, gait, gait_overrides] = options;
  (void)gait_overrides;  // per clip: the entry that matches it is `override_entry`
  const auto& [heel, toe, hysteresis, min_contact_s, min_gap_s, planted_percentile] = contacts;
  (void)planted_percentile;  // not configurable: a change is a new kLabelAlgorithm
  const auto& [heel_velocity_mps, heel_height_m] = heel;
  const auto& [toe_velocity_mps, toe_height_m] = toe;
  std::string key = kLabelAlgorithm + ClipKey(clip);
  key += "\nheel=" + Number(heel_velocity_mps) + "," + Number(heel_height_m);
  key += "\ntoe=" + Number(toe_velocity_mps) + "," + Number(toe_height_m);
  key += "\nhysteresis=" + Number(hysteresis) + "\nmin=" + Number(min_contact_s) + "," + Number(min_gap_s);
  key += "\ngait=" + (gait ? std::string(formats::ToString(*gait)) : "auto");
  if (!override_entry.empty()) key += "\noverride=" + override_entry;
  key += "\nfiles=" + annotation_hashes;
  return formats::Sha256Hex(key);
}

std::string TerrainBaseKey(const TerrainOptions& options) {
  const auto& [mode, sources, variants, patch_count, patch_size_m, seed, flat_threshold_m, cell_m, height_scale,
               generated, layout, past_frames, facing_sigma_s] = options;
  (void)sources;  // the stage appends the hash of the files' names and bytes
  std::string key = kTerrainAlgorithm;
  key += "\nmode=" + std::string(formats::ToString(mode));
  key += "\nlayout=" + std::string(formats::ToString(layout)) + " past=" + List(past_frames);
  key += " sigma=" + Hex(facing_sigma_s);
  if (mode == formats::TerrainMode::kFit) {
    key += "\nvariants=" + std::to_string(variants) + " patches=" + std::to_string(patch_count) +
           " size=" + Hex(patch_size_m) + " seed=" + std::to_string(seed) + " flat=" + Hex(flat_threshold_m) +
           " cell=" + Hex(cell_m) + " scale=" + Hex(height_scale) + " generated=" + std::to_string(generated);
  }
  return key;
}

std::string TerrainHash(const std::string& base_key, const ClipKeyInputs& clip, const std::string& labels_hash) {
  return formats::Sha256Hex(base_key + ClipKey(clip) + "\nlabels=" + labels_hash);
}

std::string FeaturesHash(const FeatureOptions& options, const ClipKeyInputs& clip, const std::string& labels_hash,
                         const std::string& terrain_hash) {
  const auto& [rows] = options;
  const auto& [layout, rotation, past_relative_to, past_frames, facing_sigma_s, pfnn_units_per_metre] = rows;
  std::string key = kFeatureAlgorithm + ClipKey(clip);
  key += "\nlabels=" + labels_hash;
  key += "\nlayout=" + std::string(formats::ToString(layout)) + " rotation=" +
         std::string(formats::ToString(rotation)) + " past_relative_to=" +
         std::string(formats::ToString(past_relative_to)) + " past=" + List(past_frames);
  char buf[64];
  std::snprintf(buf, sizeof buf, " sigma=%.17g units=%.17g", facing_sigma_s, pfnn_units_per_metre);
  key += buf;
  key += "\nterrain=" + terrain_hash;
  return formats::Sha256Hex(key);
}

}  // namespace mocapforge::pipeline
