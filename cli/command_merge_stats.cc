// mocapforge merge-stats OUT_DIR PART_DIR...
#include <cstdio>
#include <memory>

#include "cli/commands.h"
#include "cli/output.h"
#include "pipeline/shard_stage.h"

namespace mocapforge::cli {
namespace {

struct MergeStatsArgs {
  std::string out_dir;
  std::vector<std::string> part_dirs;
};

int RunMergeStats(const MergeStatsArgs& args) {
  pipeline::MergeResult result;
  if (Status s = pipeline::MergeStats(args.out_dir, args.part_dirs, &result); !s.ok()) return ReportError(s);
  std::fprintf(stderr, "merge-stats: %d partitions, %d groups (%d validation), %lld training rows -> %s/stats.h5\n",
               result.parts, result.groups, result.val_groups, static_cast<long long>(result.train_rows),
               args.out_dir.c_str());
  return 0;
}

}  // namespace

void AddMergeStatsCommand(CLI::App& root, std::vector<Command>* commands) {
  auto args = std::make_shared<MergeStatsArgs>();
  CLI::App* app = AddSubcommand(
      root, commands, "merge-stats",
      "Reduce the partial statistics of 'build --partition I/N' runs into OUT_DIR/stats.h5 "
      "(every partition I of N once), with the split and statistics a single build computes; "
      "then rerun each partition to write its shards",
      [args] { return RunMergeStats(*args); });
  app->add_option("out_dir", args->out_dir, "The dataset directory (output.dir)")->required();
  app->add_option("part_dirs", args->part_dirs, "The partitions' directories (OUT_DIR/part-I-of-N)")->required();
}

}  // namespace mocapforge::cli
