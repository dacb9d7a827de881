// mocapforge eval MOTION.bvh... [--reference CONFIG|DATASET] [--terrain FILE] [--json]
//
// Motion produced by a controller measured as the MCS-T paper does (average joint angle update
// per second) with foot skating, penetration, duty factors and gait shares, side by side with
// the reference captures (docs/eval.md). A thin adapter over inspect::RunEval.
#include <cstdio>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "cli/commands.h"
#include "inspect/eval.h"
#include "pipeline/run_options.h"

namespace mocapforge::cli {
namespace {

struct EvalArgs {
  inspect::EvalOptions options;
  double cell_m = 0.0;  // 0: unset
  double height_scale = 0.0;
  bool json = false;
};

int RunEval(EvalArgs args) {
  if (args.cell_m != 0.0) args.options.terrain_cell_m = args.cell_m;
  if (args.height_scale != 0.0) args.options.terrain_height_scale = args.height_scale;
  if (Status s = args.options.Check(); !s.ok()) return ReportError(s);
  inspect::EvalReport report;
  if (Status s = inspect::RunEval(args.options, &report); !s.ok()) return ReportError(s);
  for (const std::string& w : report.warnings) std::fprintf(stderr, "mocapforge: warning: %s\n", w.c_str());
  const std::string text = args.json ? inspect::EvalJson(report).dump(2) + "\n" : inspect::EvalTable(report);
  if (std::fwrite(text.data(), 1, text.size(), stdout) != text.size() || std::fflush(stdout) != 0) {
    return ReportError(Status::Error(ErrorKind::kInternal, "cannot write the output to stdout"));
  }
  return 0;
}

}  // namespace

void AddEvalCommand(CLI::App& root, std::vector<Command>* commands) {
  auto args = std::make_shared<EvalArgs>();
  CLI::App* app = root.add_subcommand(
      "eval",
      "Measure motion (BVH files, e.g. a controller's output) as the MCS-T paper does: average joint angle "
      "update per second, with foot skating, penetration, contact duty factors and gait shares, beside the "
      "reference captures of a config or dataset");
  app->add_option("motion", args->options.motion, "BVH files to measure, one column each")->required();
  app->add_option("--reference", args->options.reference,
                  "Config TOML (its inputs) or built dataset directory (its clips): the reference captures, and "
                  "the ingest settings (scale, up axis, frame rate, profile, contact thresholds) for every file");
  app->add_option("--terrain", args->options.terrain,
                  "Heightmap (.txt, .pgm, .f32, .raw) or mesh (.obj), metres, Y up, under the motion files "
                  "(default: each clip's flat floor estimate)");
  app->add_option("--terrain-cell", args->cell_m, "Heightmap cell size, m (default: the config's terrain.cell_m, 0.1)");
  app->add_option("--terrain-scale", args->height_scale,
                  "Heightmap metres per stored unit (default: the config's terrain.height_scale, 1)");
  app->add_option("-j,--threads", args->options.threads, "Ingest threads, at most 256 (default: all cores)")
      ->check(CLI::Range(0, pipeline::kMaxThreads));
  app->add_flag("--json", args->json, "Print JSON (fields in docs/eval.md) instead of the table");
  commands->push_back({app, [args] { return RunEval(*args); }});
}

}  // namespace mocapforge::cli
