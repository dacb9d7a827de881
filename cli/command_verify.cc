// mocapforge verify DATASET_DIR: checks a built dataset (inspect/verify.h, docs/format.md).
// Exit 0 with a one-line summary on stdout, or 3 with one line per problem on stderr.
#include <cstdio>
#include <memory>

#include "cli/commands.h"
#include "cli/output.h"
#include "inspect/verify.h"

namespace mocapforge::cli {
namespace {

struct VerifyArgs {
  std::string dir;
};

int RunVerifyCommand(const VerifyArgs& args) {
  const inspect::VerifyResult result = inspect::VerifyDataset(args.dir);
  if (!result.ok()) {
    for (const inspect::VerifyProblem& p : result.problems) {
      std::fprintf(stderr, "%s\n", inspect::FormatProblem(p).c_str());
    }
    return 3;
  }
  std::printf("verify: %d shards, %lld rows, all checks passed\n", result.shards,
              static_cast<long long>(result.rows));
  return 0;
}

}  // namespace

void AddVerifyCommand(CLI::App& root, std::vector<Command>* commands) {
  auto args = std::make_shared<VerifyArgs>();
  CLI::App* app = AddSubcommand(
      root, commands, "verify",
      "Check a built dataset: manifest sizes and sha256s, no unlisted shard, every shard's "
      "datasets, shapes and attributes against its layout, /norm against stats.h5, clip "
      "indices, splits and row counts, no NaN or Inf in X, Y, P (exit 3 on any problem)",
      [args] { return RunVerifyCommand(*args); });
  app->add_option("dataset_dir", args->dir, "Dataset directory (output.dir of a build)")->required();
}

}  // namespace mocapforge::cli
