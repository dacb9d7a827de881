// mocapforge: BVH motion capture -> training sets for learned character controllers.
#include <cstdio>
#include <exception>

#include "cli/commands.h"

namespace mocapforge::cli {

int ReportError(const Status& status) {
  std::fprintf(stderr, "mocapforge: error: %s\n", status.message().c_str());
  return status.ExitCode();
}

void AddRunOptions(CLI::App* app, pipeline::RunOptions* options) {
  app->add_option("-j,--threads", options->threads, "Worker threads, at most 256 (default: all cores)")
      ->check(CLI::Range(0, pipeline::kMaxThreads));
  app->add_flag("--force", options->force, "Redo every clip, ignoring the work-directory cache");
  app->add_flag("--strict", options->strict, "Fail (exit code 3) on the first bad clip");
  app->add_flag("-q,--quiet", options->quiet, "No progress or skip lines on stderr");
  app->add_option_function<std::string>(
         "--partition",
         [options](const std::string& text) {
           int index = -1, count = 0;
           char extra = 0;
           if (std::sscanf(text.c_str(), "%d/%d%c", &index, &count, &extra) != 2 || count < 1 || index < 0 ||
               index >= count) {
             throw CLI::ValidationError("--partition", "expected I/N with 0 <= I < N, found '" + text + "'");
           }
           options->partition_index = index;
           options->partition_count = count;
         },
         "Process only partition I of N (0-based; clips assigned by a stable hash of their id)")
      ->type_name("I/N");
}

bool LoadConfigOrReport(const std::string& path, formats::Config* config) {
  const Status status = formats::LoadConfigFile(path, config);
  if (status.ok()) return true;
  std::fprintf(stderr, "mocapforge: error: invalid config:\n%s\n", status.message().c_str());
  return false;
}

namespace {

int Main(int argc, char** argv) {
  CLI::App app{"mocapforge " MOCAPFORGE_VERSION
               ": turns BVH motion capture into normalised HDF5 training sets for learned "
               "character controllers (MCS-T, PFNN, MLP and RNN baselines)."};
  app.set_version_flag("--version", "mocapforge " MOCAPFORGE_VERSION);
  app.require_subcommand(1);
  std::vector<Command> commands;
  AddInspectCommand(app, &commands);
  AddFkCommand(app, &commands);
  AddStageCommand(app, "build", &commands);
  AddStageCommand(app, "ingest", &commands);
  AddLabelCommand(app, &commands);
  AddContactsCommand(app, &commands);
  AddStageCommand(app, "features", &commands);
  AddStageCommand(app, "shard", &commands);
  AddVerifyCommand(app, &commands);
  AddMergeStatsCommand(app, &commands);
  AddStatsCommand(app, &commands);
  AddReportCommand(app, &commands);
  AddRenderCommand(app, &commands);
  AddViewCommand(app, &commands);
  AddTerrainCommand(app, &commands);
  AddSlurmCommand(app, &commands);
  AddEvalCommand(app, &commands);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;  // --help and --version exit 0; usage errors are 2
  }
  for (const Command& command : commands) {
    if (command.app->parsed()) return command.run();
  }
  return 2;
}

}  // namespace
}  // namespace mocapforge::cli

int main(int argc, char** argv) {
  try {
    return mocapforge::cli::Main(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "mocapforge: internal error: %s\n", e.what());
    return 4;
  } catch (...) {
    std::fprintf(stderr, "mocapforge: internal error\n");
    return 4;
  }
}
