// mocapforge terrain generate -o DIR [--seed S] [--count N] [--cells C] [--cell-size M]
// mocapforge terrain CONFIG.toml [-j N] [--force] [--strict] [--quiet]   (the terrain stage)
#include <cstdio>
#include <memory>

#include "cli/commands.h"
#include "cli/stage_log.h"
#include "terrain/terrain_generate.h"
#include "formats/file_io.h"
#include "formats/heightmap.h"

namespace mocapforge::cli {
namespace {

struct GenerateArgs {
  std::string out_dir;
  std::uint64_t seed = 1;
  int count = 6;
  int cells = 256;
  double cell_m = 0.1;
};

int RunGenerate(const GenerateArgs& args) {
  std::vector<std::string> paths;
  if (Status s = terrain::WriteTerrainSet(args.out_dir, args.seed, args.count, args.cells, args.cell_m, &paths);
      !s.ok()) {
    return ReportError(s);
  }
  for (const std::string& path : paths) std::printf("%s\n", path.c_str());
  std::fprintf(stderr,
               "terrain: %d maps of %d x %d cells of %g m (text grids in metres; use them with "
               "[terrain] sources = [\"%s/*.txt\"], cell_m = %g)\n",
               args.count, args.cells, args.cells, args.cell_m, args.out_dir.c_str(), args.cell_m);
  return 0;
}

struct FitArgs {
  std::string config;
  pipeline::RunOptions options;
};

int RunFit(const FitArgs& args) {
  return RunStageCommand(args.config, args.options, pipeline::Stage::kTerrain, {});
}

}  // namespace

void AddTerrainCommand(CLI::App& root, std::vector<Command>* commands) {
  // `terrain CONFIG` runs the stage; `terrain generate ...` writes procedural maps (CLI11 matches
  // the subcommand name before filling the positional).
  auto fit = std::make_shared<FitArgs>();
  CLI::App* app = root.add_subcommand(
      "terrain", "Fit terrain variants under every clip (runs ingest and label first when needed; unchanged "
                 "clips are not redone), or `terrain generate` procedural heightmaps");
  app->add_option("config", fit->config, "Config TOML file");
  AddRunOptions(app, &fit->options);
  app->require_subcommand(0, 1);

  auto gen = std::make_shared<GenerateArgs>();
  CLI::App* g = app->add_subcommand(
      "generate", "Write procedural heightmaps (hills, slopes, steps, stairs, rocks, rough ground) as text "
                  "grids; deterministic for a seed");
  g->add_option("-o,--out", gen->out_dir, "Output directory")->required();
  g->add_option("--seed", gen->seed, "Seed (the same seed gives the same maps)")->check(CLI::Range(0ull, (1ull << 63) - 1));
  g->add_option("--count", gen->count, "Number of maps, cycling through the kinds")->check(CLI::Range(1, 1000));
  g->add_option("--cells", gen->cells, "Cells per side (cells + 1 samples)")->check(CLI::Range(1, 8192));
  g->add_option("--cell-size", gen->cell_m, "Metres per cell")->check(CLI::PositiveNumber);
  // Subcommands are looked up in order: generate before its parent.
  commands->push_back({g, [gen] { return RunGenerate(*gen); }});
  commands->push_back({app, [fit, app] {
                         if (fit->config.empty()) {
                           std::fprintf(stderr, "mocapforge: error: terrain: expected CONFIG.toml or `generate`\n%s",
                                        app->help().c_str());
                           return 2;
                         }
                         return RunFit(*fit);
                       }});
}

}  // namespace mocapforge::cli
