// mocapforge render CONFIG.toml --clip ID [--variant K] -o FILE.svg
//
// One clip of the work directory as an SVG page (docs/render.md): the terrain variant under
// it seen from above with the trajectory, facing and footstep contacts, and a side view over
// time of the feet against the terrain with contacts, gait and segments. Reads only what the
// stages wrote; runs no stage.
#include <cstdio>
#include <memory>
#include <string>

#include "cli/commands.h"
#include "cli/output.h"
#include "formats/file_io.h"
#include "inspect/render.h"

namespace mocapforge::cli {
namespace {

struct RenderArgs {
  std::string config;
  std::string clip;
  int variant = 0;
  std::string out;
};

int RunRender(const RenderArgs& args) {
  formats::Config config;
  if (!LoadConfigOrReport(args.config, &config)) return 2;
  inspect::RenderClip clip;
  if (Status s = inspect::LoadRenderClip(config, args.clip, args.variant, &clip); !s.ok()) {
    return ReportError(s);
  }
  const inspect::RenderOptions options;
  if (Status s = options.Check(); !s.ok()) return ReportError(s);
  const std::string svg = inspect::RenderSvg(clip, options);
  if (Status s = formats::WriteFileAtomic(args.out, svg); !s.ok()) {
    return ReportWriteError(s);
  }
  std::fprintf(stderr, "render: %s (%d frames, terrain %s, variant %d of %d) -> %s (%.1f kB)\n", clip.id.c_str(),
               clip.frames, clip.terrain_mode.c_str(), clip.variant, clip.variants, args.out.c_str(),
               static_cast<double>(svg.size()) / 1000.0);
  return 0;
}

}  // namespace

void AddRenderCommand(CLI::App& root, std::vector<Command>* commands) {
  auto args = std::make_shared<RenderArgs>();
  CLI::App* app = AddSubcommand(
      root, commands, "render",
      "Draw one clip as SVG: its terrain from above with the trajectory, facing and footstep "
      "contacts, and the feet against the terrain over time with contacts, gait and segments",
      [args] { return RunRender(*args); });
  app->add_option("config", args->config, "Config TOML file (its output.work holds the clip)")->required();
  app->add_option("--clip", args->clip, "Clip id (as in WORK/report.json; <id>~mirror for a mirror image)")->required();
  app->add_option("--variant", args->variant, "Terrain variant, 0-based (default 0)");
  app->add_option("-o,--output", args->out, "SVG file to write")->required();
}

}  // namespace mocapforge::cli
