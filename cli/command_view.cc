// mocapforge view CONFIG.toml --clip ID [--variant K] -o FILE.html
//
// One clip of the work directory as a self-contained HTML page that plays it in 3D over its
// terrain variant, with a timeline of gait, contacts and phase (docs/view.md). Reads only what
// the stages wrote; runs no stage. Exit 2 for usage (an unknown clip id), 3 for a bad or stale
// work directory, 4 when the page cannot be written.
#include <cstdio>
#include <memory>
#include <string>

#include "cli/commands.h"
#include "formats/file_io.h"
#include "inspect/view.h"

namespace mocapforge::cli {
namespace {

struct ViewArgs {
  std::string config;
  std::string clip;
  int variant = 0;
  std::string out;
};

int RunView(const ViewArgs& args) {
  formats::Config config;
  if (!LoadConfigOrReport(args.config, &config)) return 2;
  const inspect::ViewOptions options;
  if (Status s = options.Check(); !s.ok()) return ReportError(s);
  auto clip = std::make_unique<inspect::ViewClip>();
  if (Status s = inspect::LoadViewClip(config, args.clip, args.variant, clip.get()); !s.ok()) return ReportError(s);
  const std::string page = inspect::MakeViewPage(*clip, options);
  if (Status s = formats::WriteFileAtomic(args.out, page); !s.ok()) {
    return ReportError(Status::Error(ErrorKind::kInternal, args.out + ": cannot write the page: " + s.message()));
  }
  const inspect::RenderClip& r = clip->render;
  std::fprintf(stderr, "view: %s (%d frames, %d joints, terrain %s, variant %d of %d) -> %s (%.1f kB)\n",
               r.id.c_str(), r.frames, clip->joints(), r.terrain_mode.c_str(), r.variant, r.variants, args.out.c_str(),
               static_cast<double>(page.size()) / 1000.0);
  return 0;
}

}  // namespace

void AddViewCommand(CLI::App& root, std::vector<Command>* commands) {
  auto args = std::make_shared<ViewArgs>();
  CLI::App* app = root.add_subcommand(
      "view", "Write one clip as a self-contained HTML page that plays it in 3D (skeleton, terrain variant, "
              "contacts, trajectory samples) over a timeline of gait, contacts and phase");
  app->add_option("config", args->config, "Config TOML file (its output.work holds the clip)")->required();
  app->add_option("--clip", args->clip, "Clip id (as in WORK/report.json; <id>~mirror for a mirror image)")->required();
  app->add_option("--variant", args->variant, "Terrain variant, 0-based (default 0)");
  app->add_option("-o,--output", args->out, "HTML file to write")->required()->type_name("FILE.html");
  commands->push_back({app, [args] { return RunView(*args); }});
}

}  // namespace mocapforge::cli
