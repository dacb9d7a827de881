// `mocapforge verify DATASET_DIR` (DESIGN.md section 7, docs/format.md): checks that a dataset
// directory is complete and self-consistent: the manifest against the files (sizes, sha256, no
// unlisted shard), every shard's datasets, shapes and attributes against its layout JSON, /norm
// against stats.h5 (bit for bit), clip indices, splits and row counts against the clips table
// and the manifest, and that X, Y and P hold no NaN or Inf. Reads one shard at a time, whole
// datasets, so memory is bounded by the largest shard (output.shard_rows). Not thread-safe
// (HDF5): one call at a time per process.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace mocapforge::inspect {

struct VerifyProblem {
  std::string file;  // the file concerned (dir + "/" + name), or the directory itself
  std::string what;  // one line: what is wrong, with the expected and the found value
};

struct VerifyResult {
  int shards = 0;         // shards the manifest lists
  std::int64_t rows = 0;  // rows the manifest lists over all shards
  std::vector<VerifyProblem> problems;  // every problem found, in the order they were found
  bool ok() const { return problems.empty(); }
};

// Runs every check and collects every problem (it does not stop at the first). A missing
// directory or manifest is a problem, not a failure of the call. Shape and value checks read the
// datasets through formats/h5_file (which converts types on read), so file-side dtypes are not
// checked, only shapes and values.
VerifyResult VerifyDataset(const std::string& dir);

// "file: what".
std::string FormatProblem(const VerifyProblem& problem);

}  // namespace mocapforge::inspect
