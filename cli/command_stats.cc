// mocapforge stats DATASET_DIR [--json] [--raw] [--split train|val|all] [--against OTHER_DIR]
// [--columns]: per block and per column statistics of a built dataset (inspect/dataset_stats.h,
// docs/stats.md). Results on stdout; exit 0, 2 for usage, 3 for a bad or incomplete dataset.
#include <cstdio>
#include <memory>

#include "cli/commands.h"
#include "cli/output.h"
#include "inspect/dataset_stats.h"

namespace mocapforge::cli {
namespace {

struct StatsArgs {
  std::string dir;
  bool json = false;
  bool raw = false;
  bool columns = false;
  std::string split = "train";
  std::string against;
};

int RunStatsCommand(const StatsArgs& args) {
  inspect::DatasetStatsOptions options;
  if (!ParseSplitOrReport(args.split, &options.split)) return 2;
  options.raw = args.raw;
  inspect::DatasetStats stats;
  if (Status s = inspect::ComputeDatasetStats(args.dir, options, &stats); !s.ok()) return ReportError(s);

  inspect::DatasetStats reference, raw_stats;
  inspect::DatasetComparison comparison;
  const bool compare = !args.against.empty();
  if (compare) {
    // Normalised values of two datasets are scaled by their own statistics: compare raw values.
    inspect::DatasetStatsOptions raw_options = options;
    raw_options.raw = true;
    if (Status s = inspect::ComputeDatasetStats(args.against, raw_options, &reference); !s.ok()) {
      return ReportError(s);
    }
    const inspect::DatasetStats* current = &stats;
    if (!options.raw) {
      if (Status s = inspect::ComputeDatasetStats(stats.info, raw_options, &raw_stats); !s.ok()) return ReportError(s);
      current = &raw_stats;
    }
    comparison = inspect::CompareDatasetStats(reference, *current);
  }
  if (args.json) {
    return PrintResult(
        inspect::DatasetStatsToJson(stats, compare ? &reference : nullptr, compare ? &comparison : nullptr));
  }
  std::string text = inspect::FormatDatasetStats(stats, args.columns);
  if (compare) text += inspect::FormatComparison(reference, comparison, 0);
  return PrintResult(text);
}

}  // namespace

void AddStatsCommand(CLI::App& root, std::vector<Command>* commands) {
  auto args = std::make_shared<StatsArgs>();
  CLI::App* app = AddSubcommand(
      root, commands, "stats",
      "Per block and per column count, mean, std, min, max, NaN/Inf counts and zero-std columns of a "
      "built dataset's X, Y (and P), read in row blocks (docs/stats.md)",
      [args] { return RunStatsCommand(*args); });
  app->add_option("dataset_dir", args->dir, "Dataset directory (output.dir of a build)")->required();
  app->add_flag("--json", args->json, "Print the JSON document of docs/stats.md instead of tables");
  app->add_flag("--raw", args->raw, "Un-normalise with /norm (stored * std + mean): feature units");
  app->add_option("--split", args->split, "Rows of the train split (default), the val split, or all")
      ->type_name("train|val|all");
  app->add_option("--against", args->against,
                  "Also list the blocks whose means or stds moved most from those of OTHER_DIR (raw values, in "
                  "units of OTHER_DIR's std)")
      ->type_name("OTHER_DIR");
  app->add_flag("--columns", args->columns, "Also print one row per column (the JSON always has them)");
}

}  // namespace mocapforge::cli
