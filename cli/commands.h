// The subcommands of the mocapforge binary. Each cli/command_*.cc adds one subcommand to the
// CLI11 app: its own args struct, set-up, and a run function that returns the exit code of
// DESIGN.md section 9. The commands are thin adapters over pipeline::.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "formats/config.h"
#include "formats/status.h"
#include "pipeline/ingest.h"

namespace mocapforge::cli {

struct Command {
  CLI::App* app = nullptr;
  std::function<int()> run;
};

void AddInspectCommand(CLI::App& root, std::vector<Command>* commands);
void AddFkCommand(CLI::App& root, std::vector<Command>* commands);
void AddIngestCommand(CLI::App& root, std::vector<Command>* commands);
void AddLabelCommand(CLI::App& root, std::vector<Command>* commands);
void AddContactsCommand(CLI::App& root, std::vector<Command>* commands);
void AddFeaturesCommand(CLI::App& root, std::vector<Command>* commands);
void AddBuildCommand(CLI::App& root, std::vector<Command>* commands);
void AddShardCommand(CLI::App& root, std::vector<Command>* commands);
void AddVerifyCommand(CLI::App& root, std::vector<Command>* commands);
void AddMergeStatsCommand(CLI::App& root, std::vector<Command>* commands);
void AddStatsCommand(CLI::App& root, std::vector<Command>* commands);
void AddReportCommand(CLI::App& root, std::vector<Command>* commands);
void AddRenderCommand(CLI::App& root, std::vector<Command>* commands);
void AddTerrainCommand(CLI::App& root, std::vector<Command>* commands);
void AddEvalCommand(CLI::App& root, std::vector<Command>* commands);

// The options every stage command shares: -j/--threads, --force, --strict, --quiet.
void AddRunOptions(CLI::App* app, pipeline::RunOptions* options);

// Loads a config file; on failure prints every problem and returns false (exit code 2).
bool LoadConfigOrReport(const std::string& path, formats::Config* config);

// Prints "mocapforge: error: <message>" on stderr and returns the status's exit code.
int ReportError(const Status& status);

}  // namespace mocapforge::cli
