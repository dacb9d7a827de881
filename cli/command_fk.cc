// mocapforge fk FILE.bvh -o OUT.h5
#include <memory>

#include "cli/commands.h"
#include "cli/output.h"
#include "inspect/fk_export.h"

namespace mocapforge::cli {
namespace {

struct FkArgs {
  std::string file;
  std::string out;
};

int RunFk(const FkArgs& args) {
  formats::BvhReader reader;
  auto clip = std::make_unique<pipeline::RawClip>();
  if (Status s = pipeline::LoadRawClip(args.file, &reader, clip.get()); !s.ok()) {
    return ReportError(s);
  }
  if (Status s = inspect::WriteForwardKinematics(*clip, args.out); !s.ok()) {
    return ReportWriteError(s);
  }
  return 0;
}

}  // namespace

void AddFkCommand(CLI::App& root, std::vector<Command>* commands) {
  auto args = std::make_shared<FkArgs>();
  CLI::App* app = AddSubcommand(
      root, commands, "fk",
      "Write global joint positions [F,J,3] and rotations [F,J,4] (w,x,y,z) of a BVH file "
      "to HDF5, in file units at the file's frame rate",
      [args] { return RunFk(*args); });
  app->add_option("file", args->file, "BVH file")->required();
  app->add_option("-o,--output", args->out, "HDF5 file to write")->required();
}

}  // namespace mocapforge::cli
