// The shard stage (DESIGN.md sections 6, 7): normalisation statistics over the training split,
// normalised HDF5 shards (format_version 1, docs/format.md), stats.h5, report.json and the
// manifest, in the output directory. Train and validation are split by clip (a mirror goes
// with its original). Every file is written under a temporary name and renamed; the manifest
// is written last and removed first, so an interrupted run never looks complete; leftovers of a
// killed run (*.tmp-<pid>) are removed by the next one. Rows are written in clip order by one
// writer, compressed chunks are filtered on all threads: the output does not depend on the
// thread count. Not thread-safe: one run at a time per output directory.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "features/norm_stats.h"
#include "formats/config.h"
#include "formats/status.h"
#include "pipeline/dataset_files.h"
#include "pipeline/dataset_split.h"
#include "pipeline/features_stage.h"
#include "pipeline/run_options.h"

namespace mocapforge::pipeline {

struct ShardResult {
  std::string dir;             // where the shards went (output.dir or its part-I-of-N)
  bool up_to_date = false;
  // Up to date shards, but stats.h5 or report.json was missing or changed, or a shard-like file
  // not in the manifest was there: those were rewritten (removed), and the manifest again.
  bool repaired = false;
  bool awaiting_merge = false; // a partition wrote its partial statistics; merge-stats next
  bool empty_partition = false; // the partition has no clip
  std::vector<ShardInfo> shards;
  std::int64_t train_rows = 0;
  std::int64_t val_rows = 0;
  int train_clips = 0;
  int val_clips = 0;
  std::vector<int> zero_std_x;  // columns whose std was replaced by 1
  std::vector<int> zero_std_y;
  std::uint64_t bytes = 0;      // shard bytes (written, or listed when up to date)
  int stale_removed = 0;        // shards of an earlier build that this one did not write
  int temporary_removed = 0;    // *.tmp-<pid> files of killed runs
  int groups = 0;               // originals with rows in this run (a mirror goes with its original)
  double seconds = 0.0;
  std::vector<std::pair<std::string, std::string>> skipped;  // (clip id, reason)
};

// Single build: stats.h5 and the shards in output.dir. With options.partitioned(): the
// partition's partial statistics in output.dir/part-I-of-N/stats.h5 and, once merge-stats has
// written output.dir/stats.h5 from them, the partition's shards normalised with it.
Status RunShards(const formats::Config& config, const RunOptions& options,
                 const std::vector<FeaturedClip>& featured, ShardResult* result);

struct MergeResult {
  int parts = 0;
  int groups = 0;      // groups with rows over all partitions
  int val_groups = 0;  // of which validation
  std::int64_t train_rows = 0;
};
// Reduces partial statistics (PART_DIR/stats.h5 of each partition, merged in sorted order)
// into OUT_DIR/stats.h5 with the normalisation of the merged statistics and the split. Every
// partition I of N must be given exactly once.
Status MergeStats(const std::string& out_dir, const std::vector<std::string>& part_dirs, MergeResult* result);

}  // namespace mocapforge::pipeline
