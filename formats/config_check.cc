// The range checks of a config (config_schema.h) and Config::Check().
#include <cmath>
#include <set>

#include "formats/config.h"
#include "formats/config_schema.h"
#include "formats/toml_text.h"

namespace mocapforge::formats {
namespace config_schema {
namespace {

// value > 0, finite.
void CheckPositive(Issues* issues, const char* path, double v, const char* unit) {
  if (std::isfinite(v) && v > 0.0) return;
  std::string message = "expected a number > 0";
  if (*unit != '\0') message = message + " (" + unit + ")";
  issues->Add(path, message + ", got " + FormatNumber(v));
}

// value >= 0, finite.
void CheckNonNegative(Issues* issues, const char* path, double v, const char* unit) {
  if (std::isfinite(v) && v >= 0.0) return;
  issues->Add(path, std::string("expected a number >= 0 (") + unit + "), got " + FormatNumber(v));
}


}  // namespace

void CheckIntRange(Issues* issues, const std::string& path, std::int64_t v, std::int64_t lo,
                   std::int64_t hi) {
  if (v >= lo && v <= hi) return;
  std::string message = "expected an integer ";
  if (hi == std::numeric_limits<std::int64_t>::max()) {
    message += ">= " + std::to_string(lo);
  } else {
    message += "in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
  }
  issues->Add(path, message + ", got " + std::to_string(v));
}


namespace {

void CheckSeed(Issues* issues, const char* path, std::uint64_t seed) {
  if (seed <= kMaxSeed) return;
  issues->Add(path, "expected an integer in [0, 2^63), got " + std::to_string(seed));
}

void CheckPathList(Issues* issues, const char* path, const std::vector<std::string>& list,
                   const char* what) {
  for (std::size_t i = 0; i < list.size(); ++i) {
    if (list[i].empty()) issues->Add(IndexPath(path, i), std::string("expected a non-empty ") + what);
  }
}


}  // namespace

namespace {

// A key of a table of entries (prefix."key"): non-empty, and not seen before.
void CheckEntryKey(Issues* issues, const std::string& path, std::string_view key,
                   std::set<std::string_view>* seen, const char* empty_what, const char* what) {
  if (key.empty()) issues->Add(path, std::string("expected a non-empty ") + empty_what);
  if (!seen->insert(key).second) issues->Add(path, std::string("duplicate ") + what);
}

}  // namespace

void CheckRanges(const Config& c, Issues* issues) {
  const InputConfig& in = c.input;
  if (in.files.empty()) {
    issues->Add("input.files", "expected at least one glob, e.g. files = [\"captures/*.bvh\"]");
  }
  CheckPathList(issues, "input.files", in.files, "glob");
  if (in.profile.empty()) {
    issues->Add("input.profile", "expected \"auto\" or a path to a profile TOML, got \"\"");
  }
  if (in.scale && !(std::isfinite(*in.scale) && *in.scale > 0.0)) {
    issues->Add("input.scale", "expected \"auto\" or a number > 0 (file units -> metres), got " +
                                   FormatNumber(*in.scale));
  }
  if (!(std::isfinite(in.fps) && in.fps > 0.0 && in.fps <= 1000.0)) {
    issues->Add("input.fps", "expected a number in (0, 1000] (frames/s), got " + FormatNumber(in.fps));
  }

  const LabelsConfig& lb = c.labels;
  CheckPositive(issues, "labels.contact_velocity", lb.contact_velocity_mps, "m/s");
  CheckPositive(issues, "labels.contact_height", lb.contact_height_m, "m");
  if (lb.contact_velocity_toe_mps) {
    CheckPositive(issues, "labels.contact_velocity_toe", *lb.contact_velocity_toe_mps, "m/s");
  }
  if (lb.contact_height_toe_m) {
    CheckPositive(issues, "labels.contact_height_toe", *lb.contact_height_toe_m, "m");
  }
  if (!(std::isfinite(lb.hysteresis) && lb.hysteresis >= 1.0)) {
    issues->Add("labels.hysteresis", "expected a number >= 1 (ratio), got " + FormatNumber(lb.hysteresis));
  }
  CheckNonNegative(issues, "labels.min_contact_s", lb.min_contact_s, "s");
  CheckNonNegative(issues, "labels.min_gap_s", lb.min_gap_s, "s");
  std::set<std::string_view> patterns;
  for (const GaitOverride& o : lb.gait_overrides) {
    CheckEntryKey(issues, KeyPath("labels.gait_overrides", o.pattern), o.pattern, &patterns, "glob",
                  "glob");
  }

  const TerrainConfig& tr = c.terrain;
  CheckPathList(issues, "terrain.sources", tr.sources, "path");
  CheckIntRange(issues, "terrain.variants", tr.variants, 1, kMaxVariants);
  CheckIntRange(issues, "terrain.patch_count", tr.patch_count, 1, kMaxPatchCount);
  if (tr.variants >= 1 && tr.patch_count >= 1 && tr.variants > tr.patch_count) {
    issues->Add("terrain.variants",
                "expected at most terrain.patch_count (" + std::to_string(tr.patch_count) +
                    ") variants, got " + std::to_string(tr.variants),
                "terrain.patch_count");
  }
  CheckPositive(issues, "terrain.patch_size_m", tr.patch_size_m, "m");
  CheckSeed(issues, "terrain.seed", tr.seed);
  CheckNonNegative(issues, "terrain.flat_threshold_m", tr.flat_threshold_m, "m");
  CheckPositive(issues, "terrain.cell_m", tr.cell_m, "m");
  CheckPositive(issues, "terrain.height_scale", tr.height_scale, "m");
  CheckIntRange(issues, "terrain.generated", tr.generated, 1, 1000);

  const FeaturesConfig& ft = c.features;
  if (ft.past_frames.empty()) {
    issues->Add("features.past_frames",
                "expected a non-empty array of frame offsets >= 1, e.g. [1, 10, 20, 30, 40]");
  }
  for (std::size_t i = 0; i < ft.past_frames.size(); ++i) {
    const int k = ft.past_frames[i];
    const std::string path = IndexPath("features.past_frames", i);
    if (k < 1 || k > kMaxPastFrame) {
      CheckIntRange(issues, path, k, 1, kMaxPastFrame);
    } else if (i > 0 && k <= ft.past_frames[i - 1]) {
      issues->Add(path, "expected strictly increasing frame offsets, got " + std::to_string(k) +
                            " after " + std::to_string(ft.past_frames[i - 1]));
    }
  }

  const StatsConfig& st = c.stats;
  CheckPositive(issues, "stats.joint_weight", st.joint_weight, "");
  CheckPositive(issues, "stats.other_weight", st.other_weight, "");
  CheckPositive(issues, "stats.min_std", st.min_std, "");
  std::set<std::string_view> blocks;
  for (const BlockNormConfig& b : st.blocks) {
    const std::string path = KeyPath("stats.blocks", b.block);
    CheckEntryKey(issues, path, b.block, &blocks, "block name", "block");
    if (b.weight) CheckPositive(issues, (path + ".weight").c_str(), *b.weight, "");
  }

  const OutputConfig& out = c.output;
  if (out.dir.empty()) issues->Add("output.dir", "expected a non-empty path");
  if (out.work.empty()) issues->Add("output.work", "expected a non-empty path");
  CheckIntRange(issues, "output.shard_rows", out.shard_rows, 1, std::numeric_limits<std::int64_t>::max());
  CheckIntRange(issues, "output.chunk_rows", out.chunk_rows, 0, std::numeric_limits<std::int64_t>::max());
  if (out.compression_level < 0 || out.compression_level > 9) {
    issues->Add("output.compression", "expected false, true or a gzip level in [0, 9], got " +
                                          std::to_string(out.compression_level));
  }
  if (!(std::isfinite(out.val_fraction) && out.val_fraction >= 0.0 && out.val_fraction < 1.0)) {
    issues->Add("output.val_fraction", "expected a number in [0, 1), got " + FormatNumber(out.val_fraction));
  }
  CheckSeed(issues, "output.seed", out.seed);
}

}  // namespace config_schema

Status Config::Check() const {
  config_schema::Issues issues;
  config_schema::CheckRanges(*this, &issues);
  if (issues.list().empty()) return Status::Ok();
  std::string text;
  for (const config_schema::Issue& issue : issues.list()) {
    if (!text.empty()) text += '\n';
    text += issue.path + ": " + issue.message;
  }
  return Status::Error(ErrorKind::kConfig, std::move(text));
}

}  // namespace mocapforge::formats
