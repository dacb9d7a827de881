// Statistics of a built dataset (`mocapforge stats`, docs/stats.md): per column and per layout
// block, count, mean, std, min, max and NaN/Inf counts of /X, /Y (and /P), either as stored
// (normalised) or un-normalised with the shard's /norm (raw = stored * std + mean, the exact
// inverse of docs/format.md's (x - mean) / std), and the blocks that moved most between two
// datasets. Shards are read in row blocks (one HDF5 chunk of rows at a time), so memory is bounded
// by a block, not by a shard; moments are accumulated in double (two-pass per row block, merged
// with Chan et al.'s formula, the same as features/norm_stats). Not thread-safe (HDF5): one call
// at a time per process.
#pragma once

#include <cstdint>
#include <functional>
#include <limits>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "features/layout.h"
#include "formats/status.h"

namespace mocapforge::inspect {

inline constexpr int kDatasetStatsFormatVersion = 1;  // of the --json output (docs/stats.md)

enum class SplitSelection : unsigned char { kTrain = 0, kVal = 1, kAll = 2 };
// "train", "val" or "all"; false for anything else.
bool ParseSplitSelection(std::string_view text, SplitSelection* split);
const char* SplitSelectionName(SplitSelection split);

// ---- a dataset directory, as a reader sees it -----------------------------------------------

struct DatasetShard {
  std::string name;   // "train-00000.h5" (for a partitioned build: "part-0-of-2/train-00000.h5")
  std::string path;   // dir + "/" + name
  std::string split;  // "train" or "val"
  std::int64_t rows = 0;
  std::int64_t bytes = 0;
};

struct DatasetInfo {
  std::string dir;
  std::vector<std::string> manifests;  // manifest.json paths read (several for a partitioned build)
  features::Layout layout;             // parsed from the shards' layout attribute
  std::string layout_json;             // as stored
  std::string clips_json;              // the clips table attribute
  std::string config_toml;             // the config attribute
  std::string version;                 // the version attribute
  std::vector<DatasetShard> shards;    // train shards first, then val (manifest order)
  std::int64_t train_rows = 0, val_rows = 0;
  std::int64_t bytes = 0;              // shard bytes, from the manifests
};

// Reads DIR/manifest.json (or, when DIR is the root of a partitioned build, every
// DIR/part-I-of-N/manifest.json) and the attributes of the first shard. Errors (kBadInput) name
// the file: a missing directory or manifest, a manifest or layout that does not parse.
Status OpenDataset(const std::string& dir, DatasetInfo* info);

// Parses a layout JSON (docs/format.md) into blocks; *error says what is wrong.
bool ParseLayoutJson(const std::string& text, features::Layout* layout, std::string* error);

// ---- row blocks -----------------------------------------------------------------------------

enum class Side : unsigned char { kX = 0, kY = 1, kP = 2 };
const char* SideName(Side side);  // "x", "y", "p"

struct RowBlock {
  Side side = Side::kX;
  const DatasetShard* shard = nullptr;
  std::uint64_t first_row = 0;   // in the shard
  std::uint64_t rows = 0;
  int columns = 0;               // x_dim, y_dim or 1
  std::span<const double> values;  // rows x columns, row-major, stored or raw
};

struct RowReadOptions {
  SplitSelection split = SplitSelection::kTrain;
  bool raw = false;              // un-normalise X and Y with the shard's /norm (P is never normalised)
  std::uint64_t block_rows = 0;  // rows per read; 0 = the dataset's chunk rows (4096 when contiguous)
};

// Calls fn for every row block of /X, /Y and /P (when the layout has phase) of the selected
// shards, in manifest order. Checks every shard's layout attribute and dataset shapes against
// the dataset's. Stops at the first error, fn's included.
Status ForEachRowBlock(const DatasetInfo& info, const RowReadOptions& options,
                       const std::function<Status(const RowBlock&)>& fn);

// ---- statistics ---------------------------------------------------------------------------------

// Moments and extremes of a set of values. NaN and +-Inf are counted apart and enter nothing else.
struct ValueStats {
  std::uint64_t count = 0;  // finite values
  double mean = 0.0;
  double m2 = 0.0;          // sum of squared deviations from the mean
  double min = std::numeric_limits<double>::infinity();
  double max = -std::numeric_limits<double>::infinity();
  std::uint64_t nan = 0;
  std::uint64_t inf = 0;
  // Population std, sqrt(m2 / count); NaN when there is no finite value.
  double Std() const;
  // Chan et al.'s pairwise merge: equal to accumulating both value sets.
  void Merge(const ValueStats& other);
};

struct BlockStats {
  features::Block block;             // the layout's block (P: "phase", [1])
  ValueStats values;                 // every value of the block, pooled over its columns
  double mean_column_std = 0.0;      // mean over the block's columns of the column std (NaN if none)
  std::vector<int> zero_std_columns; // column indices (of X, Y or P) with std below zero_std
};

struct SideStats {
  Side side = Side::kX;
  std::vector<ValueStats> columns;
  std::vector<BlockStats> blocks;    // the layout's blocks; P has one block, "phase"
};

struct DatasetStatsOptions {
  SplitSelection split = SplitSelection::kTrain;
  bool raw = false;
  std::uint64_t block_rows = 0;  // see RowReadOptions
  double zero_std = 1e-6;        // a column whose std is below (in the values' units) is zero-std
};

struct DatasetStats {
  DatasetInfo info;
  DatasetStatsOptions options;
  int shards = 0;           // shards of the selected split
  std::int64_t rows = 0;    // rows of the selected split
  std::vector<SideStats> sides;  // x, y, then p when the layout has phase
};

// Opens the dataset and accumulates every column of the selected split. A split with no rows
// is an error (kBadInput) naming the directory.
Status ComputeDatasetStats(const std::string& dir, const DatasetStatsOptions& options, DatasetStats* stats);
// The same over an opened dataset.
Status ComputeDatasetStats(const DatasetInfo& info, const DatasetStatsOptions& options, DatasetStats* stats);

// ---- comparison -----------------------------------------------------------------------------------

// How one block moved from a reference dataset to another, in units of the reference std: a
// column's shifts are divided by its reference std, or, when that is below zero_std, by the
// block's pooled reference std, or, when that is too, by 1 (the values' units).
struct BlockShift {
  Side side = Side::kX;
  std::string name;
  int columns = 0;
  double mean_shift = 0.0;       // (pooled mean - reference pooled mean) / reference pooled std
  double std_shift = 0.0;        // (pooled std - reference pooled std) / reference pooled std
  double max_mean_shift = 0.0;   // the column mean shift of largest magnitude (signed)
  int max_mean_column = -1;      // its column (of X, Y or P)
  double max_std_shift = 0.0;    // the column std shift of largest magnitude (signed)
  int max_std_column = -1;
  double score = 0.0;            // the largest magnitude of the four shifts above
};

struct DatasetComparison {
  std::vector<BlockShift> blocks;        // blocks in both with the same columns, by score, largest first
  std::vector<std::string> unmatched;    // "x/name: ..." blocks in one dataset only or of other widths
};

// `stats` against `reference` (the --against dataset). Both should be raw: normalised values of
// two datasets are scaled by their own statistics and do not compare.
DatasetComparison CompareDatasetStats(const DatasetStats& reference, const DatasetStats& stats);

// ---- output ---------------------------------------------------------------------------------------

// The --json document (docs/stats.md); `against` may be null.
std::string DatasetStatsToJson(const DatasetStats& stats, const DatasetStats* reference,
                               const DatasetComparison* comparison);

// Human tables, at most 100 characters wide: per block, and per column when `columns`.
std::string FormatDatasetStats(const DatasetStats& stats, bool columns);
std::string FormatComparison(const DatasetStats& reference, const DatasetComparison& comparison, int limit);

// "fine_past[3,17,2]": a column's block and its index in the block's shape; "column 1500" when
// no block has it.
std::string ColumnName(const std::vector<features::Block>& blocks, int column);

}  // namespace mocapforge::inspect
