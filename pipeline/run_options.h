// How a pipeline run goes, whatever the config says: threads, --force, --strict, --quiet,
// progress and --partition (the options every stage command shares, cli/main.cc). Value type;
// the progress sink it points to is thread-safe (pipeline/progress.h).
#pragma once

#include <string>

#include "formats/config.h"
#include "pipeline/progress.h"

namespace mocapforge::pipeline {

// The most threads a run takes (-j): more is a usage error, not a libgomp failure to create
// them (docs/cli.md).
inline constexpr int kMaxThreads = 256;

struct RunOptions {
  int threads = 0;      // 0: OpenMP's default; at most kMaxThreads
  bool force = false;   // redo every clip
  bool strict = false;  // the first bad clip fails the run (exit code 3)
  bool quiet = false;   // no progress lines on stderr
  ProgressSink* progress = nullptr;  // progress display (pipeline/progress.h), or none
  // --partition I/N: only the clips whose original's id hashes to I (0 <= I < N).
  int partition_index = 0;
  int partition_count = 1;
  bool partitioned() const { return partition_count > 1; }
};

// WORK/report.json, or WORK/report-part-I-of-N.json for a partition (partitions share the
// work directory, each clip's files are its own, and each keeps its own report).
std::string WorkReportPath(const formats::Config& config, const RunOptions& options);

// "part-I-of-N".
std::string PartitionName(const RunOptions& options);

}  // namespace mocapforge::pipeline
