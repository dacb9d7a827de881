// What the dataset and inspection commands (inspect, fk, render, stats, report, verify,
// merge-stats) share: registering a subcommand, printing a result, and the exit codes of
// DESIGN.md section 9 for their usage and output errors. Not thread-safe (stdio).
#pragma once

#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "cli/commands.h"
#include "formats/status.h"
#include "inspect/dataset_stats.h"

namespace mocapforge::cli {

// Adds subcommand `name` to `root` and its run function to `commands`; returns the subcommand,
// for its options.
CLI::App* AddSubcommand(CLI::App& root, std::vector<Command>* commands, const std::string& name,
                        const std::string& description, std::function<int()> run);

// Writes `text` to stdout as it is; returns 0 (the exit code of a command that printed its result).
int PrintResult(std::string_view text);

// A failed write of a command's output file is an output problem, not a bad input: prints the
// error and returns the exit code of an internal or output error (4).
int ReportWriteError(const Status& status);

// Parses --split (train, val or all); else prints the usage error and returns false (exit 2).
bool ParseSplitOrReport(const std::string& text, inspect::SplitSelection* split);

}  // namespace mocapforge::cli
