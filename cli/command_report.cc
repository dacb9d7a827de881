// mocapforge report DATASET_DIR -o report.html [--renders DIR] [--max-renders N] [--split S]
// [--report-json FILE]: one self-contained HTML page about a built dataset (inspect/html_report.h).
// Exit 0; 2 for usage; 3 for a bad or incomplete dataset; the page's path on stderr.
#include <cstdio>
#include <memory>

#include "cli/commands.h"
#include "cli/output.h"
#include "inspect/html_report.h"

namespace mocapforge::cli {
namespace {

struct ReportArgs {
  std::string dir;
  std::string output;
  std::string split = "train";
  inspect::HtmlReportOptions options;
};

int RunReportCommand(ReportArgs args) {
  if (!ParseSplitOrReport(args.split, &args.options.split)) return 2;
  inspect::HtmlReportResult result;
  if (Status s = inspect::WriteHtmlReport(args.dir, args.output, args.options, &result); !s.ok()) {
    return ReportError(s);
  }
  for (const std::string& w : result.warnings) std::fprintf(stderr, "mocapforge: warning: %s\n", w.c_str());
  std::fprintf(stderr, "report: %d block histograms, %d clips, %d renders -> %s\n", result.blocks, result.clips,
               result.renders, args.output.c_str());
  return 0;
}

}  // namespace

void AddReportCommand(CLI::App& root, std::vector<Command>* commands) {
  auto args = std::make_shared<ReportArgs>();
  CLI::App* app = AddSubcommand(
      root, commands, "report",
      "Write one self-contained HTML page about a built dataset: summary, blocks with statistics, "
      "per-block histograms, the per-clip table of report.json, embedded renders",
      [args] { return RunReportCommand(*args); });
  app->add_option("dataset_dir", args->dir, "Dataset directory (output.dir of a build)")->required();
  app->add_option("-o,--output", args->output, "The HTML file to write")->required()->type_name("FILE.html");
  app->add_option("--renders", args->options.renders_dir,
                  "Embed the *.svg files of DIR (e.g. written by 'mocapforge render'); <clip id>.svg first")
      ->type_name("DIR");
  app->add_option("--max-renders", args->options.max_renders, "Embed at most N SVGs (default 6)")
      ->check(CLI::NonNegativeNumber)
      ->type_name("N");
  app->add_option("--split", args->split, "Rows the statistics and histograms cover (default train)")
      ->type_name("train|val|all");
  app->add_option("--report-json", args->options.report_json,
                  "The report.json of the clip table (default: DATASET_DIR/report.json, else the work "
                  "directory's)")
      ->type_name("FILE");
}

}  // namespace mocapforge::cli
