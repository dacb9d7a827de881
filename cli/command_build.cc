// mocapforge build CONFIG.toml [-j N] [--partition I/N] [--force] [--strict] [--quiet]: the main
// job, with the stages' progress on stderr (cli/stage_log.h) unless --quiet.
// mocapforge shard CONFIG.toml [same options]: DESIGN.md section 9's single-stage command for
// the shard stage. Like every stage command it first brings the earlier stages up to date
// (from the work directory's cache), so it does exactly what build does; it exists so scripts
// can name each stage.
#include <chrono>
#include <memory>

#include "cli/commands.h"
#include "cli/stage_log.h"

namespace mocapforge::cli {
namespace {

struct BuildArgs {
  std::string config;
  pipeline::RunOptions options;
};

int RunBuildCommand(const BuildArgs& args) {
  formats::Config config;
  if (!LoadConfigOrReport(args.config, &config)) return 2;
  pipeline::RunOptions options = args.options;
  std::unique_ptr<StageProgress> progress;
  if (!options.quiet) {
    progress = StageProgress::ForStderr();
    options.progress = progress.get();
  }
  const auto start = std::chrono::steady_clock::now();
  pipeline::PipelineResult result;
  if (Status s = pipeline::RunPipeline(config, options, pipeline::Stage::kShards, {}, &result); !s.ok()) {
    return ReportError(s);
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return FinishBuild(result, config, options, seconds);
}

}  // namespace

void AddBuildCommand(CLI::App& root, std::vector<Command>* commands) {
  auto args = std::make_shared<BuildArgs>();
  CLI::App* app = root.add_subcommand(
      "build", "Build the training set: ingest, label, features, normalisation and HDF5 shards "
                  "with a manifest in output.dir, reusing the work directory");
  app->add_option("config", args->config, "Config TOML file")->required();
  AddRunOptions(app, &args->options);
  commands->push_back({app, [args] { return RunBuildCommand(*args); }});
}

void AddShardCommand(CLI::App& root, std::vector<Command>* commands) {
  auto args = std::make_shared<BuildArgs>();
  CLI::App* app = root.add_subcommand(
      "shard", "Run the shard stage: normalisation statistics, HDF5 shards and the manifest in "
               "output.dir (the earlier stages first when needed; the same as build)");
  app->add_option("config", args->config, "Config TOML file")->required();
  AddRunOptions(app, &args->options);
  commands->push_back({app, [args] { return RunBuildCommand(*args); }});
}

}  // namespace mocapforge::cli
