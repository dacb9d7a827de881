// The files of a dataset directory other than the shards (DESIGN.md section 7, docs/format.md):
// OUT/manifest.json as a struct with its one reader and one writer, OUT/stats.h5 (StatsFile), the
// shard file names, and the removal of temporary files that killed runs left. The readers never
// throw: a missing or mistyped field is a problem naming the file and the field. Sizes in bytes,
// counts in rows. Not thread-safe (HDF5): one call at a time per process.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "features/layout.h"
#include "features/norm_stats.h"
#include "formats/status.h"

namespace mocapforge::pipeline {

inline constexpr int kShardFormatVersion = 1;

// ---- shard names ------------------------------------------------------------------------------

// "train-00000.h5", "val-00003.h5".
std::string ShardName(bool val, int index);

// A shard's file name as the shard stage writes it: "train-NNNNN.h5" or "val-NNNNN.h5" (a plain
// name, no directory part); *split gets "train" or "val".
bool IsShardName(const std::string& name, std::string* split);

// Anything a reader's glob would take for a shard: train-* or val-* with the extension .h5.
// Temporary files (*.h5.tmp-<pid>) are not.
bool LooksLikeShard(const std::string& name);

// ---- manifest.json ----------------------------------------------------------------------------

struct ShardInfo {
  std::string name;    // "train-00000.h5"
  std::string split;   // "train" or "val"
  std::int64_t rows = 0;    // read back: -1 when the manifest lacks it (a problem)
  std::string sha256;
  std::int64_t bytes = 0;   // read back: -1 when the manifest lacks it (a problem)
};

struct Manifest {
  int format_version = kShardFormatVersion;  // format "mocapforge-dataset"
  std::string version;         // mocapforge's version that wrote it
  std::string config_sha256;   // of the effective config TOML
  std::string inputs_sha256;   // of everything the shards depend on (the shard stage's cache key)
  std::string layout_name;
  std::int64_t x_dim = -1, y_dim = -1;  // read back: -1 when the manifest lacks them (a problem)
  std::string stats_name = "stats.h5";  // relative to the manifest's directory; read back: "" when missing
  std::string stats_sha256;
  std::vector<ShardInfo> shards;  // in the manifest's order
  std::int64_t shard_entries = 0; // read back: entries of the list, those skipped for a problem included
  // totals; read back: -1 when the manifest lacks them (train_clips, val_clips and bytes may be
  // absent without a problem: manifests written by hand or by tests)
  std::int64_t train_rows = 0, val_rows = 0, train_clips = 0, val_clips = 0, total_shards = 0, bytes = 0;
  bool totals_read = false;  // read back: train_rows, val_rows and shards were there
};

// Parses a manifest and collects every problem, in the order found, each a line naming the field
// ("shards[2]: train-00002.h5 has no row count"). Entries whose name is not a shard name or is
// listed twice are left out of m->shards. Returns false when the manifest cannot be used at all
// (not JSON, another format or version, no shard list); the problems then say why.
bool ParseManifest(std::string_view text, Manifest* m, std::vector<std::string>* problems);

// Reads and parses `path`: false with "cannot be read" when it cannot be read, else ParseManifest.
bool ReadManifest(const std::string& path, Manifest* m, std::vector<std::string>* problems);

// The same, the first problem as kBadInput "<path>: <problem>".
Status ReadManifest(const std::string& path, Manifest* m);

// The manifest's bytes (JSON, 2-space indent, keys sorted, a final newline), written atomically.
std::string ManifestText(const Manifest& m);
Status WriteManifest(const std::string& path, const Manifest& m);

// ---- the layout JSON ---------------------------------------------------------------------------

// The blocks of one side ("x" or "y") of a layout JSON (docs/format.md), as the normalisation
// needs them. A missing or mistyped field leaves that member at its default; never throws.
std::vector<features::Block> LayoutBlocks(const nlohmann::json& layout, const char* side);

// ---- stats.h5 ---------------------------------------------------------------------------------

// stats.h5: per side (X, Y) count, mean, m2 (float64), the std and mean as used (float32) and
// the zero-std columns; attributes kind ("single", "partial" or "merged"), layout JSON, config
// TOML and, for merged statistics, the sha256 of every partial file merged.
//
// Partitions and the split: the split is decided over the groups that have rows in the whole
// build, which a partition does not know before merge-stats. A partition's first K groups with
// rows in SplitKey order (K = ValidationGroupCount of all the config's groups, the most there
// can be) are "candidates": their statistics are kept per group (/candidates/X/..., attribute
// candidates), and /X, /Y hold the rest (groups that are training in any case). merge-stats
// decides the split over every partition's `groups`, adds the candidates that are training, and
// records the validation groups (val_groups) that the partitions' second runs then use.
struct StatsFile {
  std::string kind;
  std::string layout_json;
  std::string config_toml;
  std::vector<std::string> parts;
  features::ColumnStats x, y;
  features::Normalisation norm_x, norm_y;
  std::vector<std::string> val_groups;  // single, merged: originals of the validation groups, by key
  // partial only:
  std::vector<std::int32_t> partition;  // {I, N}
  std::vector<std::string> groups;      // originals with rows in this partition, by key
  std::vector<std::string> candidates;  // the first K of `groups`; not in x, y
  std::vector<features::ColumnStats> candidate_x, candidate_y;  // per candidate
};
Status WriteStatsFile(const std::string& path, const StatsFile& stats);
Status ReadStatsFile(const std::string& path, StatsFile* stats);

// ---- leftovers of killed runs -----------------------------------------------------------------

// Removes the "<base>.tmp-<pid>" files (formats::TemporaryPathFor) of `dir` whose base `ours`
// accepts and whose process is gone. Returns how many.
int RemoveTemporaryFiles(const std::string& dir, const std::function<bool(const std::string&)>& ours);

}  // namespace mocapforge::pipeline
