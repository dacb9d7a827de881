#include "cli/output.h"

#include <cstdio>
#include <utility>

namespace mocapforge::cli {

CLI::App* AddSubcommand(CLI::App& root, std::vector<Command>* commands, const std::string& name,
                        const std::string& description, std::function<int()> run) {
  CLI::App* app = root.add_subcommand(name, description);
  commands->push_back({app, std::move(run)});
  return app;
}

int PrintResult(std::string_view text) {
  std::fwrite(text.data(), 1, text.size(), stdout);
  return 0;
}

int ReportWriteError(const Status& status) {
  return ReportError(Status::Error(ErrorKind::kInternal, status.message()));
}

bool ParseSplitOrReport(const std::string& text, inspect::SplitSelection* split) {
  if (inspect::ParseSplitSelection(text, split)) return true;
  std::fprintf(stderr, "mocapforge: error: --split: expected train, val or all, got '%s'\n", text.c_str());
  return false;
}

}  // namespace mocapforge::cli
