#include "pipeline/run_options.h"

namespace mocapforge::pipeline {

std::string PartitionName(const RunOptions& options) {
  return "part-" + std::to_string(options.partition_index) + "-of-" + std::to_string(options.partition_count);
}

std::string WorkReportPath(const formats::Config& config, const RunOptions& options) {
  if (!options.partitioned()) return config.output.work + "/report.json";
  return config.output.work + "/report-" + PartitionName(options) + ".json";
}

}  // namespace mocapforge::pipeline
