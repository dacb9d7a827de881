// The subcommands of the mocapforge binary. Each cli/command_*.cc adds one subcommand to the
// CLI11 app: its own args struct, set-up, and a run function that returns the exit code of
// DESIGN.md section 9. The commands are thin adapters over pipeline::.
#pragma once

#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include <CLI/CLI.hpp>

#include "formats/config.h"
#include "formats/status.h"
#include "pipeline/run_options.h"
#include "pipeline/stages.h"

namespace mocapforge::cli {

struct Command {
  CLI::App* app = nullptr;
  std::function<int()> run;
};

void AddInspectCommand(CLI::App& root, std::vector<Command>* commands);
void AddFkCommand(CLI::App& root, std::vector<Command>* commands);
void AddLabelCommand(CLI::App& root, std::vector<Command>* commands);
void AddContactsCommand(CLI::App& root, std::vector<Command>* commands);
void AddVerifyCommand(CLI::App& root, std::vector<Command>* commands);
void AddMergeStatsCommand(CLI::App& root, std::vector<Command>* commands);
void AddStatsCommand(CLI::App& root, std::vector<Command>* commands);
void AddReportCommand(CLI::App& root, std::vector<Command>* commands);
void AddRenderCommand(CLI::App& root, std::vector<Command>* commands);
void AddViewCommand(CLI::App& root, std::vector<Command>* commands);
void AddTerrainCommand(CLI::App& root, std::vector<Command>* commands);
void AddSlurmCommand(CLI::App& root, std::vector<Command>* commands);
void AddEvalCommand(CLI::App& root, std::vector<Command>* commands);

// One of the table of cli/command_stage.cc: "ingest", "features", "build" or "shard".
void AddStageCommand(CLI::App& root, std::string_view name, std::vector<Command>* commands);

// What a stage command does after the pipeline ran and its log was printed (label --eval, the
// thresholds `contacts` used); gets the exit code so far and returns the command's.
using StageThen =
    std::function<int(const pipeline::PipelineResult& result, const formats::Config& config, int code)>;

// The adapter every stage command shares: loads the config (exit code 2 when it is invalid),
// runs the stages up to `last`, prints their log (FinishPipeline), then `then`.
int RunStageCommand(const std::string& config_path, const pipeline::RunOptions& options, pipeline::Stage last,
                    const pipeline::ContactOverrides& overrides, const StageThen& then = {});

// The options every stage command shares: -j/--threads, --force, --strict, --quiet.
void AddRunOptions(CLI::App* app, pipeline::RunOptions* options);

// Loads a config file; on failure prints every problem and returns false (exit code 2).
bool LoadConfigOrReport(const std::string& path, formats::Config* config);

// Prints "mocapforge: error: <message>" on stderr and returns the status's exit code.
int ReportError(const Status& status);

}  // namespace mocapforge::cli
