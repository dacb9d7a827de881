// The stage commands (DESIGN.md section 9): `ingest`, `features`, `build` and `shard` CONFIG.toml
// [-j N] [--partition I/N] [--force] [--strict] [--quiet], from one table; and the adapter
// every stage command shares (label, contacts and `terrain CONFIG` add their own options).
// Like every stage command each first brings the earlier stages up to date (from the work
// directory's cache). `shard` does exactly what `build` does; it exists so scripts can name
// each stage. `build` (and `shard`) show the stages' progress on stderr (cli/stage_log.h)
// unless --quiet, and end with the closing summary.
#include <chrono>
#include <memory>
#include <string_view>

#include "cli/commands.h"
#include "cli/stage_log.h"

namespace mocapforge::cli {
namespace {

struct StageCommand {
  std::string_view name;
  pipeline::Stage last;
  const char* description;
  bool build_log;  // progress on stderr and the closing summary of `build`
};

constexpr StageCommand kStageCommands[] = {
    {"ingest", pipeline::Stage::kIngest,
     "Turn every input BVH into a canonical clip (metres, Y up, input.fps, mirrored "
     "with input.mirror) in the work directory; unchanged clips are not redone",
     false},
    {"features", pipeline::Stage::kFeatures,
     "Compute the X/Y rows of every clip in the configured layout (runs ingest and label "
     "first when needed); unchanged clips are not redone",
     false},
    {"build", pipeline::Stage::kShards,
     "Build the training set: ingest, label, features, normalisation and HDF5 shards "
     "with a manifest in output.dir, reusing the work directory",
     true},
    {"shard", pipeline::Stage::kShards,
     "Run the shard stage: normalisation statistics, HDF5 shards and the manifest in "
     "output.dir (the earlier stages first when needed; the same as build)",
     true},
};

struct StageArgs {
  std::string config;
  pipeline::RunOptions options;
};

int RunBuild(const StageArgs& args) {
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

int RunStageCommand(const std::string& config_path, const pipeline::RunOptions& options, pipeline::Stage last,
                    const pipeline::ContactOverrides& overrides, const StageThen& then) {
  formats::Config config;
  if (!LoadConfigOrReport(config_path, &config)) return 2;
  pipeline::PipelineResult result;
  if (Status s = pipeline::RunPipeline(config, options, last, overrides, &result); !s.ok()) {
    return ReportError(s);
  }
  const int code = FinishPipeline(result, config, options);
  return then ? then(result, config, code) : code;
}

void AddStageCommand(CLI::App& root, std::string_view name, std::vector<Command>* commands) {
  for (const StageCommand& command : kStageCommands) {
    if (command.name != name) continue;
    auto args = std::make_shared<StageArgs>();
    CLI::App* app = root.add_subcommand(std::string(command.name), command.description);
    app->add_option("config", args->config, "Config TOML file")->required();
    AddRunOptions(app, &args->options);
    const StageCommand* c = &command;
    commands->push_back({app, [args, c] {
                           if (c->build_log) return RunBuild(*args);
                           return RunStageCommand(args->config, args->options, c->last, {});
                         }});
  }
}

}  // namespace mocapforge::cli
